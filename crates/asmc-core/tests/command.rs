//! The velocity command (`asmc_core::command`): the pure integrator within
//! the limits, the limits honoured under any input, a stop that ramps to
//! rest within them in the time it says, and typed errors.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use asmc_core::ConfigError;
use asmc_core::command::{CommandLimits, VelocityCommand};
use asmc_core::safety::Fault;
use nalgebra::SVector;
use proptest::prelude::*;

const TS: f64 = 0.02;
/// Rounding allowed on a limit, relative (the limits are checked on
/// differences of commands, which round; a stop's last tick may take up to
/// 1e-9 more to land on zero exactly).
const ROUND: f64 = 1e-9;

fn limits(jerk: Option<f64>) -> CommandLimits<7> {
    let chain = common::sawyer();
    CommandLimits::from_chain(
        &chain,
        SVector::from([8.0, 8.0, 10.0, 10.0, 15.0, 15.0, 20.0]),
        jerk.map(SVector::repeat),
    )
}

#[test]
fn within_the_limits_the_command_is_the_pure_integrator_bit_for_bit() {
    let mut c = VelocityCommand::new(limits(None), TS).unwrap();
    let start = SVector::from([0.1, -0.2, 0.0, 0.05, 0.3, -0.1, 0.0]);
    c.hold(&start).unwrap();
    let mut by_hand = start;
    for k in 0..200 {
        let qdd = SVector::from_fn(|i, _| 3.0 * ((k * 7 + i) as f64 * 0.37).sin());
        by_hand += qdd * TS; // q̇c,k = q̇c,k−1 + Ts q̈c (§4.6.1)
        let got = *c.update(&qdd).unwrap();
        assert_eq!(got, by_hand, "tick {k}");
    }
}

proptest! {
    #![proptest_config(common::proptest_config(64))]

    /// Whatever q̈c asks for, the command stays within its velocity limits
    /// and changes by at most amax Ts (and its acceleration by jmax Ts) a tick.
    #[test]
    fn the_limits_hold_for_any_input(
        qdds in proptest::collection::vec(proptest::array::uniform7(-500.0f64..500.0), 1..120),
        jerk in proptest::option::of(50.0f64..5000.0),
    ) {
        let l = limits(jerk);
        let mut c = VelocityCommand::new(l, TS).unwrap();
        let (mut v, mut a) = (SVector::<f64, 7>::zeros(), SVector::<f64, 7>::zeros());
        for qdd in &qdds {
            let next = *c.update(&SVector::from(*qdd)).unwrap();
            for i in 0..7 {
                prop_assert!(next[i].abs() <= l.velocity[i]);
                let acc = (next[i] - v[i]) / TS;
                prop_assert!(acc.abs() <= l.acceleration[i] * (1.0 + ROUND) + ROUND, "joint {i}: {acc}");
                if let Some(j) = jerk {
                    // The velocity limit may cut the acceleration at once;
                    // below it the jerk limit holds.
                    if next[i].abs() < l.velocity[i] && v[i].abs() < l.velocity[i] {
                        prop_assert!((acc - a[i]).abs() <= j * TS * (1.0 + 1e-9) + 1e-9, "joint {i}");
                    }
                }
                a[i] = c.acceleration()[i];
            }
            v = next;
        }
    }
}

/// Ticks of [`VelocityCommand::stop`] from `start` until at rest, checking
/// each: no overshoot through zero, |Δq̇| ≤ amax Ts, and with a jerk limit
/// |Δa| ≤ jmax Ts on every tick, the one landing on zero and the return of
/// its acceleration to 0 at rest included.
fn ramp(
    l: CommandLimits<7>,
    start: SVector<f64, 7>,
    initial_acceleration: Option<SVector<f64, 7>>,
) -> usize {
    let mut c = VelocityCommand::new(l, TS).unwrap();
    c.hold(&start).unwrap();
    if let Some(a) = initial_acceleration {
        // Reach `start` while accelerating at `a`: one update from start − Ts a.
        c.hold(&(start - a * TS)).unwrap();
        c.update(&a).unwrap();
    }
    let expected = c.stopping_time();
    let mut ticks = 0;
    while !c.at_rest() {
        let (v, a) = (*c.command(), *c.acceleration());
        let next = *c.stop();
        ticks += 1;
        assert!(ticks < 10_000, "never came to rest");
        for i in 0..7 {
            assert!(
                next[i] * v[i] >= 0.0,
                "joint {i} crossed zero: {} → {}",
                v[i],
                next[i]
            );
            assert!(
                next[i].abs() <= v[i].abs() || a[i] * v[i] > 0.0,
                "joint {i} sped up"
            );
            let acc = (next[i] - v[i]) / TS;
            assert!(
                acc.abs() <= l.acceleration[i] * (1.0 + ROUND),
                "joint {i}: {acc}"
            );
            if let Some(j) = l.jerk {
                // Every tick, the landing one and the first at rest (its
                // acceleration back to 0) included: a Franka aborts on any.
                let da = (c.acceleration()[i] - a[i]).abs();
                assert!(da <= j[i] * TS * (1.0 + 1e-9), "joint {i}: Δa {da}");
                if next[i] == 0.0 {
                    let last = c.acceleration()[i].abs();
                    assert!(
                        last <= j[i] * TS * (1.0 + 1e-9),
                        "joint {i}: lands at {last}"
                    );
                }
            }
        }
    }
    let took = ticks as f64 * TS;
    assert!(
        took <= expected + 2.0 * TS,
        "took {took} s, said {expected} s"
    );
    ticks
}

#[test]
fn a_stop_ramps_to_rest_within_the_acceleration_limit_in_the_time_it_says() {
    let l = limits(None);
    let start = SVector::from([1.0, -0.8, 0.5, 0.0, 2.0, -3.0, 0.01]);
    let ticks = ramp(l, start, None);
    // The slowest joint: 3 rad/s at 15 rad/s² is 0.2 s, ten ticks.
    assert_eq!(ticks, 10);
}

#[test]
fn a_jerk_limited_stop_builds_the_deceleration_up_and_takes_it_back() {
    let l = limits(Some(100.0));
    let start = SVector::from([1.0, -0.8, 0.5, 0.0, 2.0, -3.0, 0.01]);
    let without = ramp(limits(None), start, None);
    let with = ramp(l, start, None);
    assert!(with > without, "{with} ticks against {without}");
    // From a joint accelerating away from rest: it turns round first.
    let away = SVector::from([0.5, -0.5, 0.2, 0.0, 1.0, -1.0, 0.0]);
    let a = SVector::from([6.0, -6.0, 4.0, 0.0, 8.0, -8.0, 0.0]);
    ramp(l, away, Some(a));
}

#[test]
fn a_stop_continues_the_running_command_without_a_jump() {
    let mut c = VelocityCommand::new(limits(None), TS).unwrap();
    for _ in 0..20 {
        c.update(&SVector::repeat(4.0)).unwrap();
    }
    let before = *c.command();
    let after = *c.stop();
    for i in 0..7 {
        assert!(
            after[i] < before[i] && after[i] > 0.0,
            "joint {i}: {} → {}",
            before[i],
            after[i]
        );
        assert!((before[i] - after[i]) <= limits(None).acceleration[i] * TS * (1.0 + ROUND));
    }
}

#[test]
fn hold_starts_from_the_command_the_arm_holds_within_its_limits() {
    let l = limits(None);
    let mut c = VelocityCommand::new(l, TS).unwrap();
    c.hold(&SVector::from([0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 100.0]))
        .unwrap();
    assert_eq!(c.command()[0], 0.2);
    assert_eq!(c.command()[6], l.velocity[6]); // clamped to the URDF's 4.545 rad/s
    let held = *c.command();
    assert_eq!(*c.update(&SVector::zeros()).unwrap(), held);
}

#[test]
fn bad_input_and_bad_limits_are_typed_errors() {
    let mut c = VelocityCommand::new(limits(None), TS).unwrap();
    c.update(&SVector::repeat(1.0)).unwrap();
    let before = *c.command();
    let mut qdd = SVector::<f64, 7>::zeros();
    qdd[3] = f64::NAN;
    assert_eq!(
        c.update(&qdd),
        Err(Fault::NonFinite {
            field: "qdd",
            index: 3
        })
    );
    assert_eq!(*c.command(), before, "a refused update changed the command");
    assert_eq!(
        c.hold(&SVector::repeat(f64::INFINITY)),
        Err(Fault::NonFinite {
            field: "qd",
            index: 0
        })
    );

    let field =
        |l: CommandLimits<7>, ts: f64| VelocityCommand::new(l, ts).map(|_| ()).unwrap_err().field;
    let mut l = limits(None);
    l.velocity[2] = 0.0; // a URDF without the velocity limit
    assert_eq!(field(l, TS), "command.velocity");
    let mut l = limits(None);
    l.acceleration[0] = f64::INFINITY;
    assert_eq!(field(l, TS), "command.acceleration");
    assert_eq!(field(limits(Some(-1.0)), TS), "command.jerk");
    assert_eq!(field(limits(None), 0.0), "ts");
    let e: ConfigError = VelocityCommand::new(limits(None), f64::NAN).unwrap_err();
    assert!(e.to_string().contains("`ts`"), "{e}");
}

#[test]
fn a_stop_at_a_frankas_rate_keeps_its_jerk_limit_to_rest() {
    // Franka's FCI at 1 kHz aborts on any step of the acceleration beyond
    // jmax Ts, the last one of a stop included.
    let ts = 0.001;
    let l = CommandLimits {
        velocity: SVector::repeat(2.6),
        acceleration: SVector::repeat(9.0),
        jerk: Some(SVector::from([
            4500.0, 3375.0, 4500.0, 4500.0, 4500.0, 4500.0, 4500.0,
        ])),
    };
    let mut g = common::random::Rng::new(17);
    for _ in 0..200 {
        let mut c = VelocityCommand::new(l, ts).unwrap();
        let qdd = SVector::<f64, 7>::from_fn(|_, _| 20.0 * g.normal());
        for _ in 0..(1 + (g.uniform() * 400.0) as usize) {
            c.update(&qdd).unwrap();
        }
        let mut prev = *c.acceleration();
        let mut ticks = 0;
        while !c.at_rest() {
            c.stop();
            ticks += 1;
            assert!(ticks < 100_000, "never came to rest");
            let a = *c.acceleration();
            for i in 0..7 {
                let j = l.jerk.unwrap()[i] * ts * (1.0 + 1e-9);
                assert!(
                    (a[i] - prev[i]).abs() <= j,
                    "joint {i}: Δa {}",
                    a[i] - prev[i]
                );
                if c.command()[i] == 0.0 {
                    assert!(a[i].abs() <= j, "joint {i} lands at {}", a[i]);
                }
            }
            prev = a;
        }
    }
}
