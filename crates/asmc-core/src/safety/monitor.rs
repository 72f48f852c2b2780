//! What a tick can tell is wrong beyond a NaN or a limit, from what it saw
//! over the last ticks: a stalled sensor stream ([`Fault::Frozen`]), a
//! lateral force with the wrong sign ([`Fault::ActiveWork`]), a joint at
//! its limit ([`Fault::JointLimit`]). Both controllers run it after their
//! kinematics; its state is committed only with a tick that succeeded.
//!
//! **Active work.** The environment's power on the tool along tool axis
//! `i ∈ {x, y, α, β}` is `Pᵢ = Fᵢ vᵢ`, with `v = Jn q̇` the tool's twist in
//! tool axes and `F` the wrench of the environment on the tool (crate
//! conventions). Friction against a moving tool takes energy (`Pᵢ ≤ 0`);
//! a contact at rest gives back at most what it stored. The check keeps a
//! one-sided sum (a CUSUM: energy taken earlier does not offset energy
//! given now) `Eᵢ ← max(0, e^(−Ts/τ) Eᵢ + Ts Pᵢ)` (`τ` =
//! [`Safety::work_time`]) and stops once `Eᵢ > `
//! [`Safety::max_active_work`] (x, y) or
//! [`Safety::max_active_work_torque`] (α, β). In passive contact `Eᵢ`
//! stays below the energy one bounce stores; with the sign of `Fx` flipped
//! the friction of a tool sliding at 50 mm/s under 15 N (μ 0.3) gives up to
//! +0.2 W and `Eᵢ` climbs to 2 J; with a torque flipped the α or β row
//! tilts the tool into its contact. In the simulation (`docs/safety.md`)
//! passive runs stay below 0.1 J (x, y) and 0.013 J (α, β) as shipped —
//! with the paper's law, whose obstacle bounces reach 44 N, up to 0.4 J —
//! and each flip is found within seconds.

use nalgebra::{SMatrix, SVector};

use super::stall::Stall;
use super::{Fault, Safety};
use crate::Chain;
use crate::tick::Input;

/// The monitor's memory between ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Monitor {
    /// Ticks in a row the wrench repeated its previous value.
    stall: Stall,
    /// Forgetting sums of the environment's work along tool x, y and
    /// about tool x, y (α, β), J.
    work: [f64; 4],
    /// What the sums keep of themselves per tick, `e^(−Ts/τ)`.
    keep: f64,
}

impl Monitor {
    /// A monitor for ticks of `ts` seconds under `safety`.
    pub(crate) fn new(safety: &Safety, ts: f64) -> Self {
        Self {
            stall: Stall::default(),
            work: [0.0; 4],
            keep: libm::exp(-ts / safety.work_time),
        }
    }

    /// The monitor after this tick, or the fault it found. `jn` is the
    /// tool Jacobian of `q` (the true one: a Jacobian error is the
    /// controller's model, not the arm's motion).
    pub(crate) fn check<const N: usize>(
        &self,
        chain: &Chain<N>,
        input: &Input<N>,
        jn: &SMatrix<f64, 6, N>,
        safety: &Safety,
        ts: f64,
    ) -> Result<Self, Fault> {
        let keep = self.keep;
        let (q, qd, wrench) = (&input.q, &input.qd, &input.wrench);
        if let Some(margin) = safety.joint_limit_margin {
            check_joint_limits(chain, q, margin)?;
        }
        let mut next = *self;
        next.stall = self.stall.next(wrench, safety.frozen_ticks)?;
        let limits = [safety.max_active_work, safety.max_active_work_torque];
        for (i, axis) in [0usize, 1, 3, 4].into_iter().enumerate() {
            // Summed with or without a limit: the sums are a diagnostic too.
            let v = jn.row(axis).dot(&qd.transpose());
            let work = (keep * self.work[i] + ts * wrench[axis] * v).max(0.0);
            if let Some(limit) = limits[i / 2]
                && work > limit
            {
                return Err(Fault::ActiveWork { axis, work, limit });
            }
            next.work[i] = work;
        }
        Ok(next)
    }

    /// The work sums, J: along tool x, y, about tool x, y.
    pub(crate) fn work(&self) -> [f64; 4] {
        self.work
    }
}

/// [`Fault::JointLimit`] for the first joint within `margin` of a limit.
fn check_joint_limits<const N: usize>(
    chain: &Chain<N>,
    q: &SVector<f64, N>,
    margin: f64,
) -> Result<(), Fault> {
    let (lower, upper) = (chain.lower_limits(), chain.upper_limits());
    for joint in 0..N {
        let (lo, hi, v) = (lower[joint], upper[joint], q[joint]);
        if v < lo + margin || v > hi - margin {
            return Err(Fault::JointLimit {
                joint,
                value: v,
                lower: lo,
                upper: hi,
            });
        }
    }
    Ok(())
}

#[cfg(all(test, feature = "std"))]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    /// The checks of one tick at `q`, `qd` with `wrench`.
    fn check(
        m: &Monitor,
        (c, q, qd): (&Chain<7>, &SVector<f64, 7>, &SVector<f64, 7>),
        wrench: &Vector6<f64>,
        jn: &SMatrix<f64, 6, 7>,
        s: &Safety,
    ) -> Result<Monitor, Fault> {
        let input = Input::new(*q, *qd, *wrench, Vector6::zeros());
        m.check(c, &input, jn, s, 0.02)
    }

    fn chain() -> Chain<7> {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
        Chain::from_urdf_file(urdf, "right_arm_base_link", "tool_tip").unwrap()
    }

    fn home() -> SVector<f64, 7> {
        crate::asmc::Config::sawyer().posture.q0
    }

    #[test]
    fn a_repeated_wrench_is_frozen_after_the_set_ticks_and_a_change_resets_it() {
        let (c, q, s) = (chain(), home(), Safety::default_stops());
        let jn = c.kinematics(&q, &SVector::zeros()).unwrap().jacobian_tool;
        let w = Vector6::new(0.1, 0.2, -15.0, 0.0, 0.0, 0.0);
        let mut m = Monitor::new(&s, 0.02);
        for _ in 0..s.frozen_ticks {
            m = check(&m, (&c, &q, &SVector::zeros()), &w, &jn, &s).unwrap();
        }
        let e = check(&m, (&c, &q, &SVector::zeros()), &w, &jn, &s);
        assert_eq!(e, Err(Fault::Frozen { ticks: 10 }));
        // One bit of change on one axis starts the count again.
        let mut moved = w;
        moved[5] = f64::from_bits(moved[5].to_bits() + 1);
        m = check(&m, (&c, &q, &SVector::zeros()), &moved, &jn, &s).unwrap();
        assert_eq!(m.stall.repeats, 0);
        let off = Safety {
            frozen_ticks: 0,
            ..s
        };
        for _ in 0..100 {
            m = check(&m, (&c, &q, &SVector::zeros()), &moved, &jn, &off).unwrap();
        }
        // Exact zeros (a noise-free plant out of contact) are not counted.
        let mut m = Monitor::new(&s, 0.02);
        for _ in 0..100 {
            m = check(&m, (&c, &q, &SVector::zeros()), &Vector6::zeros(), &jn, &s).unwrap();
        }
    }

    #[test]
    fn friction_against_the_motion_passes_and_along_it_stops() {
        let (c, q, s) = (chain(), home(), Safety::default_stops());
        let jn = c.kinematics(&q, &SVector::zeros()).unwrap().jacobian_tool;
        // Joint velocities that move the tool at 50 mm/s along tool x.
        let pinv = crate::hierarchy::pseudo_inverse(&jn, 1e-9).unwrap().matrix;
        let qd = pinv * Vector6::new(0.05, 0.0, 0.0, 0.0, 0.0, 0.0);
        let v = (jn * qd)[0];
        assert!((v - 0.05).abs() < 1e-9);
        let mut passive = Monitor::new(&s, 0.02);
        let mut flipped = Monitor::new(&s, 0.02);
        let mut stopped = None;
        for tick in 0..2000 {
            let noise = if tick % 2 == 0 { 1e-9 } else { -1e-9 }; // not frozen
            let friction = Vector6::new(-4.5 + noise, 0.0, -15.0, 0.0, 0.0, 0.0);
            passive = check(&passive, (&c, &q, &qd), &friction, &jn, &s).unwrap();
            if stopped.is_none() {
                match check(&flipped, (&c, &q, &qd), &-friction, &jn, &s) {
                    Ok(m) => flipped = m,
                    Err(e) => stopped = Some((tick, e)),
                }
            }
        }
        assert_eq!(passive.work[0], 0.0);
        let (tick, e) = stopped.expect("a flipped Fx was never found");
        assert!(matches!(e, Fault::ActiveWork { axis: 0, .. }), "{e:?}");
        // +0.225 W, forgotten over 30 s: 1 J after about 4.8 s.
        assert!((230..250).contains(&tick), "found after {tick} ticks");
    }

    #[test]
    fn a_joint_at_its_limit_stops_and_inside_the_margin_does_not() {
        let (c, s) = (chain(), Safety::default_stops());
        let jn = SMatrix::<f64, 6, 7>::zeros();
        let w = Vector6::new(0.0, 0.0, -15.0, 0.0, 0.0, 0.0);
        let hi = c.upper_limits()[3];
        for (value, stops) in [(hi - 0.02, false), (hi - 0.005, true), (hi + 0.1, true)] {
            let mut q = home();
            q[3] = value;
            let r = check(
                &Monitor::new(&s, 0.02),
                (&c, &q, &SVector::zeros()),
                &w,
                &jn,
                &s,
            );
            assert_eq!(r.is_err(), stops, "q3 = {value}: {r:?}");
            if let Err(Fault::JointLimit { joint, upper, .. }) = r {
                assert_eq!((joint, upper), (3, hi));
            }
        }
    }
}
