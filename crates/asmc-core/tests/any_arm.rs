//! Any arm: the controllers on a 6-joint chain, the UR5e of `urdf/ur5e.urdf`
//! (as a Rust driver for a UR arm would build them), on the same plant as
//! the Sawyer tests: the approach finds the surface, the force settles to
//! `Fz,ref`, a wall in the path is yielded to; the admittance baseline holds
//! the force too; and a chain of the wrong joint count is a typed error.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::admittance::{Admittance, AdmittanceConfig};
use asmc_core::asmc::{Asmc, Config, Phase, Posture};
use asmc_core::{Chain, ChainError};
use common::plant::{Scene, mean, simulate};
use nalgebra::SVector;

/// UR's "tool down" posture (python/asmc/data/arms/ur5e.toml).
fn home() -> SVector<f64, 6> {
    use core::f64::consts::FRAC_PI_2;
    SVector::from([0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0])
}

fn config() -> Config<6> {
    let s = Config::sawyer();
    s.with_posture(Posture {
        q0: home(),
        ..s.posture.resized()
    })
}

#[test]
fn a_chain_of_the_wrong_joint_count_is_a_typed_error() {
    let e = Chain::<7>::from_urdf_file(common::UR5E_URDF, "base", "tool_tip").unwrap_err();
    assert!(
        matches!(
            e,
            ChainError::JointCount {
                expected: 7,
                found: 6
            }
        ),
        "{e}"
    );
    assert_eq!(common::ur5e().joints().len(), 6);
}

#[test]
fn the_ur5e_finds_the_surface_and_holds_the_force() {
    let chain = common::ur5e();
    let c = config();
    assert!(c.validate().is_ok());
    let mut ctl = Asmc::new(chain.clone(), c).unwrap();
    // The surface 5 mm below the tool.
    let r = simulate(&chain, home(), c.ts, 10.0, &Scene::resting(-0.005), |i| {
        ctl.step(i)
    });
    assert_eq!(r.phases[0], Phase::Approach);
    assert_eq!(*r.phases.last().unwrap(), Phase::Contact);
    let m = mean(r.wrench[r.at(5.0)..].iter().map(|w| w[2]));
    assert!((m + 15.0).abs() < 1.5, "mean Fz {m}");
}

#[test]
fn the_ur5e_yields_to_a_wall_in_the_path() {
    // The reference runs 30 mm in +x into a wall 10 mm ahead (2 kN/m):
    // without yielding it would push back with 40 N.
    let chain = common::ur5e();
    let mut c = config();
    c.approach.enabled = false;
    let mut ctl = Asmc::new(chain.clone(), c).unwrap();
    let mut scene = Scene::resting(0.0006);
    scene.wall = Some((0.01, 2000.0));
    scene.reference = Box::new(|t, p0| {
        let mut p = *p0;
        p[0] += 0.03 * ((t - 1.0) / 3.0).clamp(0.0, 1.0);
        p
    });
    let r = simulate(&chain, home(), c.ts, 7.0, &scene, |i| ctl.step(i));
    let worst = r
        .wrench
        .iter()
        .map(|w| w[0].abs().max(w[1].abs()))
        .fold(0.0, f64::max);
    assert!(
        worst < 20.0 + 0.5, // measured 0.4.0: 20.18 N
        "|Fx|, |Fy| up to {worst} N against the wall"
    );
    assert!(worst > 10.0, "the wall was never met ({worst} N)");
}

#[test]
fn the_admittance_baseline_on_the_ur5e_holds_the_force() {
    let chain = common::ur5e();
    let p = AdmittanceConfig::paper();
    let c = p.with_posture(Posture {
        q0: home(),
        ..p.posture.resized()
    });
    let mut ctl = Admittance::new(chain.clone(), c).unwrap();
    let r = simulate(&chain, home(), c.ts, 10.0, &Scene::resting(0.0006), |i| {
        ctl.step(i)
    });
    let m = mean(r.wrench[r.at(6.0)..].iter().map(|w| w[2]));
    assert!((m + 15.0).abs() < 1.5, "mean Fz {m}");
}
