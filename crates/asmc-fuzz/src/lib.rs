//! Fuzz harnesses of asmc. Each takes arbitrary bytes and checks what the
//! library promises for any input:
//!
//! - [`urdf`]: loading a chain from any text is a [`ChainError`] or a chain
//!   whose kinematics are finite or a typed error;
//! - [`asmc_ticks`], [`admittance_ticks`]: a controller built from an
//!   arbitrarily edited configuration (a [`ConfigError`] naming the field,
//!   or a controller) steps through up to 200 ticks, its state carried
//!   between ticks: every tick is a [`Fault`] that tells the caller to stop
//!   the arm, or a command whose `q̈c` and diagnostics are finite. Most
//!   ticks are plausible (a tool in contact: torques within ±2 N·m, Fz in
//!   [−40, −1] N, joint rates within ±0.2 rad/s), so they reach the control
//!   law and its state; about one in ten has one value broken (NaN, ±∞,
//!   huge, beyond a safety limit, any bits). [`asmc_run`] and
//!   [`admittance_run`] say how many ticks were accepted ([`TickStats`]);
//! - [`recording`]: an MCAP log of hostile strings (metadata, frame id, log
//!   messages, entity ids) and non-finite values is a valid MCAP file whose
//!   every message is valid JSON and whose log messages read back exactly.
//!
//! Never a panic. `fuzz/` runs them under libFuzzer (`scripts/fuzz`);
//! `tests/bounded.rs` runs them on the committed corpus and on random
//! bytes in `cargo test`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::{Cursor, Seek, SeekFrom, Write};
use std::rc::Rc;
use std::sync::OnceLock;

use arbitrary::Unstructured;
use asmc_core::admittance::{Admittance, AdmittanceConfig};
use asmc_core::asmc::{
    Asmc, Config, ConfigError, Diagnostics, Fault, Input, NormalRows, Output, Reference,
};
use asmc_core::gains::GainMode;
use asmc_core::{Chain, ChainError, Controller};
use asmc_mcap::{Level, Recorder, SceneBox, Tick};
use nalgebra::{Rotation3, SVector, Vector3, Vector6};

/// The Sawyer of `urdf/sawyer.urdf`, parsed once.
pub const SAWYER_URDF: &str = include_str!("../../../urdf/sawyer.urdf");

fn sawyer() -> Chain<7> {
    static CHAIN: OnceLock<Chain<7>> = OnceLock::new();
    CHAIN
        .get_or_init(|| {
            Chain::from_urdf_str(SAWYER_URDF, "right_arm_base_link", "tool_tip")
                .unwrap_or_else(|e| unreachable!("the shipped URDF loads: {e}"))
        })
        .clone()
}

/// A number near `typical` (within `±scale`) most of the time, otherwise
/// one of the values that break code: NaN, ±∞, huge, tiny, −0, any bits.
fn value(u: &mut Unstructured<'_>, typical: f64, scale: f64) -> f64 {
    let pick: u8 = u.arbitrary().unwrap_or(0);
    match pick {
        0..=223 => {
            let r: i16 = u.arbitrary().unwrap_or(0);
            typical + scale * f64::from(r) / 32768.0
        }
        224..=227 => f64::NAN,
        228..=231 => f64::INFINITY,
        232..=235 => f64::NEG_INFINITY,
        236..=239 => 1e300,
        240..=243 => -1e300,
        244..=247 => -0.0,
        248..=251 => f64::MIN_POSITIVE,
        _ => f64::from_bits(u.arbitrary().unwrap_or(0)),
    }
}

fn vector<const L: usize>(
    u: &mut Unstructured<'_>,
    typical: &SVector<f64, L>,
    scale: f64,
) -> SVector<f64, L> {
    SVector::from_fn(|i, _| value(u, typical[i], scale))
}

/// [`urdf`]: any text as a URDF, with the Sawyer's link names and others.
pub fn urdf(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let links: u8 = u.arbitrary().unwrap_or(0);
    let text = String::from_utf8_lossy(u.take_rest());
    let (base, tip) = match links % 3 {
        0 => ("right_arm_base_link", "tool_tip"),
        1 => ("base", "tool"),
        _ => ("l0", "l7"),
    };
    check_chain(Chain::<7>::from_urdf_str(&text, base, tip));
    check_chain(Chain::<6>::from_urdf_str(&text, base, tip));
}

fn check_chain<const N: usize>(chain: Result<Chain<N>, ChainError>) {
    match chain {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(c) => {
            assert_eq!(c.joints().len(), N);
            // Kinematics at the zero configuration: finite or a typed error.
            if let Ok(k) = c.kinematics(&SVector::zeros(), &SVector::zeros()) {
                let pose = k.pose_vector();
                assert!(
                    pose.iter()
                        .chain(k.jacobian_base.iter())
                        .chain(k.jacobian_tool.iter())
                        .all(|v| v.is_finite()),
                    "non-finite kinematics: pose {pose:?}"
                );
            }
        }
    }
}

/// One edit of an ASMC configuration field, chosen and valued by `u`.
fn edit_asmc(c: &mut Config<7>, u: &mut Unstructured<'_>) {
    let field: u8 = u.arbitrary().unwrap_or(0);
    let i = usize::from(field / 64) % 5;
    match field % 32 {
        0 => c.ts = value(u, c.ts, 0.05),
        1 => c.targets.fz_ref = value(u, c.targets.fz_ref, 30.0),
        2 => c.targets.fx_max = value(u, c.targets.fx_max, 30.0),
        3 => c.targets.k[i] = value(u, c.targets.k[i], 0.3),
        4 => c.u_plus = value(u, c.u_plus, 0.1),
        5 => c.weights[i] = value(u, c.weights[i], 2.0),
        6 => {
            let window: u8 = u.arbitrary().unwrap_or(1);
            c.gain_modes[i] = GainMode::Adaptive {
                mu: value(u, 0.02, 1.0),
                window: usize::from(window % 10),
                leak: value(u, 0.0, 0.5),
            };
        }
        7 => c.gain_modes[i] = GainMode::Fixed,
        8 => c.tracking.kv = value(u, c.tracking.kv, 10.0),
        9 => c.tracking.kp = value(u, c.tracking.kp, 10.0),
        10 => c.tracking.u_plus = value(u, c.tracking.u_plus, 0.1),
        11 => c.tracking.max_position_error = value(u, 0.05, 0.1),
        12 => c.tracking.max_angle_error = value(u, 0.5, 1.0),
        13 => c.posture.kv = value(u, c.posture.kv, 2.0),
        14 => c.posture.q0[i] = value(u, c.posture.q0[i], 4.0),
        15 => c.tolerance = value(u, c.tolerance, 1e-6),
        16 => c.rate_filter_hz = Some(value(u, 10.0, 50.0)),
        17 => c.rate_filter_hz = None,
        18 => c.jacobian_error = value(u, 0.0, 1.2),
        19 => c.reaching_floor = Some(value(u, 1.5, 2.0)),
        20 => c.reaching_floor = None,
        21 => c.reaching_stiffness = value(u, 2000.0, 4000.0),
        22 => c.reaching_time = value(u, 0.1, 0.2),
        23 => c.approach.enabled = field & 1 == 0,
        24 => c.approach.speed = value(u, 0.005, 0.01),
        25 => c.approach.switch_force = value(u, -15.0, 30.0),
        26 => c.approach.lost_force = value(u, -1.0, 5.0),
        27 => c.approach.lost_ticks = u32::from(field % 16),
        28 => c.safety.max_normal_force = value(u, 100.0, 150.0),
        29 => c.safety.frozen_ticks = u32::from(field % 4),
        30 => c.safety.max_active_work = Some(value(u, 1.0, 2.0)),
        31 if field & 64 == 0 => c.tracking.normal_rows = NormalRows::Masked,
        // Issue 32's keys (added later: one more byte chooses among them).
        _ => match u.arbitrary::<u8>().unwrap_or(0) % 4 {
            0 => c.safety.joint_limit_margin = Some(value(u, 0.01, 0.1)),
            1 => c.relative_tolerance = Some(value(u, 0.01, 0.05)),
            2 => c.jacobian_error_signs = u32::from(u.arbitrary::<u8>().unwrap_or(0)),
            _ => c.level1_scale[i] = value(u, 1.0, 15.0),
        },
    }
}

/// One edit of an admittance configuration field.
fn edit_admittance(c: &mut AdmittanceConfig<7>, u: &mut Unstructured<'_>) {
    let field: u8 = u.arbitrary().unwrap_or(0);
    let i = usize::from(field / 32) % 6;
    match field % 12 {
        0 => c.ts = value(u, c.ts, 0.05),
        1 => c.fz_ref = value(u, c.fz_ref, 30.0),
        2 => c.md[i] = value(u, c.md[i], 50.0),
        3 => c.cd[i] = value(u, c.cd[i], 250.0),
        4 => c.kd[i] = value(u, c.kd[i], 300.0),
        5 => c.ignore_lateral_forces = field & 1 == 0,
        6 => c.posture.q0[i] = value(u, c.posture.q0[i], 4.0),
        7 => c.tolerance = value(u, c.tolerance, 1e-6),
        8 => c.jacobian_error = value(u, 0.0, 1.2),
        9 => c.safety.max_torque = value(u, 3.0, 5.0),
        10 => c.safety.max_pull = value(u, 5.0, 10.0),
        // Issue 32's keys (added later: one more byte chooses among them).
        _ => match u.arbitrary::<u8>().unwrap_or(0) % 3 {
            0 => c.safety.work_time = value(u, 10.0, 20.0),
            1 => c.relative_tolerance = Some(value(u, 0.01, 0.05)),
            _ => c.jacobian_error_signs = u32::from(u.arbitrary::<u8>().unwrap_or(0)),
        },
    }
}

/// A uniform number in `[lo, hi]` from two bytes.
fn within(u: &mut Unstructured<'_>, lo: f64, hi: f64) -> f64 {
    let r: u16 = u.arbitrary().unwrap_or(0);
    lo + (hi - lo) * f64::from(r) / f64::from(u16::MAX)
}

/// A value that breaks a tick: non-finite, huge, beyond a safety limit
/// (a pull, a torque, a force), or any bits.
fn broken(u: &mut Unstructured<'_>) -> f64 {
    match u.arbitrary::<u8>().unwrap_or(0) % 10 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 1e300,
        4 => -1e300,
        5 => 20.0,   // a pull, or a lateral force and a torque beyond their limits
        6 => -200.0, // beyond the normal force limit
        7 => 5.0,    // a torque beyond 3 N·m
        8 => f64::MIN_POSITIVE,
        _ => f64::from_bits(u.arbitrary().unwrap_or(0)),
    }
}

/// The inputs of one tick: a plausible contact near `q0` and `pose`, or,
/// about one tick in ten, the same with one value [`broken`].
fn input(
    u: &mut Unstructured<'_>,
    q0: &SVector<f64, 7>,
    pose: &Vector6<f64>,
    air: &mut bool,
) -> Input<7> {
    if u.arbitrary::<u8>().unwrap_or(0) >= 250 {
        *air = !*air; // about every 40 ticks
    }
    let q = SVector::<f64, 7>::from_fn(|i, _| q0[i] + within(u, -0.3, 0.3));
    let qd = SVector::<f64, 7>::from_fn(|_, _| within(u, -0.2, 0.2));
    // Now and then the tool is off the surface for a while (Fz about 0:
    // the ASMC's lost-contact path), else pressing.
    let fz = if *air {
        within(u, -0.5, 0.5)
    } else {
        within(u, -40.0, -1.0)
    };
    let wrench = Vector6::new(
        within(u, -15.0, 15.0),
        within(u, -15.0, 15.0),
        fz,
        within(u, -2.0, 2.0),
        within(u, -2.0, 2.0),
        within(u, -2.0, 2.0),
    );
    let p = Vector6::from_fn(|i, _| pose[i] + within(u, -0.03, 0.03));
    let mut tick = Input::new(q, qd, wrench, p);
    if u.arbitrary().unwrap_or(false) {
        tick.reference = Reference::Trajectory {
            pose: p,
            velocity: Vector6::from_fn(|_, _| within(u, -0.1, 0.1)),
            acceleration: Vector6::from_fn(|_, _| within(u, -1.0, 1.0)),
        };
    }
    if u.arbitrary::<u8>().unwrap_or(0) < 26 {
        let at = usize::from(u.arbitrary::<u8>().unwrap_or(0));
        let bad = broken(u);
        match at % 4 {
            0 => tick.q[at / 4 % 7] = bad,
            1 => tick.qd[at / 4 % 7] = bad,
            2 => tick.wrench[at / 4 % 6] = bad,
            _ => match &mut tick.reference {
                Reference::Pose(p) => p[at / 4 % 6] = bad,
                Reference::Trajectory { velocity, .. } => velocity[at / 4 % 6] = bad,
            },
        }
    }
    tick
}

/// What a run of ticks did: for the seed corpus' test, which asserts that
/// the fuzzed ticks mostly reach the control law.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TickStats {
    /// Ticks stepped.
    pub ticks: usize,
    /// Ticks that gave a command (the rest were faults).
    pub accepted: usize,
    /// The most accepted ticks one controller state went through (faults
    /// in between do not reset it; a `reset` does).
    pub carried: usize,
}

impl TickStats {
    fn add(&mut self, accepted: bool, since_reset: &mut usize) {
        self.ticks += 1;
        if accepted {
            self.accepted += 1;
            *since_reset += 1;
            self.carried = self.carried.max(*since_reset);
        }
    }
}

/// A tick's result as the library promises it: a finite command with
/// finite diagnostics, or a fault that says to stop the arm. Returns
/// whether the tick was accepted.
fn check_tick<const N: usize>(r: &Result<Output<N>, Fault>) -> bool {
    match r {
        Ok(out) => {
            let d = &out.diagnostics;
            let finite = |name: &str, v: &[f64]| {
                assert!(v.iter().all(|x| x.is_finite()), "non-finite {name}: {v:?}");
            };
            finite("qdd", out.qdd.as_slice());
            finite("sigma", d.sigma.as_slice());
            finite("phi", d.phi.as_slice());
            finite("weights", d.weights.as_slice());
            finite("gains", d.gains.as_slice());
            finite("pose", d.pose.as_slice());
            true
        }
        Err(fault) => {
            let message = fault.to_string();
            assert!(
                message.ends_with("stop the arm"),
                "a fault that does not say to stop: {message}"
            );
            false
        }
    }
}

fn check_config(e: &ConfigError) {
    assert!(!e.field.is_empty() && e.to_string().contains(e.field));
}

/// The Sawyer's home pose, the reference the ticks start near.
fn home_pose(q0: &SVector<f64, 7>) -> Vector6<f64> {
    sawyer()
        .kinematics(q0, &SVector::zeros())
        .map(|k| k.pose_vector())
        .unwrap_or_else(|_| Vector6::zeros())
}

/// [`asmc_ticks`]: edited config, then up to 200 ticks.
pub fn asmc_ticks(data: &[u8]) {
    asmc_run(data);
}

/// [`asmc_ticks`] with its [`TickStats`].
pub fn asmc_run(data: &[u8]) -> TickStats {
    let mut u = Unstructured::new(data);
    let mut c = if u.arbitrary().unwrap_or(true) {
        Config::sawyer()
    } else {
        Config::paper()
    };
    let edits: u8 = u.arbitrary().unwrap_or(0);
    for _ in 0..edits % 6 {
        edit_asmc(&mut c, &mut u);
    }
    let q0 = Config::sawyer().posture.q0;
    match Asmc::new(sawyer(), c) {
        Ok(mut ctl) => ticks(&mut ctl, &mut u, &q0),
        Err(e) => {
            check_config(&e);
            TickStats::default()
        }
    }
}

/// [`admittance_ticks`]: edited config, then up to 200 ticks.
pub fn admittance_ticks(data: &[u8]) {
    admittance_run(data);
}

/// [`admittance_ticks`] with its [`TickStats`].
pub fn admittance_run(data: &[u8]) -> TickStats {
    let mut u = Unstructured::new(data);
    let mut c = AdmittanceConfig::paper();
    let edits: u8 = u.arbitrary().unwrap_or(0);
    for _ in 0..edits % 6 {
        edit_admittance(&mut c, &mut u);
    }
    let q0 = c.posture.q0;
    match Admittance::new(sawyer(), c) {
        Ok(mut ctl) => ticks(&mut ctl, &mut u, &q0),
        Err(e) => {
            check_config(&e);
            TickStats::default()
        }
    }
}

/// Up to 200 ticks of `ctl` from the rest of `u`, its state carried over
/// (reset now and then), near the home posture `q0`.
fn ticks<C: Controller<7>>(
    ctl: &mut C,
    u: &mut Unstructured<'_>,
    q0: &SVector<f64, 7>,
) -> TickStats {
    let pose = home_pose(q0);
    let mut stats = TickStats::default();
    let (mut since_reset, mut air) = (0, false);
    for _ in 0..200 {
        if u.is_empty() {
            break;
        }
        if u.arbitrary().unwrap_or(0u8) == 255 {
            ctl.reset();
            since_reset = 0;
        }
        let tick = input(u, q0, &pose, &mut air);
        stats.add(check_tick(&ctl.step(&tick)), &mut since_reset);
    }
    stats
}

/// A `Write + Seek` buffer that stays readable after the recorder that
/// owns a handle to it has finished.
#[derive(Clone, Default)]
struct Shared(Rc<RefCell<Cursor<Vec<u8>>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for Shared {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.0.borrow_mut().seek(pos)
    }
}

fn text(u: &mut Unstructured<'_>) -> String {
    u.arbitrary::<String>().unwrap_or_default()
}

/// [`recording`]: hostile strings and values into an MCAP log, read back.
pub fn recording(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let mut metadata = BTreeMap::new();
    for _ in 0..u.arbitrary::<u8>().unwrap_or(0) % 4 {
        metadata.insert(text(&mut u), text(&mut u));
    }
    let buffer = Shared::default();
    let Ok(mut rec) = Recorder::new(buffer.clone(), &metadata) else {
        return;
    };
    rec.frame_id(&text(&mut u));
    rec.flush_interval(value(&mut u, 1.0, 2.0));
    // Diagnostics of a real tick, then broken where the bytes say.
    let chain = sawyer();
    let q0 = Config::sawyer().posture.q0;
    let mut cfg = Config::sawyer();
    cfg.approach.enabled = false;
    let Ok(mut ctl) = Asmc::new(chain.clone(), cfg) else {
        unreachable!("the preset is valid")
    };
    let wrench = Vector6::new(1.0, -2.0, -15.0, 0.01, 0.02, 0.0);
    let Ok(out) = ctl.step(&Input::new(q0, SVector::zeros(), wrench, home_pose(&q0))) else {
        unreachable!("a tick at home is fine")
    };
    let mut logged = Vec::new();
    for _ in 0..u.arbitrary::<u8>().unwrap_or(0) % 16 {
        let time = value(&mut u, 1.0, 10.0);
        match u.arbitrary::<u8>().unwrap_or(0) % 4 {
            0 => {
                let message = text(&mut u);
                let level = [Level::Debug, Level::Info, Level::Warning, Level::Error]
                    [usize::from(u.arbitrary::<u8>().unwrap_or(0) % 4)];
                if rec.log(time, level, &message).is_ok() {
                    logged.push(message);
                }
            }
            1 => {
                let mut d: Diagnostics<7> = out.diagnostics;
                d.sigma = vector(&mut u, &d.sigma, 10.0);
                d.weights = vector(&mut u, &d.weights, 1.0);
                d.pose = vector(&mut u, &d.pose, 1.0);
                let q = vector(&mut u, &q0, 1.0);
                let qd = vector(&mut u, &SVector::zeros(), 1.0);
                let w = vector(&mut u, &wrench, 10.0);
                let r = vector(&mut u, &d.pose, 1.0);
                let tick = Tick {
                    time,
                    q: &q,
                    qd: &qd,
                    qdd: &out.qdd,
                    qd_command: &qd,
                    wrench: &w,
                    reference: &r,
                    diagnostics: &d,
                };
                let _ = rec.record(&tick);
                let _ = rec.record_transforms(time, &chain, &q);
            }
            2 => {
                let b = SceneBox {
                    id: text(&mut u),
                    position: Vector3::new(value(&mut u, 0.0, 1.0), 0.0, value(&mut u, 0.0, 1.0)),
                    rotation: Rotation3::from_euler_angles(value(&mut u, 0.0, 3.0), 0.0, 0.0),
                    size: Vector3::new(0.1, value(&mut u, 0.1, 1.0), 0.01),
                    color: [value(&mut u, 0.5, 1.0), 0.5, 0.5, 1.0],
                };
                let _ = rec.record_scene(time, &[b]);
            }
            _ => {
                let w = vector(&mut u, &wrench, 100.0);
                let _ = rec.record_raw_wrench(time, &w);
            }
        }
    }
    assert!(rec.finish().is_ok(), "finishing an in-memory log failed");
    let bytes = buffer.0.borrow().get_ref().clone();
    let mut read_back = Vec::new();
    for message in
        mcap::MessageStream::new(&bytes).unwrap_or_else(|e| unreachable!("not an MCAP file: {e}"))
    {
        let message = message.unwrap_or_else(|e| unreachable!("an unreadable message: {e}"));
        let json: serde_json::Value = serde_json::from_slice(&message.data)
            .unwrap_or_else(|e| unreachable!("{}: not JSON ({e})", message.channel.topic));
        if message.channel.topic == "/log" {
            read_back.push(json["message"].as_str().unwrap_or_default().to_owned());
        }
    }
    assert_eq!(read_back, logged, "log messages did not round-trip");
}
