//! The ASMC controller: signs on the first tick (the sign note of
//! `EQUATIONS.md`), typed faults, validation, allocation-freedom, and closed
//! loops on a simple plant: the Sawyer chain as a double integrator
//! (`q̈ = q̈c`, Ts = 20 ms) pressing on a linear spring surface.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::asmc::{Asmc, Config, Fault, Input, Phase, Reference};
use asmc_core::{Chain, Kinematics};
use common::counting_alloc::{CountingAlloc, allocations_in};
use nalgebra::{SVector, Vector3, Vector6};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

type Q = SVector<f64, 7>;

fn in_contact() -> Config<7> {
    let mut c = Config::sawyer();
    c.approach.enabled = false;
    c
}

fn controller(config: Config<7>) -> Asmc<7> {
    Asmc::new(common::sawyer(), config).unwrap()
}

fn kin(q: &Q, qd: &Q) -> Kinematics<7> {
    common::sawyer().kinematics(q, qd).unwrap()
}

/// The tool-frame acceleration the first tick commands (q̇ = 0, so
/// `d/dt (Jn q̇) = Jn q̈c`).
fn first_tick_tool_acceleration(wrench: Vector6<f64>) -> Vector6<f64> {
    let config = in_contact();
    let q0 = config.posture.q0;
    let mut ctl = controller(config);
    let k = kin(&q0, &Q::zeros());
    let out = ctl
        .step(&Input::new(q0, Q::zeros(), wrench, k.pose_vector()))
        .unwrap();
    k.jacobian_tool * out.qdd
}

#[test]
fn too_little_force_accelerates_the_tool_into_the_surface() {
    let a = first_tick_tool_acceleration(Vector6::new(0.0, 0.0, -5.0, 0.0, 0.0, 0.0));
    assert!(a[2] > 0.0, "tool z acceleration {a:?}");
    let a = first_tick_tool_acceleration(Vector6::new(0.0, 0.0, -40.0, 0.0, 0.0, 0.0));
    assert!(a[2] < 0.0, "too much force must back off: {a:?}");
}

#[test]
fn a_tilted_tool_is_turned_back_toward_perpendicular() {
    // The surface's restoring torque about tool x is positive when the tool
    // is tilted the negative way: the tool must turn positive.
    let a = first_tick_tool_acceleration(Vector6::new(0.0, 0.0, -15.0, 0.2, -0.2, 0.0));
    assert!(a[3] > 0.0 && a[4] < 0.0, "{a:?}");
}

#[test]
fn a_tool_pushed_past_the_lateral_limit_yields() {
    let a = first_tick_tool_acceleration(Vector6::new(-26.0, 0.0, -15.0, 0.0, 0.0, 0.0));
    assert!(a[0] < 0.0, "must move with the push (−x): {a:?}");
}

#[test]
fn faults_are_typed_and_leave_the_state_untouched() {
    let config = in_contact();
    let q0 = config.posture.q0;
    let mut ctl = controller(config);
    let p = kin(&q0, &Q::zeros()).pose_vector();
    let ok = Input::new(
        q0,
        Q::zeros(),
        Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0),
        p,
    );
    ctl.step(&ok).unwrap();
    let before = ctl.clone().step(&ok).unwrap();

    let mut bad = ok;
    bad.qd[2] = f64::NAN;
    assert_eq!(
        ctl.step(&bad),
        Err(Fault::NonFinite {
            field: "qd",
            index: 2
        })
    );
    let mut bad = ok;
    bad.wrench[4] = f64::INFINITY;
    assert_eq!(
        ctl.step(&bad),
        Err(Fault::NonFinite {
            field: "wrench",
            index: 4
        })
    );
    let mut bad = ok;
    bad.reference = Reference::Pose(Vector6::from_element(f64::NAN));
    assert!(matches!(
        ctl.step(&bad),
        Err(Fault::NonFinite {
            field: "reference",
            ..
        })
    ));
    let mut bad = ok;
    bad.wrench[2] = -120.0;
    let e = ctl.step(&bad).unwrap_err();
    assert_eq!(
        e,
        Fault::ForceLimit {
            axis: 2,
            value: -120.0,
            limit: 100.0
        }
    );
    assert!(e.to_string().contains("stop the arm"));
    let mut bad = ok;
    bad.wrench[1] = 60.0;
    assert!(matches!(
        ctl.step(&bad),
        Err(Fault::ForceLimit { axis: 1, .. })
    ));

    // The faults changed nothing: the next good tick is the one we had.
    assert_eq!(ctl.step(&ok).unwrap(), before);
}

#[test]
fn a_singular_level_1_is_a_fault() {
    // One joint about z: the tool can neither press (z) nor tilt (α, β), so
    // the three equality rows of A₁ are zero: rank 0 of 3.
    let urdf = r#"<robot name="one"><link name="base"/><link name="tool"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="tool"/>
      <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"#;
    let chain = Chain::<1>::from_urdf_str(urdf, "base", "tool").unwrap();
    let s = in_contact();
    let config = Config::<1> {
        ts: s.ts,
        targets: s.targets,
        u_plus: s.u_plus,
        weights: s.weights,
        gain_modes: s.gain_modes,
        tracking: s.tracking,
        posture: asmc_core::asmc::Posture {
            kv: 0.5,
            kp: 1.0,
            q0: SVector::zeros(),
        },
        tolerance: s.tolerance,
        rate_filter_hz: None,
        jacobian_error: 0.0,
        approach: s.approach,
        safety: s.safety,
    };
    let mut ctl = Asmc::new(chain, config).unwrap();
    let input = Input::new(
        SVector::zeros(),
        SVector::zeros(),
        Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0),
        Vector6::zeros(),
    );
    let e = ctl.step(&input).unwrap_err();
    assert!(
        matches!(
            e,
            Fault::Singular {
                rank: 0,
                rows: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("stop the arm"));
}

#[test]
fn config_errors_name_the_field() {
    let mut c = Config::sawyer();
    c.ts = 0.0;
    let e = Asmc::new(common::sawyer(), c).unwrap_err();
    assert_eq!(e.field, "ts");
    let mut c = Config::sawyer();
    c.weights[3] = -1.0;
    assert_eq!(Asmc::new(common::sawyer(), c).unwrap_err().field, "weights");
    let mut c = Config::sawyer();
    c.targets.fz_ref = 5.0;
    let e = Asmc::new(common::sawyer(), c).unwrap_err();
    assert_eq!(e.field, "targets.fz_ref");
    assert!(e.to_string().contains("targets.fz_ref"));
    let mut c = Config::sawyer();
    c.tracking.kv = f64::NAN;
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "tracking.kv"
    );
    let mut c = Config::sawyer();
    c.posture.q0[2] = f64::INFINITY;
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "posture.q0"
    );
    assert!(Config::paper().validate().is_ok());
}

#[test]
fn the_first_tick_sees_no_spurious_reference_acceleration() {
    let config = in_contact();
    let q0 = config.posture.q0;
    let mut ctl = controller(config);
    let p = kin(&q0, &Q::zeros()).pose_vector();
    // A reference 1 cm away: bounded error, no p̈ref ≈ ṗ/Ts spike.
    let mut r = p;
    r[0] += 0.01;
    let out = ctl
        .step(&Input::new(
            q0,
            Q::zeros(),
            Vector6::new(0.0, 0.0, -15.0, 0.0, 0.0, 0.0),
            r,
        ))
        .unwrap();
    assert!((out.diagnostics.pose_error[0] - 0.01).abs() < 1e-12);
    assert!(out.qdd.norm() < 5.0, "first tick q̈c = {:?}", out.qdd);
}

#[test]
fn a_tick_allocates_nothing() {
    let config = in_contact();
    let q0 = config.posture.q0;
    let mut ctl = controller(config);
    let p = kin(&q0, &Q::zeros()).pose_vector();
    let input = Input::new(
        q0,
        Q::zeros(),
        Vector6::new(25.0, 0.0, -10.0, 0.1, 0.0, 0.0),
        p,
    );
    let (n, r) = allocations_in(|| ctl.step(&input));
    assert!(r.is_ok());
    assert_eq!(n, 0, "a tick allocated");
}

/// A spring surface under the tool: a plane with upward normal at height
/// `height` (base frame), normal stiffness `k` (N/m) and tilt stiffness
/// `k_rot` (N·m/rad), no friction. Returns the wrench of the surface on the
/// tool in tool axes.
fn surface_wrench(k: &Kinematics<7>, height: f64, stiffness: f64, k_rot: f64) -> Vector6<f64> {
    let r = k.pose.rotation.matrix();
    let depth = height - k.pose.position.z;
    if depth <= 0.0 {
        return Vector6::zeros();
    }
    let force = Vector3::new(0.0, 0.0, stiffness * depth);
    // Restoring torque turning the tool axis z_t toward −n.
    let z_t = r.column(2).into_owned();
    let torque = z_t.cross(&Vector3::new(0.0, 0.0, -1.0)) * k_rot;
    let (f, t) = (r.transpose() * force, r.transpose() * torque);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

struct Run {
    fz: Vec<f64>,
    f_alpha: Vec<f64>,
    f_beta: Vec<f64>,
    phases: Vec<Phase>,
}

fn run(config: Config<7>, seconds: f64, height_offset: f64) -> Run {
    let ts = config.ts;
    let mut q = config.posture.q0;
    let mut qd = Q::zeros();
    let mut ctl = controller(config);
    let k0 = kin(&q, &qd);
    let p_ref = k0.pose_vector();
    let height = k0.pose.position.z + height_offset;
    let mut out = Run {
        fz: vec![],
        f_alpha: vec![],
        f_beta: vec![],
        phases: vec![],
    };
    for _ in 0..(seconds / ts) as usize {
        let k = kin(&q, &qd);
        let w = surface_wrench(&k, height, 8600.0, 27.0);
        let o = ctl
            .step(&Input::new(q, qd, w, p_ref))
            .unwrap_or_else(|e| panic!("fault: {e}"));
        qd += o.qdd * ts;
        q += qd * ts;
        out.fz.push(w[2]);
        out.f_alpha.push(w[3]);
        out.f_beta.push(w[4]);
        out.phases.push(o.diagnostics.phase);
    }
    out
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn in_contact_the_force_settles_to_the_reference_within_the_band() {
    // Start pressing lightly (0.6 mm into the spring: about 5 N).
    let r = run(in_contact(), 10.0, 0.0006);
    let tail = r.fz.len() / 2;
    let band = 0.02 * 0.06 * 0.33 * 8600.0; // eq. (20), ≈ 3.4 N
    let m = mean(&r.fz[tail..]);
    let worst = r.fz[tail..]
        .iter()
        .map(|f| (f + 15.0).abs())
        .fold(0.0, f64::max);
    println!("Fz mean {m:.3} N, worst error {worst:.3} N (band {band:.2} N)");
    assert!(
        (m + 15.0).abs() < band / 2.0,
        "mean Fz over the last 5 s = {m}"
    );
    assert!(worst < 2.0 * band, "Fz strays {worst} N from −15 N");
    let tilt = r.f_alpha[tail..]
        .iter()
        .chain(&r.f_beta[tail..])
        .map(|t| t.abs())
        .fold(0.0, f64::max);
    assert!(tilt < 0.2, "|Fα|, |Fβ| up to {tilt} N·m");
}

#[test]
fn the_approach_phase_finds_the_surface_then_holds_the_force() {
    let mut c = Config::sawyer();
    c.approach.speed = 0.01;
    // The surface 5 mm below the tool: found in about half a second.
    let r = run(c, 8.0, -0.005);
    assert_eq!(r.phases[0], Phase::Approach);
    let switch = r
        .phases
        .iter()
        .position(|&p| p == Phase::Contact)
        .expect("never reached contact");
    assert!(switch < 150, "contact after {switch} ticks");
    let tail = r.fz.len() / 2;
    let m = mean(&r.fz[tail..]);
    assert!((m + 15.0).abs() < 2.0, "mean Fz {m}");
}

/// A time-varying scene: surface height and stiffness, an optional spring
/// wall at `x = wall_x` (base frame) pushing towards −x, and the reference.
/// A reference as a function of time and the initial pose.
type ReferenceFn = Box<dyn Fn(f64, &Vector6<f64>) -> Vector6<f64>>;

struct Scene {
    stiffness: Box<dyn Fn(f64) -> f64>,
    wall: Option<(f64, f64)>,
    reference: ReferenceFn,
}

struct Trace {
    t: Vec<f64>,
    wrench: Vec<Vector6<f64>>,
    x_error: Vec<f64>,
    weights: Vec<SVector<f64, 5>>,
}

fn simulate(config: Config<7>, seconds: f64, scene: &Scene) -> Trace {
    let ts = config.ts;
    let mut q = config.posture.q0;
    let mut qd = Q::zeros();
    let mut ctl = controller(config);
    let k0 = kin(&q, &qd);
    let p0 = k0.pose_vector();
    let height = k0.pose.position.z + 0.0017; // about −15 N at 8.6 kN/m
    let mut tr = Trace {
        t: vec![],
        wrench: vec![],
        x_error: vec![],
        weights: vec![],
    };
    for i in 0..(seconds / ts) as usize {
        let t = i as f64 * ts;
        let k = kin(&q, &qd);
        let mut w = surface_wrench(&k, height, (scene.stiffness)(t), 27.0);
        if let Some((x_wall, k_wall)) = scene.wall {
            let depth = k.pose.position.x - x_wall;
            if depth > 0.0 {
                let f =
                    k.pose.rotation.matrix().transpose() * Vector3::new(-k_wall * depth, 0.0, 0.0);
                w[0] += f.x;
                w[1] += f.y;
                w[2] += f.z;
            }
        }
        let r = (scene.reference)(t, &p0);
        let o = ctl
            .step(&Input::new(q, qd, w, r))
            .unwrap_or_else(|e| panic!("t = {t}: {e}"));
        qd += o.qdd * ts;
        q += qd * ts;
        tr.t.push(t);
        tr.wrench.push(w);
        tr.x_error.push(r[0] - k.pose.position.x);
        tr.weights.push(o.diagnostics.weights);
    }
    tr
}

fn hold(_: f64, p0: &Vector6<f64>) -> Vector6<f64> {
    *p0
}

#[test]
fn a_wall_in_the_path_is_yielded_to_and_tracking_resumes_after_it() {
    // The reference runs 30 mm in +x (t = 1..4 s) into a wall 10 mm ahead,
    // stays 3 s, and comes back (t = 7..10 s). Without yielding the wall
    // would push back with 2 kN/m × 20 mm = 40 N.
    let scene = Scene {
        stiffness: Box::new(|_| 8600.0),
        wall: None,
        reference: Box::new(|t, p0| {
            let s = ((t - 1.0) / 3.0).clamp(0.0, 1.0) - ((t - 7.0) / 3.0).clamp(0.0, 1.0);
            let mut r = *p0;
            r[0] += 0.03 * s;
            r
        }),
    };
    let x0 = kin(&in_contact().posture.q0, &Q::zeros()).pose.position.x;
    let scene = Scene {
        wall: Some((x0 + 0.010, 2000.0)),
        ..scene
    };
    let tr = simulate(in_contact(), 14.0, &scene);
    let band = 0.02 * 0.06 * 0.069 * 2000.0 + 1.0;
    let worst = tr
        .wrench
        .iter()
        .map(|w| w[0].abs().max(w[1].abs()))
        .fold(0.0, f64::max);
    println!("max |Fx|, |Fy| = {worst:.2} N (limit 20 N)");
    assert!(
        worst > 15.0,
        "the wall never pressed ({worst} N): the test tests nothing"
    );
    assert!(
        worst <= 20.0 + band,
        "lateral force {worst} N beyond Fx,max + band"
    );
    // Back on the free surface the tool tracks again.
    let late: Vec<f64> =
        tr.t.iter()
            .zip(&tr.x_error)
            .filter(|(t, _)| **t > 12.0)
            .map(|(_, e)| e.abs())
            .collect();
    let worst_late = late.iter().cloned().fold(0.0, f64::max);
    assert!(
        worst_late < 0.002,
        "tracking error after the wall {worst_late} m"
    );
}

#[test]
fn a_tenfold_stiffness_drop_raises_the_z_gain_and_the_force_holds() {
    let scene = Scene {
        stiffness: Box::new(|t| if t < 5.0 { 8600.0 } else { 860.0 }),
        wall: None,
        reference: Box::new(hold),
    };
    let tr = simulate(in_contact(), 25.0, &scene);
    let at = |t: f64| tr.t.iter().position(|&x| x >= t).unwrap();
    // On this ideal plant the sliding mode chatters tick by tick, so W̄z
    // drifts down; the drop makes φ keep its sign longer and W̄z rises
    // until the surface is reached again.
    let before = tr.weights[at(5.0)][0];
    let peak = tr.weights[at(5.0)..at(8.0)]
        .iter()
        .map(|w| w[0])
        .fold(0.0, f64::max);
    println!("W̄z at the drop {before:.4}, peak after it {peak:.4}");
    assert!(peak > before + 0.002, "W̄z did not rise: {before} -> {peak}");
    let tail: Vec<f64> = tr.wrench[at(15.0)..].iter().map(|w| w[2]).collect();
    let m = mean(&tail);
    assert!((m + 15.0).abs() < 1.0, "mean Fz after the drop {m}");
}
