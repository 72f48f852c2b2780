//! The wrench pipeline (`asmc_core::wrench`): its signs and frames against
//! the statics of a tool hanging from a sensor, written here the other way
//! round (from the tool's free body to what the sensor must read), its
//! filter, `from_base`, and its errors.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::safety::Fault;
use asmc_core::wrench::{PipelineConfig, STANDARD_GRAVITY, ToolLoad, WrenchPipeline, from_base};
use common::random::Rng;
use common::sensor::{join, sensor_reading, split};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

fn rotation(g: &mut Rng) -> Rotation3<f64> {
    Rotation3::from_euler_angles(
        3.0 * (g.uniform() - 0.5) * 2.0,
        1.4 * (g.uniform() - 0.5) * 2.0,
        3.0 * (g.uniform() - 0.5) * 2.0,
    )
}

fn vec3(g: &mut Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(g.normal(), g.normal(), g.normal()) * scale
}

#[test]
fn the_pipeline_recovers_the_environments_wrench_at_any_pose() {
    let mut g = Rng::new(7);
    for _ in 0..200 {
        let mount = rotation(&mut g);
        let config = PipelineConfig {
            mount_rotation: *mount.matrix(),
            mount_translation: vec3(&mut g, 0.05),
            load: ToolLoad {
                mass: 2.0 * g.uniform(),
                com: vec3(&mut g, 0.04),
            },
            bias: Vector6::from_fn(|_, _| g.normal()),
            ..PipelineConfig::default()
        };
        let mut p = WrenchPipeline::new(config).unwrap();
        let pose = rotation(&mut g);
        let origin = vec3(&mut g, 0.5);
        let env = Vector6::from_fn(|_, _| 10.0 * g.normal());
        let raw = sensor_reading(
            &pose,
            &origin,
            &mount,
            &config.mount_translation,
            &config.load,
            &config.gravity,
            &env,
            &config.bias,
        );
        let w = p.update(&raw, &pose).unwrap();
        assert!((w - env).amax() < 1e-9, "{w} against {env}");
    }
}

#[test]
fn a_tool_in_the_air_reads_zero_at_every_orientation() {
    let mut g = Rng::new(3);
    let config = PipelineConfig {
        load: ToolLoad {
            mass: 0.6,
            com: Vector3::new(0.005, -0.002, 0.04),
        },
        mount_translation: Vector3::new(0.0, 0.0, -0.0716),
        ..PipelineConfig::default()
    };
    let p = WrenchPipeline::new(config).unwrap();
    for _ in 0..50 {
        let pose = rotation(&mut g);
        let raw = sensor_reading(
            &pose,
            &Vector3::zeros(),
            &Rotation3::identity(),
            &config.mount_translation,
            &config.load,
            &config.gravity,
            &Vector6::zeros(),
            &Vector6::zeros(),
        );
        // The uncompensated reading is the weight: 5.9 N.
        assert!((split(&raw).0.norm() - 0.6 * STANDARD_GRAVITY).abs() < 1e-9);
        assert!(p.compensate(&raw, &pose).unwrap().amax() < 1e-12);
    }
}

#[test]
fn pressing_down_reads_negative_fz() {
    // The crate's sign: pressing the tool into a surface along tool z
    // gives Fz < 0. Tool pointing down, the surface pushes up (base +z) on
    // it with 15 N; sensor and tool axes aligned, no tool mass.
    let down = Rotation3::from_axis_angle(&Vector3::x_axis(), core::f64::consts::PI);
    let p = WrenchPipeline::new(PipelineConfig::default()).unwrap();
    let env_base = Vector6::new(0.0, 0.0, 15.0, 0.0, 0.0, 0.0);
    let env_tool = from_base(&env_base, &Vector3::zeros(), &down, &Vector3::zeros());
    assert!((env_tool[2] + 15.0).abs() < 1e-12, "{env_tool}");
    // The sensor reads the load on it: the same wrench, its own axes.
    assert!((p.compensate(&env_tool, &down).unwrap()[2] + 15.0).abs() < 1e-12);
}

#[test]
fn from_base_moves_a_wrench_to_the_tool_origin() {
    let mut g = Rng::new(5);
    for _ in 0..50 {
        let pose = rotation(&mut g);
        let origin = vec3(&mut g, 0.5);
        let env = Vector6::from_fn(|_, _| g.normal());
        // The environment's wrench about the tool origin in tool axes, then
        // in base axes about another point `at`.
        let at = vec3(&mut g, 0.5);
        let (f, t) = split(&env);
        let (fb, tb) = (pose * f, pose * t);
        let tb_at = tb + (origin - at).cross(&fb);
        let back = from_base(&join(fb, tb_at), &at, &pose, &origin);
        assert!((back - env).amax() < 1e-12);
    }
}

#[test]
fn the_filter_is_first_order_at_its_cutoff() {
    let config = PipelineConfig {
        cutoff_hz: Some(5.0),
        ts: 0.001,
        ..PipelineConfig::default()
    };
    let mut p = WrenchPipeline::new(config).unwrap();
    let r = Rotation3::identity();
    assert_eq!(p.update(&Vector6::zeros(), &r).unwrap(), Vector6::zeros());
    let step = Vector6::repeat(1.0);
    // After one time constant 1 / (2π · 5 Hz) ≈ 31.8 ms: 1 − 1/e.
    let mut y = Vector6::zeros();
    for _ in 0..32 {
        y = p.update(&step, &r).unwrap();
    }
    let alpha = 1.0 - (-2.0 * core::f64::consts::PI * 5.0 * 0.001f64).exp();
    assert!((y[0] - (1.0 - (1.0 - alpha).powi(32))).abs() < 1e-12);
    assert!((y[0] - (1.0 - (-1.0f64).exp())).abs() < 0.01, "{}", y[0]);
    p.reset();
    assert_eq!(p.update(&step, &r).unwrap(), step); // the first reading passes
}

#[test]
fn a_broken_reading_is_a_fault_and_leaves_the_filter() {
    let mut p = WrenchPipeline::new(PipelineConfig {
        cutoff_hz: Some(10.0),
        ..PipelineConfig::default()
    })
    .unwrap();
    let r = Rotation3::identity();
    let first = p.update(&Vector6::repeat(2.0), &r).unwrap();
    let mut bad = Vector6::repeat(2.0);
    bad[4] = f64::NAN;
    match p.update(&bad, &r) {
        Err(Fault::NonFinite { field, index }) => assert_eq!((field, index), ("raw", 4)),
        other => panic!("{other:?}"),
    }
    assert_eq!(p.update(&Vector6::repeat(2.0), &r).unwrap(), first);
}

#[test]
fn bad_configs_name_their_field() {
    type Edit = fn(&mut PipelineConfig);
    let cases: [(&str, Edit); 8] = [
        ("mount_rotation", |c| {
            c.mount_rotation = Matrix3::identity() * 2.0
        }),
        ("mount_rotation", |c| {
            c.mount_rotation = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0))
        }),
        ("mount_rotation", |c| c.mount_rotation[(0, 1)] = f64::NAN),
        ("load.mass", |c| c.load.mass = -0.1),
        ("load.com", |c| c.load.com[1] = f64::INFINITY),
        ("bias", |c| c.bias[5] = f64::NAN),
        ("cutoff_hz", |c| c.cutoff_hz = Some(30.0)), // Nyquist at 50 Hz ticks: 25 Hz
        ("ts", |c| c.ts = 0.0),
    ];
    for (field, edit) in cases {
        let mut c = PipelineConfig::default();
        edit(&mut c);
        let e = WrenchPipeline::new(c).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.to_string().contains(field));
    }
    let mut p = WrenchPipeline::new(PipelineConfig::default()).unwrap();
    assert_eq!(
        p.set_bias(&Vector6::repeat(f64::NAN)).unwrap_err().field,
        "bias"
    );
}

#[test]
fn a_tare_finds_the_bias_while_the_arm_moves() {
    use asmc_core::wrench::Tare;
    let mut g = Rng::new(9);
    let mount = rotation(&mut g);
    let config = PipelineConfig {
        mount_rotation: *mount.matrix(),
        mount_translation: Vector3::new(0.0, 0.0, -0.07),
        load: ToolLoad {
            mass: 0.4,
            com: Vector3::new(0.002, -0.004, 0.03),
        },
        ..PipelineConfig::default()
    };
    let mut pipeline = WrenchPipeline::new(config).unwrap();
    let bias = Vector6::new(0.4, -0.3, 1.2, 0.02, -0.01, 0.004);
    let mut tare = Tare::new(25).unwrap();
    let mut found = None;
    for i in 0..25 {
        let pose = rotation(&mut g); // the arm moves: the weight turns in the sensor
        let raw = sensor_reading(
            &pose,
            &Vector3::zeros(),
            &mount,
            &config.mount_translation,
            &config.load,
            &config.gravity,
            &Vector6::zeros(),
            &bias,
        );
        let out = tare.add(&pipeline, &raw, &pose).unwrap();
        assert_eq!(out.is_some(), i == 24);
        found = out.or(found);
    }
    let found = found.unwrap();
    assert!((found - bias).amax() < 1e-12, "{found}");
    assert_eq!(tare.count(), 0); // the next window starts empty
    use asmc_core::tick::Phase;
    use asmc_core::wrench::TareError;
    assert_eq!(
        pipeline.retare(&found, Phase::Contact),
        Err(TareError::InContact)
    );
    pipeline.retare(&found, Phase::Approach).unwrap();
    assert_eq!(pipeline.config().bias, found);
    assert!(Tare::new(0).is_err());
}

/// A re-tare during the approach barely moves the ASMC's command: the
/// approach acts on the force only through its switch to contact. Measured
/// here: the step in q̈c when a 0.5 N bias change lands on the approach's
/// reading, against the same tick without it.
#[test]
fn a_retare_in_the_approach_does_not_step_the_command() {
    use asmc_core::asmc::{Asmc, Config, Input};
    let chain = common::sawyer();
    let c = Config::sawyer();
    let q = c.posture.q0;
    let pose = chain
        .kinematics(&q, &nalgebra::SVector::zeros())
        .unwrap()
        .pose_vector();
    let mut a = Asmc::new(chain.clone(), c).unwrap();
    let mut b = Asmc::new(chain, c).unwrap();
    let air = Vector6::new(0.01, -0.02, -0.05, 0.0, 0.001, 0.0);
    let shift = Vector6::new(0.2, -0.3, 0.5, 0.003, -0.002, 0.001); // the bias change
    for i in 0..20 {
        let w = air * (1.0 + 0.01 * f64::from(i)); // a live sensor: never repeated
        let ta = a
            .step(&Input::new(q, nalgebra::SVector::zeros(), w, pose))
            .unwrap();
        let tb = b
            .step(&Input::new(
                q,
                nalgebra::SVector::zeros(),
                if i >= 10 { w + shift } else { w },
                pose,
            ))
            .unwrap();
        assert_eq!(ta.diagnostics.phase, asmc_core::tick::Phase::Approach);
        assert!(
            (ta.qdd - tb.qdd).amax() < 1e-9,
            "tick {i}: {}",
            (ta.qdd - tb.qdd).amax()
        );
    }
}
