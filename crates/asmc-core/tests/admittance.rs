//! The admittance baseline (39)–(44): sign, options, validation, allocation,
//! and holding the force on the same plant as the ASMC.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::admittance::{Admittance, AdmittanceConfig};
use asmc_core::asmc::Input;
use common::counting_alloc::{CountingAlloc, allocations_in};
use common::plant::{Scene, mean, simulate};
use nalgebra::{SVector, Vector6};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

type Q = SVector<f64, 7>;

fn first_tick_tool_acceleration(config: AdmittanceConfig<7>, wrench: Vector6<f64>) -> Vector6<f64> {
    let q0 = config.posture.q0;
    let mut ctl = Admittance::new(common::sawyer(), config).unwrap();
    let k = common::sawyer().kinematics(&q0, &Q::zeros()).unwrap();
    let out = ctl
        .step(&Input::new(q0, Q::zeros(), wrench, k.pose_vector()))
        .unwrap();
    k.jacobian_tool * out.qdd
}

#[test]
fn too_little_force_accelerates_the_tool_into_the_surface() {
    let a = first_tick_tool_acceleration(
        AdmittanceConfig::paper(),
        Vector6::new(0.0, 0.0, -5.0, 0.0, 0.0, 0.0),
    );
    // (39): Md z̈ = ΔFz = +10 N on 48 kg.
    assert!((a[2] - 10.0 / 48.0).abs() < 1e-9, "{a:?}");
}

#[test]
fn lateral_forces_are_yielded_to_unless_ignored() {
    let f = Vector6::new(10.0, 0.0, -15.0, 0.0, 0.0, 0.0);
    let a = first_tick_tool_acceleration(AdmittanceConfig::paper(), f);
    assert!((a[0] - 10.0 / 37.0).abs() < 1e-9, "{a:?}");
    let mut c = AdmittanceConfig::paper();
    c.ignore_lateral_forces = true;
    let a = first_tick_tool_acceleration(c, f);
    assert!(a[0].abs() < 1e-9, "{a:?}");
}

#[test]
fn config_errors_name_the_field() {
    let mut c = AdmittanceConfig::paper();
    c.kd[2] = 10.0;
    assert_eq!(
        Admittance::new(common::sawyer(), c).unwrap_err().field,
        "kd"
    );
    let mut c = AdmittanceConfig::paper();
    c.md[4] = 0.0;
    assert_eq!(
        Admittance::new(common::sawyer(), c).unwrap_err().field,
        "md"
    );
    let mut c = AdmittanceConfig::paper();
    c.fz_ref = 1.0;
    assert_eq!(
        Admittance::new(common::sawyer(), c).unwrap_err().field,
        "fz_ref"
    );
}

#[test]
fn a_tick_allocates_nothing() {
    let c = AdmittanceConfig::paper();
    let q0 = c.posture.q0;
    let mut ctl = Admittance::new(common::sawyer(), c).unwrap();
    let p = common::sawyer()
        .kinematics(&q0, &Q::zeros())
        .unwrap()
        .pose_vector();
    let qd = Q::from_element(0.1);
    let input = Input::new(q0, qd, Vector6::new(3.0, -2.0, -10.0, 0.1, 0.0, 0.0), p);
    let (n, r) = allocations_in(|| ctl.step(&input));
    assert!(r.is_ok());
    assert_eq!(n, 0, "a tick allocated");
}

#[test]
fn the_admittance_controller_holds_the_force_on_the_same_plant() {
    let c = AdmittanceConfig::paper();
    let (q0, ts) = (c.posture.q0, c.ts);
    let mut ctl = Admittance::new(common::sawyer(), c).unwrap();
    let tr = simulate(
        &common::sawyer(),
        q0,
        ts,
        10.0,
        &Scene::resting(0.0006),
        |i| ctl.step(i),
    );
    let tail = tr.at(5.0);
    let m = mean(tr.wrench[tail..].iter().map(|w| w[2]));
    let worst = tr.wrench[tail..]
        .iter()
        .map(|w| (w[2] + 15.0).abs())
        .fold(0.0, f64::max);
    println!("CAC: Fz mean {m:.3} N, worst error {worst:.3} N");
    assert!((m + 15.0).abs() < 0.5, "mean Fz {m}");
    assert!(worst < 2.0, "Fz strays {worst} N");
    let tilt = tr.wrench[tail..]
        .iter()
        .map(|w| w[3].abs().max(w[4].abs()))
        .fold(0.0, f64::max);
    assert!(tilt < 0.05, "|Fα|, |Fβ| up to {tilt} N·m");
}
