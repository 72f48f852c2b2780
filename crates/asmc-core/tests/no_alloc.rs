//! Per-tick kinematics and the hierarchy allocate nothing once the chain is built, proven with
//! a counting global allocator.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::hierarchy::{DEFAULT_TOLERANCE, Hierarchy, RowMask, pseudo_inverse};
use common::counting_alloc::{CountingAlloc, allocations_in};
use common::random::Rng;
use nalgebra::{SMatrix, SVector};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn pose_and_jacobians_do_not_allocate() {
    let chain = common::sawyer();
    let q = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    let qd = SVector::<f64, 7>::from([0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7]);

    // The counter itself works: a Vec allocates.
    let (n, _) = allocations_in(|| vec![1u8; 16]);
    assert!(n >= 1, "the counting allocator saw no allocation");

    let (n, _) = allocations_in(|| chain.pose(&q));
    assert_eq!(n, 0, "pose allocated");
    let (n, k) = allocations_in(|| chain.kinematics(&q, &qd));
    assert_eq!(n, 0, "kinematics allocated");
    let k = k.unwrap();
    let (n, _) = allocations_in(|| {
        (
            k.analytic_jacobian(),
            k.rpy_map(),
            k.pose_vector(),
            k.pose.rpy(),
        )
    });
    assert_eq!(n, 0, "analytic Jacobian allocated");
    let (n, _) = allocations_in(|| {
        (
            chain.lower_limits(),
            chain.upper_limits(),
            chain.velocity_limits(),
        )
    });
    assert_eq!(n, 0, "limits allocated");
    // Errors are values too: no allocation on bad input.
    let mut bad = q;
    bad[3] = f64::NAN;
    let (n, r) = allocations_in(|| chain.kinematics(&bad, &qd));
    assert_eq!(n, 0, "an error allocated");
    assert!(r.is_err());
}

#[test]
fn hierarchy_and_pseudo_inverse_do_not_allocate() {
    let mut g = Rng::new(11);
    let absolute = Hierarchy::<7>::new(DEFAULT_TOLERANCE).unwrap();
    // With a relative tolerance too: one more Jacobi SVD a level.
    let relative = absolute.clone().with_relative_tolerance(0.05).unwrap();
    let a1: SMatrix<f64, 5, 7> = g.matrix();
    let a2: SMatrix<f64, 6, 7> = g.matrix();
    let deficient: SMatrix<f64, 6, 7> = g.matrix_of_rank(3);
    let (b1, b2, b3) = (g.vector::<5>(), g.vector::<6>(), g.vector::<7>());
    let cases = [(a2, RowMask::ALL), (deficient, RowMask::ALL.with(4, false))];
    for (mut h, (a2, mask)) in [absolute, relative]
        .into_iter()
        .flat_map(|h| cases.map(|c| (h.clone(), c)))
    {
        let (n, _) = allocations_in(|| {
            h.reset();
            let l1 = h.add_task(&a1, &b1, mask).unwrap();
            let l2 = h.add_task(&a2, &b2, RowMask::ALL).unwrap();
            let l3 = h.add_identity_task(&b3).unwrap();
            (
                l1.rank,
                l2.rank,
                l3.rank,
                h.solution(),
                h.null_space_projector(),
            )
        });
        assert_eq!(n, 0, "a hierarchy solve allocated");
        // Both paths of the decomposition (QR fast path and Jacobi SVD).
        let (n, p) = allocations_in(|| pseudo_inverse(&a2, DEFAULT_TOLERANCE));
        assert_eq!(n, 0, "pseudo_inverse allocated");
        assert!(p.is_ok());
    }
}

#[test]
fn the_wrench_pipeline_does_not_allocate() {
    use asmc_core::wrench::{PipelineConfig, ToolLoad, WrenchPipeline, from_base};
    use nalgebra::{Rotation3, Vector3, Vector6};
    let mut config = PipelineConfig {
        cutoff_hz: Some(10.0),
        ..PipelineConfig::default()
    };
    config.load = ToolLoad {
        mass: 0.3,
        com: Vector3::new(0.0, 0.01, 0.03),
    };
    let mut p = WrenchPipeline::new(config).unwrap();
    let r = Rotation3::from_euler_angles(0.1, -0.2, 0.3);
    let raw = Vector6::new(1.0, -2.0, 3.0, 0.1, -0.2, 0.3);
    let (n, w) = allocations_in(|| (p.update(&raw, &r), p.update(&raw, &r)));
    assert_eq!(n, 0, "the pipeline allocated");
    assert!(w.0.is_ok() && w.1.is_ok());
    let (n, _) = allocations_in(|| from_base(&raw, &Vector3::zeros(), &r, &Vector3::x()));
    assert_eq!(n, 0, "from_base allocated");
    let mut bad = raw;
    bad[2] = f64::NAN;
    let (n, e) = allocations_in(|| p.update(&bad, &r));
    assert_eq!(n, 0, "an error allocated");
    assert!(e.is_err());
}

#[test]
fn the_drivers_tick_does_not_allocate() {
    the_drivers_tick_does_not_allocate_with(asmc_core::asmc::Config::sawyer());
    // §7.4's Jacobian error with S drawn at random (rows 4–6 each tick).
    let mut config = asmc_core::asmc::Config::sawyer();
    config.jacobian_error = 0.05;
    config.jacobian_error_signs = 5;
    the_drivers_tick_does_not_allocate_with(config);
}

fn the_drivers_tick_does_not_allocate_with(config: asmc_core::asmc::Config<7>) {
    use asmc_core::asmc::Asmc;
    use asmc_core::command::CommandLimits;
    use asmc_core::driver::{Driver, DriverConfig, Reading, Status, WrenchReading};
    use asmc_core::wrench::{PipelineConfig, ToolLoad};
    use nalgebra::{Vector3, Vector6};
    let chain = common::sawyer();
    let pipeline = PipelineConfig {
        cutoff_hz: Some(10.0),
        load: ToolLoad {
            mass: 0.3,
            com: Vector3::new(0.0, 0.01, 0.03),
        },
        ..PipelineConfig::default()
    };
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
    let mut dc = DriverConfig::new(limits, pipeline, config.ts);
    dc.tare_ticks = 2;
    let (q, pose) = (config.posture.q0, chain.pose(&config.posture.q0).unwrap());
    let ctl = Asmc::new(chain, config).unwrap();
    let mut driver = Driver::new(ctl, dc).unwrap();
    let raw = Vector6::new(0.1, -0.2, -2.0, 0.01, -0.02, 0.0);
    let mut reading = Reading::new(
        q,
        SVector::zeros(),
        WrenchReading::Sensor(raw),
        pose.to_vector(),
    );
    // The tare's two ticks, then the controller's, then a stale state.
    let mut statuses = Vec::with_capacity(8);
    for age in [0.0, 0.0, 0.0, 0.0, 1.0, 1.0] {
        reading.state_age = age;
        let (n, t) = allocations_in(|| driver.tick(&reading));
        assert_eq!(n, 0, "a driver tick allocated ({:?})", t.status);
        statuses.push(t.status);
    }
    assert_eq!(
        statuses[..4],
        [
            Status::Taring,
            Status::Taring,
            Status::Running,
            Status::Running
        ]
    );
    assert!(matches!(statuses[5], Status::Stopped(_)));
}

#[test]
fn a_tool_calibration_does_not_allocate() {
    use asmc_core::calibration::Calibration;
    use nalgebra::{Rotation3, Vector3, Vector6};
    let mut cal = Calibration::new(Vector3::new(0.0, 0.0, -9.81));
    let (n, _) = allocations_in(|| {
        for k in 0..8 {
            let r = Rotation3::from_euler_angles(0.7 * f64::from(k), 0.3 * f64::from(k % 3), 0.1);
            let raw = Vector6::new(0.1, 0.2, 0.3 + f64::from(k), 0.0, 0.01, 0.0);
            cal.add(&raw, &r).unwrap();
        }
    });
    assert_eq!(n, 0, "add allocated");
    let (n, est) = allocations_in(|| cal.solve());
    assert_eq!(n, 0, "solve allocated");
    assert!(est.is_ok());
}
