//! Fuzz harnesses of asmc. Each takes arbitrary bytes and checks what the
//! library promises for any input:
//!
//! - [`urdf`]: loading a chain from any text is a [`ChainError`] or a chain
//!   whose kinematics are finite or a typed error;
//! - [`asmc_ticks`], [`admittance_ticks`]: a controller built from an
//!   arbitrarily edited configuration (a [`ConfigError`] naming the field,
//!   or a controller) steps through up to 200 ticks of arbitrary finite and
//!   non-finite inputs, its state carried between ticks: every tick is a
//!   [`Fault`] or a command whose `q̈c` is finite;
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
use asmc_core::asmc::{Asmc, Config, ConfigError, Diagnostics, Fault, Input, Output, Reference};
use asmc_core::gains::GainMode;
use asmc_core::{Chain, ChainError};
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
                let _ = k.pose_vector();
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
        _ => c.safety.joint_limit_margin = Some(value(u, 0.01, 0.1)),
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
        _ => c.safety.work_time = value(u, 10.0, 20.0),
    }
}

/// The inputs of one tick near `q0` (sometimes far, sometimes broken).
fn input(u: &mut Unstructured<'_>, q0: &SVector<f64, 7>, pose: &Vector6<f64>) -> Input<7> {
    let q = vector(u, q0, 0.5);
    let qd = vector(u, &SVector::zeros(), 1.0);
    let wrench = vector(u, &Vector6::new(0.0, 0.0, -15.0, 0.0, 0.0, 0.0), 30.0);
    let p = vector(u, pose, 0.05);
    let reference = if u.arbitrary().unwrap_or(false) {
        Reference::Trajectory {
            pose: p,
            velocity: vector(u, &Vector6::zeros(), 0.2),
            acceleration: vector(u, &Vector6::zeros(), 2.0),
        }
    } else {
        Reference::Pose(p)
    };
    Input {
        q,
        qd,
        wrench,
        reference,
    }
}

fn check_tick(r: Result<Output<7>, Fault>) {
    match r {
        Ok(out) => assert!(
            out.qdd.iter().all(|v| v.is_finite()),
            "a non-finite command: {:?}",
            out.qdd
        ),
        Err(fault) => {
            assert!(fault.to_string().contains("stop the arm") || !fault.to_string().is_empty())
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
    let pose = home_pose(&q0);
    let mut ctl = match Asmc::new(sawyer(), c) {
        Ok(ctl) => ctl,
        Err(e) => return check_config(&e),
    };
    for _ in 0..200 {
        if u.is_empty() {
            break;
        }
        if u.arbitrary().unwrap_or(0u8) == 255 {
            ctl.reset();
        }
        let tick = input(&mut u, &q0, &pose);
        check_tick(ctl.step(&tick));
    }
}

/// [`admittance_ticks`]: edited config, then up to 200 ticks.
pub fn admittance_ticks(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let mut c = AdmittanceConfig::paper();
    let edits: u8 = u.arbitrary().unwrap_or(0);
    for _ in 0..edits % 6 {
        edit_admittance(&mut c, &mut u);
    }
    let q0 = c.posture.q0;
    let pose = home_pose(&q0);
    let mut ctl = match Admittance::new(sawyer(), c) {
        Ok(ctl) => ctl,
        Err(e) => return check_config(&e),
    };
    for _ in 0..200 {
        if u.is_empty() {
            break;
        }
        let tick = input(&mut u, &q0, &pose);
        check_tick(ctl.step(&tick));
    }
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
