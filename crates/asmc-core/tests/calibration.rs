//! Tool calibration (`asmc_core::calibration`) against the statics of a
//! tool hanging from a sensor (`common::sensor`, written from the tool's
//! free body): exact without noise, within the noise's reach with it, the
//! poses' excitation (singular about the vertical, weak for close poses),
//! its errors, and the calibrated pipeline reading zero in the air.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::calibration::{Calibration, CalibrationError};
use asmc_core::safety::Fault;
use asmc_core::wrench::{PipelineConfig, STANDARD_GRAVITY, ToolLoad, WrenchPipeline};
use common::random::Rng;
use common::sensor::sensor_reading;
use nalgebra::{Rotation3, Vector3, Vector6};

const G: Vector3<f64> = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);

/// A tool, a mount and a bias drawn at random.
fn setup(g: &mut Rng) -> (ToolLoad, Rotation3<f64>, Vector3<f64>, Vector6<f64>) {
    let load = ToolLoad {
        mass: 0.05 + 2.0 * g.uniform(),
        com: Vector3::new(g.normal(), g.normal(), g.normal()) * 0.03,
    };
    let mount = Rotation3::from_euler_angles(g.normal(), g.normal(), g.normal());
    let offset = Vector3::new(g.normal(), g.normal(), g.normal()) * 0.05;
    let bias = Vector6::from_fn(|_, _| g.normal());
    (load, mount, offset, bias)
}

/// What the sensor reads at rest out of contact, the tool at `pose`.
fn reading(
    pose: &Rotation3<f64>,
    (load, mount, offset, bias): &(ToolLoad, Rotation3<f64>, Vector3<f64>, Vector6<f64>),
) -> Vector6<f64> {
    sensor_reading(
        pose,
        &Vector3::new(0.4, 0.1, 0.3),
        mount,
        offset,
        load,
        &G,
        &Vector6::zeros(),
        bias,
    )
}

/// Tool orientations spread over the sphere (the tool pointing down,
/// sideways, up, turned about its axis).
fn poses() -> Vec<Rotation3<f64>> {
    let mut out = Vec::new();
    for (roll, pitch) in [
        (3.1, 0.0),
        (2.4, 0.0),
        (3.1, 0.7),
        (2.4, -0.7),
        (1.57, 0.0),
        (1.57, 1.57),
        (0.0, 0.0),
        (-1.57, 0.4),
    ] {
        for yaw in [0.0, 1.6] {
            out.push(Rotation3::from_euler_angles(roll, pitch, yaw));
        }
    }
    out
}

#[test]
fn noise_free_poses_give_the_tool_and_the_bias_exactly() {
    let mut g = Rng::new(11);
    for _ in 0..50 {
        let s = setup(&mut g);
        let mut cal = Calibration::new(G);
        for pose in poses() {
            cal.add(&reading(&pose, &s), &(pose * s.1)).unwrap();
        }
        let est = cal.solve().unwrap();
        assert!(
            (est.load.mass - s.0.mass).abs() < 1e-9,
            "{} vs {}",
            est.load.mass,
            s.0.mass
        );
        assert!((est.load.com - s.0.com).norm() < 1e-9);
        assert!((est.bias - s.3).amax() < 1e-9);
        // (From the normal equations: rounding leaves about 1e-7.)
        assert!(
            est.residual_force < 1e-6 && est.residual_torque < 1e-6,
            "{} {}",
            est.residual_force,
            est.residual_torque
        );
        assert!(est.warning().is_none(), "excitation {}", est.excitation);
        assert_eq!(est.poses, 16);
    }
}

#[test]
fn noisy_readings_give_estimates_within_the_noise_and_its_residual() {
    // A 0.35 kg tool; each pose's reading a mean with 0.01 N, 0.0005 N·m
    // of noise left (a Nano25 averaged over a fraction of a second).
    let mut g = Rng::new(5);
    let mut s = setup(&mut g);
    s.0.mass = 0.35;
    let mut cal = Calibration::new(G);
    for pose in poses() {
        let noise = Vector6::from_fn(|i, _| g.normal() * if i < 3 { 0.01 } else { 0.0005 });
        cal.add(&(reading(&pose, &s) + noise), &(pose * s.1))
            .unwrap();
    }
    let est = cal.solve().unwrap();
    assert!(
        (est.load.mass / s.0.mass - 1.0).abs() < 0.02,
        "mass {}",
        est.load.mass
    );
    assert!(
        (est.load.com - s.0.com).norm() < 0.002,
        "com {}",
        est.load.com
    );
    assert!((est.bias - s.3).fixed_rows::<3>(0).amax() < 0.05);
    // The residual measures the noise (a fit of 10 parameters to 96 rows).
    assert!(
        est.residual_force > 0.004 && est.residual_force < 0.015,
        "{}",
        est.residual_force
    );
    assert!(est.residual_torque > 0.0002 && est.residual_torque < 0.0008);
}

#[test]
fn poses_that_do_not_turn_gravity_are_refused_or_flagged() {
    let mut g = Rng::new(2);
    let s = setup(&mut g);
    // About the vertical only: gravity stays put in the sensor's axes, the
    // weight cannot be told from the bias.
    let mut cal = Calibration::new(G);
    for yaw in [0.0, 0.8, 1.6, 2.4, 3.2, 4.0] {
        let pose = Rotation3::from_euler_angles(3.1, 0.0, yaw);
        cal.add(&reading(&pose, &s), &(pose * s.1)).unwrap();
    }
    match cal.solve() {
        Err(e @ CalibrationError::NotExcited { .. }) => {
            assert!(e.to_string().contains("turn the tool"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // Six poses within 2° of one another: solvable, but flagged.
    let mut cal = Calibration::new(G);
    for k in 0..6 {
        let a = 0.035 * f64::from(k) / 5.0;
        let pose = Rotation3::from_euler_angles(3.1 + a, a * 0.5, 1.6 * f64::from(k));
        cal.add(&reading(&pose, &s), &(pose * s.1)).unwrap();
    }
    let est = cal.solve().unwrap();
    let w = est.warning().expect("a warning");
    assert!(w.to_string().contains("barely excite"), "{w}");
    // Too few poses, and a NaN that adds nothing.
    let mut cal = Calibration::new(G);
    let pose = poses()[0];
    cal.add(&reading(&pose, &s), &pose).unwrap();
    assert_eq!(cal.solve(), Err(CalibrationError::TooFewPoses { poses: 1 }));
    let mut bad = reading(&pose, &s);
    bad[4] = f64::NAN;
    assert_eq!(
        cal.add(&bad, &pose),
        Err(Fault::NonFinite {
            field: "raw",
            index: 4
        })
    );
    assert_eq!(cal.poses(), 1);
}

#[test]
fn the_calibrated_pipeline_reads_nothing_in_the_air() {
    let mut g = Rng::new(9);
    let s = setup(&mut g);
    let mut cal = Calibration::new(G);
    for pose in poses() {
        cal.add(&reading(&pose, &s), &(pose * s.1)).unwrap();
    }
    let est = cal.solve().unwrap();
    let p = WrenchPipeline::new(PipelineConfig {
        mount_rotation: *s.1.matrix(),
        mount_translation: s.2,
        load: est.load,
        bias: est.bias,
        ..PipelineConfig::default()
    })
    .unwrap();
    for _ in 0..20 {
        let pose = Rotation3::from_euler_angles(3.0 * g.normal(), g.normal(), 3.0 * g.normal());
        // sensor_reading takes ᵗRₛ, the pipeline gives the tool wrench.
        let w = p.compensate(&reading(&pose, &s), &pose).unwrap();
        assert!(w.amax() < 1e-9, "{w}");
    }
}
