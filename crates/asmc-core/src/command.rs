//! The joint velocity command of a velocity-controlled arm (§4.6.1): the
//! controller's `q̈c` integrated once, `q̇c,k = q̇c,k−1 + Ts q̈c,k` — a pure
//! integrator, started from the command the arm holds, never from the
//! measured velocity (a late joint state would carry its age into every
//! command) — within each joint's velocity limit (the URDF's), an
//! acceleration limit and an optional jerk limit; and on a stop a ramp to
//! rest within the same limits instead of a jump to zero.
//!
//! ```
//! # #[cfg(feature = "std")] {
//! use asmc_core::Chain;
//! use asmc_core::command::{CommandLimits, VelocityCommand};
//! use nalgebra::SVector;
//!
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
//! let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
//! // The URDF's velocity limits, 5 rad/s² and no jerk limit, 50 Hz.
//! let limits = CommandLimits::from_chain(&chain, SVector::repeat(5.0), None);
//! let mut command = VelocityCommand::new(limits, 0.02)?;
//! command.hold(&SVector::zeros()); // what the arm holds now
//! let qd = *command.update(&SVector::repeat(100.0))?; // asked for far more
//! assert!((qd[0] - 5.0 * 0.02).abs() < 1e-12);        // got 5 rad/s² of it
//! // On a fault: ramp down, one call a tick, until at rest.
//! let mut ticks = 0;
//! while !command.at_rest() {
//!     command.stop();
//!     ticks += 1;
//! }
//! assert_eq!(ticks, 1); // 0.1 rad/s at 5 rad/s²: one tick
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::SVector;

use crate::Chain;
use crate::error::{ConfigError, check};
use crate::safety::{Fault, check_finite};

/// How far past `amax Ts` (relative) a last step of a stop may go to land
/// exactly on zero rather than leave a rounding residue for another tick.
const LAND: f64 = 1.0 + 1e-9;

/// Per-joint limits of a velocity command (rad and s for revolute joints,
/// m for prismatic ones).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct CommandLimits<const N: usize> {
    /// Largest `|q̇c|`, rad/s (> 0; infinite: none).
    pub velocity: SVector<f64, N>,
    /// Largest `|q̈|` of the command, rad/s² (finite, > 0): also the
    /// deceleration of the ramp on a stop.
    pub acceleration: SVector<f64, N>,
    /// Largest change of that acceleration, rad/s³ (finite, > 0; `None`:
    /// no jerk limit).
    pub jerk: Option<SVector<f64, N>>,
}

impl<const N: usize> CommandLimits<N> {
    /// The chain's velocity limits (its URDF's `<limit velocity>`) with the
    /// given acceleration and jerk limits. A robot's acceleration and jerk
    /// limits are not in its URDF: take them from its manufacturer (e.g.
    /// Franka's FCI: 15, 7.5, 10, 12.5, 15, 20, 20 rad/s² and 7500, 3750,
    /// 5000, 6250, 7500, 10000, 10000 rad/s³).
    pub fn from_chain(
        chain: &Chain<N>,
        acceleration: SVector<f64, N>,
        jerk: Option<SVector<f64, N>>,
    ) -> Self {
        Self {
            velocity: chain.velocity_limits(),
            acceleration,
            jerk,
        }
    }

    /// Every limit > 0, acceleration and jerk finite (a URDF velocity limit
    /// of 0, which urdf-rs reads for a missing one, would hold the joint
    /// still: it is refused).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for &v in self.velocity.iter() {
            check(v > 0.0, "command.velocity", "> 0 (infinite: none)", v)?;
        }
        for &a in self.acceleration.iter() {
            check(
                a.is_finite() && a > 0.0,
                "command.acceleration",
                "finite and > 0",
                a,
            )?;
        }
        if let Some(jerk) = &self.jerk {
            for &j in jerk.iter() {
                check(
                    j.is_finite() && j > 0.0,
                    "command.jerk",
                    "finite and > 0",
                    j,
                )?;
            }
        }
        Ok(())
    }
}

/// The joint velocity command of an arm of `N` velocity-controlled joints:
/// [`VelocityCommand::new`], [`hold`](VelocityCommand::hold) the command
/// the arm holds, then each tick [`update`](VelocityCommand::update) with
/// the controller's `q̈c` — or, once the controller faults,
/// [`stop`](VelocityCommand::stop) until [`at_rest`](VelocityCommand::at_rest).
///
/// Each tick, per joint `i`, with `a` the acceleration of the previous tick:
///
/// ```text
/// aᵢ = clamp(q̈c,ᵢ, ±amax,ᵢ)              then, with a jerk limit,  clamp(aᵢ, a_prev,ᵢ ± jmax,ᵢ Ts)
/// q̇c,ᵢ = clamp(q̇c,ᵢ + Ts aᵢ, ±vmax,ᵢ)
/// ```
///
/// so within the limits the command is exactly the pure integrator's. A
/// stop decelerates each joint at up to `amax` and lands on 0 without
/// overshoot. With a jerk limit every step of the acceleration stays within
/// `jmax Ts`, the landing one and the return to no acceleration at rest
/// included (a Franka aborts on any): the deceleration is at most
/// `√(jmax |q̇c|)`, which the jerk can unwind as the joint comes to rest,
/// and where landing would take a larger step the joint may pass 0 by less
/// than `jmax Ts²` and come back. It takes about
/// [`stopping_time`](VelocityCommand::stopping_time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityCommand<const N: usize> {
    limits: CommandLimits<N>,
    ts: f64,
    command: SVector<f64, N>,
    acceleration: SVector<f64, N>,
}

impl<const N: usize> VelocityCommand<N> {
    /// A command of period `ts` (s, > 0) within `limits`, starting at rest.
    pub fn new(limits: CommandLimits<N>, ts: f64) -> Result<Self, ConfigError> {
        limits.validate()?;
        crate::tick::check_period(ts)?;
        Ok(Self {
            limits,
            ts,
            command: SVector::zeros(),
            acceleration: SVector::zeros(),
        })
    }

    /// Start from the velocity command the arm holds now, rad/s (at rest:
    /// zeros), clamped to the velocity limits; the acceleration starts at
    /// 0. A non-finite element is a [`Fault::NonFinite`] (`"qd"`).
    pub fn hold(&mut self, held: &SVector<f64, N>) -> Result<(), Fault> {
        check_finite(held.as_slice(), "qd")?;
        let v = &self.limits.velocity;
        self.command = SVector::from_fn(|i, _| held[i].clamp(-v[i], v[i]));
        self.acceleration = SVector::zeros();
        Ok(())
    }

    /// The next command for the controller's `q̈c` (rad/s²), within the
    /// limits. A non-finite element is a [`Fault::NonFinite`] (`"qdd"`)
    /// and leaves the command as it was.
    pub fn update(&mut self, qdd: &SVector<f64, N>) -> Result<&SVector<f64, N>, Fault> {
        check_finite(qdd.as_slice(), "qdd")?;
        let (l, ts) = (self.limits, self.ts);
        for i in 0..N {
            let mut a = qdd[i].clamp(-l.acceleration[i], l.acceleration[i]);
            if let Some(jerk) = &l.jerk {
                let (prev, step) = (self.acceleration[i], jerk[i] * ts);
                a = a.clamp(prev - step, prev + step);
            }
            self.advance(i, a);
        }
        Ok(&self.command)
    }

    /// One tick of the ramp to rest, within the limits: call it every tick
    /// instead of [`update`](VelocityCommand::update) once the controller
    /// gives no command, until [`at_rest`](VelocityCommand::at_rest).
    pub fn stop(&mut self) -> &SVector<f64, N> {
        let (l, ts) = (self.limits, self.ts);
        for i in 0..N {
            let v = self.command[i];
            if v == 0.0 {
                self.acceleration[i] = 0.0;
                continue;
            }
            let amax = l.acceleration[i];
            let mut a = (-v / ts).clamp(-amax, amax);
            // Close enough to land on 0 this tick: the last step's
            // acceleration −v/Ts within amax and, with a jerk limit, within
            // jmax Ts of 0 too (so that the tick after, at rest with no
            // acceleration, is within the jerk limit as well).
            let mut land = amax * ts;
            let mut feasible = true;
            if let Some(jerk) = &l.jerk {
                // The deceleration the jerk can take back to 0 by the time
                // the joint is at rest: |a| ≤ √(2 j |v|) in continuous time;
                // √(j |v|) leaves the margin the discrete steps need to end
                // near rest with a small deceleration.
                let cap = libm::sqrt(jerk[i] * libm::fabs(v));
                let (prev, step) = (self.acceleration[i], jerk[i] * ts);
                a = a.clamp(-cap, cap).clamp(prev - step, prev + step);
                land = land.min(step * ts);
                // Landing takes −v/Ts: within the jerk limit of the last
                // acceleration, or not now (the next tick may overshoot 0 by
                // less than jmax Ts², and comes back).
                feasible = libm::fabs(-v / ts - prev) <= step * LAND;
            }
            let next = v + ts * a;
            if feasible && (next * v <= 0.0 || libm::fabs(v) <= land * LAND) {
                // Reaching (or crossing) zero this tick: land on it, with
                // the deceleration that takes (within amax but rounding).
                self.command[i] = 0.0;
                self.acceleration[i] = -v / ts;
            } else {
                self.advance(i, a);
            }
        }
        &self.command
    }

    /// `q̇c ← clamp(q̇c + Ts a, ±vmax)` for joint `i`, with the acceleration
    /// that took.
    #[inline(always)]
    fn advance(&mut self, i: usize, a: f64) {
        let v = self.limits.velocity[i];
        let prev = self.command[i];
        let next = (prev + self.ts * a).clamp(-v, v);
        self.command[i] = next;
        self.acceleration[i] = if next == prev + self.ts * a {
            a
        } else {
            (next - prev) / self.ts
        };
    }

    /// The current command, rad/s.
    pub fn command(&self) -> &SVector<f64, N> {
        &self.command
    }

    /// The acceleration of the last tick's change of the command, rad/s².
    pub fn acceleration(&self) -> &SVector<f64, N> {
        &self.acceleration
    }

    /// Whether every joint's command is 0.
    pub fn at_rest(&self) -> bool {
        self.command.iter().all(|&v| v == 0.0)
    }

    /// About how long a [`stop`](VelocityCommand::stop) from now takes, s:
    /// the slowest joint's `|q̇c| / amax`, plus `amax / jmax` with a jerk
    /// limit (the time to build the deceleration up and take it back).
    pub fn stopping_time(&self) -> f64 {
        let l = &self.limits;
        (0..N)
            .map(|i| {
                let a = l.acceleration[i];
                let ramp = l.jerk.map_or(0.0, |j| a / j[i]);
                libm::fabs(self.command[i]) / a + ramp
            })
            .fold(0.0, f64::max)
    }

    /// The limits.
    pub fn limits(&self) -> &CommandLimits<N> {
        &self.limits
    }

    /// The period, s.
    pub fn period(&self) -> f64 {
        self.ts
    }
}
