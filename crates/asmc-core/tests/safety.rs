//! The input checks of both controllers (`Safety`, `docs/safety.md`): each
//! fault from a tick built to trigger it, the state untouched by a refused
//! tick, re-approach when contact is lost, and the safety fields validated
//! for both controllers.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::admittance::{Admittance, AdmittanceConfig};
use asmc_core::asmc::{Asmc, Config, Fault, Input, Phase};
use nalgebra::{SVector, Vector6};

fn home() -> SVector<f64, 7> {
    Config::sawyer().posture.q0
}

fn pose(q: &SVector<f64, 7>) -> Vector6<f64> {
    common::sawyer()
        .kinematics(q, &SVector::zeros())
        .unwrap()
        .pose_vector()
}

/// A contact wrench with a little noise, so it is never frozen.
fn pressing(tick: usize) -> Vector6<f64> {
    let n = 1e-3 * (tick % 5) as f64;
    Vector6::new(n, -n, -15.0 + n, 0.0, n, 0.0)
}

fn contact_asmc() -> Asmc<7> {
    let mut c = Config::sawyer();
    c.approach.enabled = false;
    Asmc::new(common::sawyer(), c).unwrap()
}

#[test]
fn a_torque_beyond_the_limit_and_a_pull_stop_both_controllers() {
    let q = home();
    let mut torque = pressing(0);
    torque[4] = 3.5;
    let mut pull = pressing(0);
    pull[2] = 6.0;
    for (w, check) in [(torque, "torque") as (Vector6<f64>, &str), (pull, "pull")] {
        let input = Input::new(q, SVector::zeros(), w, pose(&q));
        let mut a = contact_asmc();
        let mut b = Admittance::new(common::sawyer(), AdmittanceConfig::paper()).unwrap();
        for e in [a.step(&input).unwrap_err(), b.step(&input).unwrap_err()] {
            match (check, e) {
                ("torque", Fault::ForceLimit { axis: 4, limit, .. }) => assert_eq!(limit, 3.0),
                ("pull", Fault::Pull { value, limit }) => assert_eq!((value, limit), (6.0, 5.0)),
                _ => panic!("{check}: {e:?}"),
            }
            assert!(e.to_string().contains("stop the arm"), "{e}");
        }
    }
}

#[test]
fn a_frozen_wrench_stops_and_the_refused_tick_leaves_the_state_as_it_was() {
    let q = home();
    let mut ctl = contact_asmc();
    let frozen = pressing(0);
    let input = Input::new(q, SVector::zeros(), frozen, pose(&q));
    for _ in 0..10 {
        ctl.step(&input).unwrap();
    }
    let e = ctl.step(&input).unwrap_err();
    assert_eq!(e, Fault::Frozen { ticks: 10 });
    // The refused tick was not counted: the same reading is refused again,
    // and a changed one is taken; from then on it counts from zero.
    assert_eq!(ctl.step(&input).unwrap_err(), Fault::Frozen { ticks: 10 });
    let moved = Input::new(q, SVector::zeros(), pressing(1), pose(&q));
    let out = ctl.step(&moved).unwrap();
    assert!(out.qdd.iter().all(|v| v.is_finite()));
    // The same with the admittance controller.
    let mut cac = Admittance::new(common::sawyer(), AdmittanceConfig::paper()).unwrap();
    for _ in 0..10 {
        cac.step(&input).unwrap();
    }
    assert_eq!(cac.step(&input).unwrap_err(), Fault::Frozen { ticks: 10 });
}

#[test]
fn a_joint_at_its_limit_stops_both_controllers() {
    let mut q = home();
    q[1] = common::sawyer().upper_limits()[1] - 0.001;
    let input = Input::new(q, SVector::zeros(), pressing(0), pose(&q));
    let mut cac = Admittance::new(common::sawyer(), AdmittanceConfig::paper()).unwrap();
    for e in [
        contact_asmc().step(&input).unwrap_err(),
        cac.step(&input).unwrap_err(),
    ] {
        assert!(matches!(e, Fault::JointLimit { joint: 1, .. }), "{e:?}");
    }
    // Off: the same tick runs.
    let mut c = Config::sawyer();
    c.approach.enabled = false;
    c.safety.joint_limit_margin = None;
    assert!(Asmc::new(common::sawyer(), c).unwrap().step(&input).is_ok());
}

#[test]
fn lost_contact_goes_back_to_the_approach_and_a_force_brings_contact_back() {
    let q = home();
    let p = pose(&q);
    let mut ctl = contact_asmc();
    for tick in 0..5 {
        let out = ctl
            .step(&Input::new(q, SVector::zeros(), pressing(tick), p))
            .unwrap();
        assert_eq!(out.diagnostics.phase, Phase::Contact);
    }
    // Fz above −1 N for 10 ticks: approach again (9 are not enough).
    let away = |tick: usize| Vector6::new(0.0, 0.0, -0.5 + 1e-3 * tick as f64, 0.0, 0.0, 0.0);
    for tick in 0..9 {
        let out = ctl
            .step(&Input::new(q, SVector::zeros(), away(tick), p))
            .unwrap();
        assert_eq!(out.diagnostics.phase, Phase::Contact, "tick {tick}");
    }
    let out = ctl
        .step(&Input::new(q, SVector::zeros(), away(9), p))
        .unwrap();
    assert_eq!(out.diagnostics.phase, Phase::Approach);
    assert_eq!(ctl.phase(), Phase::Approach);
    // The approach moves the tool along its z axis (into the surface).
    let jn = common::sawyer()
        .kinematics(&q, &SVector::zeros())
        .unwrap()
        .jacobian_tool;
    assert!(
        (jn * out.qdd)[2] > 0.0,
        "the approach does not move along +z"
    );
    // Pressing again as hard as Fz,ref: back in contact.
    let mut back = pressing(3);
    back[2] = -15.5;
    let out = ctl.step(&Input::new(q, SVector::zeros(), back, p)).unwrap();
    assert_eq!(out.diagnostics.phase, Phase::Contact);
    // lost_ticks = 0: never.
    let mut c = Config::sawyer();
    c.approach.enabled = false;
    c.approach.lost_ticks = 0;
    let mut ctl = Asmc::new(common::sawyer(), c).unwrap();
    for tick in 0..50 {
        let out = ctl
            .step(&Input::new(q, SVector::zeros(), away(tick), p))
            .unwrap();
        assert_eq!(out.diagnostics.phase, Phase::Contact);
    }
}

#[test]
fn safety_fields_are_validated_for_both_controllers() {
    let mut c = Config::sawyer();
    c.safety.max_torque = f64::NAN;
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "safety.max_torque"
    );
    let mut c = Config::sawyer();
    c.approach.lost_force = -20.0; // below the switch force: contact would be lost at once
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "approach.lost_force"
    );
    for (field, set) in [
        (
            "safety.max_normal_force",
            (|s: &mut asmc_core::asmc::Safety| s.max_normal_force = f64::NAN) as fn(&mut _),
        ),
        ("safety.max_pull", |s| s.max_pull = -1.0),
        ("safety.work_time", |s| s.work_time = 0.0),
        ("safety.max_active_work", |s| s.max_active_work = Some(0.0)),
        ("safety.joint_limit_margin", |s| {
            s.joint_limit_margin = Some(f64::INFINITY)
        }),
    ] {
        let mut a = AdmittanceConfig::paper();
        set(&mut a.safety);
        let e = Admittance::new(common::sawyer(), a).unwrap_err();
        assert_eq!(e.field, field);
    }
}

#[test]
fn a_bounded_weight_stops_growing_at_its_bound_and_a_bound_below_the_start_is_refused() {
    let q = home();
    let mut c = Config::sawyer();
    c.approach.enabled = false;
    c.gain_modes[0] = asmc_core::gains::GainMode::Adaptive {
        mu: 5.0,
        window: 1,
        leak: 0.0,
    };
    assert_eq!(c.max_weights[0], Some(1.0));
    let mut ctl = Asmc::new(common::sawyer(), c).unwrap();
    // Fz held above its reference: φz keeps one sign and W̄z grows by 0.1 a tick.
    let mut last = 0.0;
    for tick in 0..40 {
        let mut w = pressing(tick);
        w[2] = -10.0 + 1e-3 * tick as f64;
        let out = ctl
            .step(&Input::new(q, SVector::zeros(), w, pose(&q)))
            .unwrap();
        last = out.diagnostics.weights[0];
        assert!(last <= 1.0, "tick {tick}: W̄z = {last}");
    }
    assert_eq!(last, 1.0);
    let mut c = Config::sawyer();
    c.max_weights[3] = Some(0.01); // below the initial 0.069
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "max_weights"
    );
    assert_eq!(Config::paper().max_weights, [None; 5]);
}
