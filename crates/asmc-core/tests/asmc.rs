//! The ASMC controller: signs on the first tick (the sign note of
//! `EQUATIONS.md`), typed faults, validation, allocation-freedom, and closed
//! loops on a simple plant: the Sawyer chain as a double integrator
//! (`q̈ = q̈c`, Ts = 20 ms) pressing on a linear spring surface.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::asmc::{Asmc, Config, Fault, Input, Phase, Reference};
use asmc_core::{Chain, Kinematics};
use common::counting_alloc::{CountingAlloc, allocations_in};
use common::plant::{SURFACE_STIFFNESS, Scene, Trace, mean, simulate};
use nalgebra::{SVector, Vector6};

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

/// The gains of the lateral row x on the first tick, the tool moving at
/// `vx` (tool axes) while the obstacle pushes it towards −x past Fx,max.
fn first_tick_x_gains(reaching_floor: Option<f64>, vx: f64) -> (f64, f64) {
    let mut config = in_contact();
    config.reaching_floor = reaching_floor;
    let q0 = config.posture.q0;
    let k = kin(&q0, &Q::zeros());
    let twist = Vector6::new(vx, 0.0, 0.0, 0.0, 0.0, 0.0);
    let qd = k.jacobian_tool.pseudo_inverse(1e-12).unwrap() * twist;
    let mut ctl = controller(config);
    let wrench = Vector6::new(-26.0, 0.0, -15.0, 0.0, 0.0, 0.0);
    let out = ctl
        .step(&Input::new(q0, qd, wrench, k.pose_vector()))
        .unwrap();
    let d = out.diagnostics;
    assert!(d.active.contains(3), "the x row must be active");
    (d.weights[3], d.gains[3])
}

#[test]
fn the_reaching_floor_lets_the_lateral_row_outrun_the_penetration() {
    let u_plus = in_contact().u_plus;
    // Paper's law: W̄ = 0.069 (no history yet, so no adaptation): 4 mm/s of yield.
    let (w, g) = first_tick_x_gains(None, 0.05);
    assert!(
        (w - 0.069).abs() < 1e-12 && (g - 0.069 * u_plus).abs() < 1e-12,
        "{w} {g}"
    );
    // With the floor: 1.5 × 50 mm/s into the obstacle (+x, pushed back −x),
    // plus φ / (k T) = 6 N / (2 kN/m × 0.1 s) = 30 mm/s to take the excess back.
    let (w, g) = first_tick_x_gains(Some(1.5), 0.05);
    assert!(
        (w - 0.069).abs() < 1e-12,
        "the adaptive weight is left alone: {w}"
    );
    assert!((g - (1.5 * 0.05 + 0.03)).abs() < 1e-9, "effective gain {g}");
    // Moving away from the obstacle: only the excess is taken back.
    let (_, g) = first_tick_x_gains(Some(1.5), -0.05);
    assert!((g - 0.03).abs() < 1e-9, "{g}");
    let mut c = in_contact();
    c.reaching_floor = Some(0.5);
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "reaching_floor"
    );
    c.reaching_floor = Some(1.5);
    for field in ["reaching_stiffness", "reaching_time"] {
        let mut bad = c;
        match field {
            "reaching_stiffness" => bad.reaching_stiffness = 0.0,
            _ => bad.reaching_time = -1.0,
        }
        assert_eq!(Asmc::new(common::sawyer(), bad).unwrap_err().field, field);
    }
}

#[test]
fn the_reaching_floor_reads_an_obstacle_moving_in_from_the_rate_term() {
    // The tool at rest, |Fx| rising by 2 N a tick (100 N/s): φ = σ + K σ̇
    // = 3 + 0.15 × 100 = 18 N, taken back at 18 N / (2 kN/m × 0.1 s) = 90 mm/s.
    let mut config = in_contact();
    config.reaching_floor = Some(1.5);
    config.rate_filter_hz = None;
    let q0 = config.posture.q0;
    let pose = kin(&q0, &Q::zeros()).pose_vector();
    let mut ctl = controller(config);
    let push = |fx: f64| {
        Input::new(
            q0,
            Q::zeros(),
            Vector6::new(fx, 0.0, -15.0, 0.0, 0.0, 0.0),
            pose,
        )
    };
    let first = ctl.step(&push(-21.0)).unwrap().diagnostics;
    assert!(
        (first.gains[3] - 1.0 / 200.0).abs() < 1e-12,
        "no rate yet: {}",
        first.gains[3]
    );
    let second = ctl.step(&push(-23.0)).unwrap().diagnostics;
    assert!(second.active.contains(3));
    assert!(
        (second.gains[3] - 18.0 / 200.0).abs() < 1e-9,
        "{}",
        second.gains[3]
    );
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
    let config = Config {
        relative_tolerance: None,
        rate_filter_hz: None,
        jacobian_error: 0.0,
        reaching_floor: None,
        ..s.with_posture(asmc_core::asmc::Posture::<1> {
            kv: 0.5,
            kp: 1.0,
            q0: SVector::zeros(),
        })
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

/// A period outside 0.1 ms–1 s is refused by both controllers and the
/// velocity command (fuzzing found a denormal `ts` accepted: σ̇ = Δσ / Ts
/// overflowed and φ came back infinite in an accepted tick).
#[test]
fn a_period_outside_its_range_is_refused() {
    use asmc_core::admittance::{Admittance, AdmittanceConfig};
    use asmc_core::command::{CommandLimits, VelocityCommand};
    use asmc_core::tick::{MAX_PERIOD, MIN_PERIOD};
    for ts in [3.48e-311, 0.5 * MIN_PERIOD, 2.0 * MAX_PERIOD, f64::NAN] {
        let mut c = Config::sawyer();
        c.ts = ts;
        let e = Asmc::new(common::sawyer(), c).unwrap_err();
        assert_eq!(e.field, "ts", "{ts}");
        let mut a = AdmittanceConfig::paper();
        a.ts = ts;
        assert_eq!(
            Admittance::new(common::sawyer(), a).unwrap_err().field,
            "ts"
        );
        let limits =
            CommandLimits::from_chain(&common::sawyer(), nalgebra::SVector::repeat(50.0), None);
        assert!(VelocityCommand::new(limits, ts).is_err());
    }
    for ts in [MIN_PERIOD, 0.001, 0.02, MAX_PERIOD] {
        let mut c = Config::sawyer();
        c.ts = ts;
        assert!(Asmc::new(common::sawyer(), c).is_ok(), "{ts}");
    }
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
    for bad in [1.0, -0.1, f64::NAN] {
        let mut c = Config::sawyer();
        c.relative_tolerance = Some(bad);
        let e = Asmc::new(common::sawyer(), c).unwrap_err();
        assert_eq!(e.field, "relative_tolerance", "{bad}");
        let mut a = asmc_core::admittance::AdmittanceConfig::paper();
        a.relative_tolerance = Some(bad);
        assert_eq!(a.validate().unwrap_err().field, "relative_tolerance");
    }
    let mut c = Config::sawyer();
    c.level1_scale[2] = 0.0;
    assert_eq!(
        Asmc::new(common::sawyer(), c).unwrap_err().field,
        "level1_scale"
    );
    assert!(Config::paper().validate().is_ok());
}

#[test]
fn an_adaptation_faster_than_one_a_tick_is_refused() {
    use asmc_core::gains::GainMode;
    // Found by fuzzing (corpus `found-huge-leak`): μ = λ = 1e300 on the x
    // row was accepted, and two ticks later W̄x was ∞ on an accepted tick.
    let ts = Config::sawyer().ts;
    for (mu, leak, field) in [
        (1e300, 0.0, "gain_modes.mu"),
        (1.01 / ts, 0.0, "gain_modes.mu"),
        (0.02, 1e300, "gain_modes.leak"),
        (0.02, 1.01 / ts, "gain_modes.leak"),
    ] {
        let mut c = Config::sawyer();
        c.gain_modes[3] = GainMode::Adaptive {
            mu,
            window: 5,
            leak,
        };
        assert_eq!(
            c.validate().unwrap_err().field,
            field,
            "mu {mu}, leak {leak}"
        );
    }
    // At the bound itself: accepted (a weight moves by 1 a tick, the leak
    // takes the whole distance to W̄(0)).
    let mut c = Config::sawyer();
    c.gain_modes[3] = GainMode::Adaptive {
        mu: 1.0 / ts,
        window: 1,
        leak: 1.0 / ts,
    };
    assert!(c.validate().is_ok());
}

#[test]
fn a_rate_constant_past_its_bound_is_refused_and_at_it_phi_stays_finite() {
    use asmc_core::constraints::MAX_RATE_CONSTANT;
    assert_eq!(MAX_RATE_CONSTANT, 100.0 * asmc_core::tick::MAX_PERIOD); // as documented
    // Found by fuzzing (corpus `found-huge-rate-constant`): K = 1.4e306 on
    // the z row was accepted, and φz = K σ̇z was −∞ on an accepted tick.
    for k in [1.4e306, 1.01 * MAX_RATE_CONSTANT, -0.1, f64::INFINITY] {
        let mut c = Config::sawyer();
        c.targets.k[0] = k;
        assert_eq!(c.validate().unwrap_err().field, "targets.k", "K {k}");
    }
    // At the bound, the shortest period and the largest force step a normal
    // force limit of 1e300 N lets through: φ stays finite.
    let mut c = in_contact();
    c.ts = asmc_core::tick::MIN_PERIOD;
    c.targets.k = [MAX_RATE_CONSTANT; 5];
    c.safety.max_normal_force = 1e300;
    let q0 = c.posture.q0;
    let pose = kin(&q0, &Q::zeros()).pose_vector();
    let mut ctl = controller(c);
    for (i, fz) in [-1.0, -0.9e300, -1.0, -0.9e300].into_iter().enumerate() {
        let w = Vector6::new(0.0, 0.0, fz, 0.0, 0.0, 0.0);
        let out = ctl.step(&Input::new(q0, Q::zeros(), w, pose)).unwrap();
        let phi = out.diagnostics.phi;
        assert!(phi.iter().all(|x| x.is_finite()), "Fz {fz}: φ {phi:?}");
        // From the second tick the step's σ̇z (±9e303 N/s) is in φz.
        assert!(i == 0 || phi[0].abs() > 1e305, "tick {i}: φ {phi:?}");
    }
}

#[test]
fn an_effective_gain_that_overflows_is_refused_and_never_returned() {
    // Found by fuzzing (corpus `found-infinite-gain`): W̄x = u⁺ = 1e300,
    // each finite, were accepted, and the tick returned gains[3] = W̄x u⁺
    // = ∞ (the x row inactive, so q̈c stayed finite).
    let mut c = in_contact();
    c.u_plus = 1e300;
    c.weights[3] = 1e300;
    assert_eq!(c.validate().unwrap_err().field, "u_plus");
    // A weight that is itself bad is named as such, not as the product.
    c.weights[3] = f64::INFINITY;
    assert_eq!(c.validate().unwrap_err().field, "weights");
    // A weight that grows until W̄ u⁺ overflows: every tick until then
    // returns finite gains, the one that overflows is a fault (b₁ = W̄ u⁺
    // overflows in the hierarchy, or the gains' own check).
    c.u_plus = f64::MAX / 50.0;
    c.weights[3] = 1.0;
    c.gain_modes[3] = asmc_core::gains::GainMode::Adaptive {
        mu: 1.0 / c.ts,
        window: 1,
        leak: 0.0,
    };
    c.max_weights[0] = None;
    let q0 = c.posture.q0;
    let pose = kin(&q0, &Q::zeros()).pose_vector();
    let mut ctl = controller(c);
    let mut faulted = None;
    for tick in 0..500 {
        // x beyond Fx,max: its row active and its weight growing by 1 a tick.
        let w = Vector6::new(25.0 + (tick % 2) as f64, 0.0, -15.0, 0.0, 0.0, 0.0);
        match ctl.step(&Input::new(q0, Q::zeros(), w, pose)) {
            Ok(out) => assert!(out.diagnostics.gains.iter().all(|g| g.is_finite())),
            Err(fault) => {
                faulted = Some(fault);
                break;
            }
        }
    }
    assert!(
        matches!(
            faulted,
            Some(Fault::NonFinite { field: "gains", .. } | Fault::Hierarchy(_))
        ),
        "{faulted:?}"
    );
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

fn run(config: Config<7>, seconds: f64, scene: &Scene) -> Trace {
    let chain = common::sawyer();
    let (q0, ts) = (config.posture.q0, config.ts);
    let mut ctl = controller(config);
    simulate(&chain, q0, ts, seconds, scene, |input| ctl.step(input))
}

#[test]
fn in_contact_the_force_settles_to_the_reference_within_the_band() {
    // Start pressing lightly (0.6 mm into the spring: about 5 N).
    let r = run(in_contact(), 10.0, &Scene::resting(0.0006));
    let tail = r.at(5.0);
    let band = 0.02 * 0.06 * 0.33 * SURFACE_STIFFNESS; // eq. (20), ≈ 3.4 N
    let fz = || r.wrench[tail..].iter().map(|w| w[2]);
    let m = mean(fz());
    let worst = fz().map(|f| (f + 15.0).abs()).fold(0.0, f64::max);
    println!("Fz mean {m:.3} N, worst error {worst:.3} N (band {band:.2} N)");
    assert!(
        (m + 15.0).abs() < band / 2.0,
        "mean Fz over the last 5 s = {m}"
    );
    assert!(worst < 2.0 * band, "Fz strays {worst} N from −15 N");
    let tilt = r.wrench[tail..]
        .iter()
        .map(|w| w[3].abs().max(w[4].abs()))
        .fold(0.0, f64::max);
    assert!(tilt < 0.2, "|Fα|, |Fβ| up to {tilt} N·m");
}

#[test]
fn the_approach_phase_finds_the_surface_then_holds_the_force() {
    let mut c = Config::sawyer();
    c.approach.speed = 0.01;
    // The surface 5 mm below the tool: found in about half a second.
    let r = run(c, 8.0, &Scene::resting(-0.005));
    assert_eq!(r.phases[0], Phase::Approach);
    let switch = r
        .phases
        .iter()
        .position(|&p| p == Phase::Contact)
        .expect("never reached contact");
    assert!(switch < 150, "contact after {switch} ticks");
    let m = mean(r.wrench[r.at(4.0)..].iter().map(|w| w[2]));
    assert!((m + 15.0).abs() < 2.0, "mean Fz {m}");
}

#[test]
fn a_wall_in_the_path_is_yielded_to_and_tracking_resumes_after_it() {
    // The reference runs 30 mm in +x (t = 1..4 s) into a wall 10 mm ahead,
    // stays 3 s, and comes back (t = 7..10 s). Without yielding the wall
    // would push back with 2 kN/m × 20 mm = 40 N.
    let scene = wall_scene();
    let tr = run(in_contact(), 14.0, &scene);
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
    let worst_late = tr.x_error[tr.at(12.0)..]
        .iter()
        .map(|e| e.abs())
        .fold(0.0, f64::max);
    assert!(
        worst_late < 0.002,
        "tracking error after the wall {worst_late} m"
    );
}

/// The wall of the test above: 30 mm of reference in +x into a wall 10 mm
/// ahead, and back.
fn wall_scene() -> Scene {
    Scene {
        wall: Some((0.010, 2000.0)),
        reference: Box::new(|t, p0| {
            let s = ((t - 1.0) / 3.0).clamp(0.0, 1.0) - ((t - 7.0) / 3.0).clamp(0.0, 1.0);
            let mut r = *p0;
            r[0] += 0.03 * s;
            r
        }),
        ..Scene::resting(0.0017)
    }
}

#[test]
fn level_1_in_the_authors_units_is_eq_34_with_the_weights_divided() {
    // Rows of A₁ scaled by c and b₁ not (`level1_scale`) is the same law as
    // eq. (34) with every weight — and so the adaptation step μ and the cap
    // — divided by c, as long as level 1 has full row rank: the same q̈c
    // on every tick (to round-off), the weights c times larger, the floor
    // with them. Both controllers see the inputs of one closed loop over
    // the wall, so the inequality rows, the floor and the adaptation act.
    use asmc_core::gains::GainMode;
    let scale = asmc_core::asmc::AUTHORS_LEVEL1_SCALE;
    let plain = in_contact();
    let mut scaled = plain;
    scaled.level1_scale = scale;
    for (i, &c) in scale.iter().enumerate() {
        scaled.weights[i] *= c;
        scaled.max_weights[i] = plain.max_weights[i].map(|m| m * c);
        if let GainMode::Adaptive { mu, window, leak } = plain.gain_modes[i] {
            let mu = mu * c;
            scaled.gain_modes[i] = GainMode::Adaptive { mu, window, leak };
        }
    }
    let mut other = controller(scaled);
    let (mut ticks, mut active, mut worst) = (0, 0, 0.0_f64);
    let chain = common::sawyer();
    let mut ctl = controller(plain);
    simulate(
        &chain,
        plain.posture.q0,
        plain.ts,
        10.0,
        &wall_scene(),
        |input| {
            let out = ctl.step(input)?;
            let o = other.step(input).unwrap();
            let scale_q = out.qdd.norm().max(1.0);
            worst = worst.max((out.qdd - o.qdd).norm() / scale_q);
            for (i, &c) in scale.iter().enumerate() {
                let (w, v) = (out.diagnostics.weights[i], o.diagnostics.weights[i]);
                assert!(
                    (v - c * w).abs() <= 1e-9 * v.abs().max(1.0),
                    "row {i}: {v} ≠ {c} · {w}"
                );
            }
            active += usize::from(
                out.diagnostics.active.contains(3) || out.diagnostics.active.contains(4),
            );
            ticks += 1;
            Ok(out)
        },
    );
    println!("{ticks} ticks, {active} with a lateral row active, worst |Δq̈c|/|q̈c| = {worst:.2e}");
    assert!(
        active > 20,
        "the wall never made a lateral row active ({active} ticks)"
    );
    assert!(worst < 1e-8, "q̈c differs by {worst:.2e} (relative)");
    // And the scale acts: the same weights without the division move level 1 slower.
    let mut unscaled_weights = plain;
    unscaled_weights.level1_scale = scale;
    let q0 = plain.posture.q0;
    let k = kin(&q0, &Q::zeros());
    let input = Input::new(
        q0,
        Q::zeros(),
        Vector6::new(0.0, 0.0, -5.0, 0.3, 0.0, 0.0),
        k.pose_vector(),
    );
    let fast = k.jacobian_tool * controller(plain).step(&input).unwrap().qdd;
    let slow = k.jacobian_tool * controller(unscaled_weights).step(&input).unwrap().qdd;
    assert!(
        (slow[2] - fast[2] / scale[0]).abs() < 1e-6 * fast[2].abs(),
        "z: {} vs {}",
        slow[2],
        fast[2]
    );
    assert!(
        (slow[3] - fast[3] / scale[1]).abs() < 1e-6 * fast[3].abs(),
        "α: {} vs {}",
        slow[3],
        fast[3]
    );
}

#[test]
fn a_tenfold_stiffness_drop_raises_the_z_gain_and_the_force_holds() {
    let scene = Scene {
        stiffness: Box::new(|t| {
            if t < 5.0 {
                SURFACE_STIFFNESS
            } else {
                SURFACE_STIFFNESS / 10.0
            }
        }),
        ..Scene::resting(0.0017)
    };
    let tr = run(in_contact(), 25.0, &scene);
    // On this ideal plant the sliding mode chatters tick by tick, so W̄z
    // drifts down; the drop makes φ keep its sign longer and W̄z rises
    // until the surface is reached again.
    let before = tr.weights[tr.at(5.0)][0];
    let peak = tr.weights[tr.at(5.0)..tr.at(8.0)]
        .iter()
        .map(|w| w[0])
        .fold(0.0, f64::max);
    println!("W̄z at the drop {before:.4}, peak after it {peak:.4}");
    assert!(peak > before + 0.002, "W̄z did not rise: {before} -> {peak}");
    let m = mean(tr.wrench[tr.at(15.0)..].iter().map(|w| w[2]));
    assert!((m + 15.0).abs() < 1.0, "mean Fz after the drop {m}");
}

/// §7.4: with a 15 % Jacobian error (45) the ASMC still holds the force.
#[test]
fn the_force_holds_with_a_fifteen_percent_jacobian_error() {
    let mut c = in_contact();
    c.jacobian_error = 0.15;
    let r = run(c, 10.0, &Scene::resting(0.0006));
    let m = mean(r.wrench[r.at(5.0)..].iter().map(|w| w[2]));
    println!("je = 15 %: mean Fz {m:.3} N");
    assert!((m + 15.0).abs() < 1.0, "mean Fz {m}");
}

/// The backward-difference rate term amplifies tick-to-tick noise about
/// 1 + 2K/Ts ≈ 16 times: ±1.5 N of chatter in Fx (far below Fx,max = 20 N)
/// switches the inequality on by itself. The optional low-pass on Ḟ stops
/// that.
#[test]
fn chatter_switches_the_inequality_on_unless_the_rate_is_filtered() {
    let active_ticks = |filter: Option<f64>| {
        let mut c = in_contact();
        c.rate_filter_hz = filter;
        let q0 = c.posture.q0;
        let mut ctl = controller(c);
        let p = kin(&q0, &Q::zeros()).pose_vector();
        (0..200)
            .filter(|i| {
                let fx = 1.5 * if i % 2 == 0 { 1.0 } else { -1.0 };
                let w = Vector6::new(fx, 0.0, -15.0, 0.0, 0.0, 0.0);
                let out = ctl.step(&Input::new(q0, Q::zeros(), w, p)).unwrap();
                out.diagnostics.active.contains(3)
            })
            .count()
    };
    let raw = active_ticks(None);
    let filtered = active_ticks(Some(2.0));
    println!("inequality x active: {raw} ticks raw, {filtered} filtered");
    assert!(
        raw > 50,
        "the paper's rate term should chatter the row on ({raw} ticks)"
    );
    assert_eq!(filtered, 0);
}

#[test]
fn a_trajectory_reference_and_the_error_bound() {
    let config = in_contact();
    let q0 = config.posture.q0;
    let p = kin(&q0, &Q::zeros()).pose_vector();
    let w = Vector6::new(0.0, 0.0, -15.0, 0.0, 0.0, 0.0);
    // A held pose, given as a trajectory with zero rates, is the pose
    // reference (whose differences are zero after the first tick).
    let mut a = controller(config);
    let mut b = controller(config);
    let traj = Reference::Trajectory {
        pose: p,
        velocity: Vector6::zeros(),
        acceleration: Vector6::zeros(),
    };
    for _ in 0..3 {
        let x = a.step(&Input::new(q0, Q::zeros(), w, p)).unwrap();
        let y = b
            .step(&Input {
                reference: traj,
                ..Input::new(q0, Q::zeros(), w, p)
            })
            .unwrap();
        assert_eq!(x.qdd, y.qdd);
    }
    // A reference 20 cm away is fed to level 2 as 5 cm (the bound).
    let mut far = p;
    far[0] += 0.2;
    let out = controller(config)
        .step(&Input::new(q0, Q::zeros(), w, far))
        .unwrap();
    let e = out.diagnostics.pose_error;
    assert!(
        (e.fixed_rows::<3>(0).norm() - config.tracking.max_position_error).abs() < 1e-12,
        "{e:?}"
    );
}
