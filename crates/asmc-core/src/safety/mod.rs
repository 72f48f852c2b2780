//! The safety layer both controllers run in every tick, before and around
//! their law: where the arm is stopped ([`Safety`]), why a tick gives no
//! command ([`Fault`]), the checks of one tick's input (finite, within the
//! force and torque limits, no pull) and those that look back over ticks
//! (the monitor: a frozen sensor, active contact work, joint limits).
//! `docs/safety.md` justifies each limit.

mod fault;
mod monitor;
mod stall;

pub use fault::Fault;
pub(crate) use monitor::Monitor;
pub(crate) use stall::Stall;

use crate::error::{ConfigError, check, non_negative, positive};
use crate::finite::first_non_finite;
use nalgebra::Vector6;

use crate::tick::{Input, Reference};

/// Where the controller stops the arm, and what it checks its inputs for
/// (each check a [`Fault`] that names it; `docs/safety.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Safety {
    /// Largest `|Fz|`, N.
    pub max_normal_force: f64,
    /// Largest `|Fx|`, `|Fy|`, N.
    pub max_lateral_force: f64,
    /// Largest `|Fα|`, `|Fβ|`, `|Fγ|`, N·m.
    pub max_torque: f64,
    /// Largest pull `Fz > 0`, N (≥ 0). A surface only pushes on the tool
    /// (`Fz ≤ 0`), so a reading beyond this is a sensor with the wrong sign
    /// or frame, a bias, or a tool caught on something:
    /// [`Fault::Pull`].
    pub max_pull: f64,
    /// Smallest singular value of the active level-1 rows below which the
    /// tick is [`Fault::Singular`] (in the units of `A₁`); §4.6.2.
    pub min_singular_value: f64,
    /// Consecutive ticks the wrench may repeat bit for bit before
    /// [`Fault::Frozen`] (0: never). A live sensor's
    /// noise changes some axis every reading; a stalled stream that
    /// re-sends its last value does not. An all-zero wrench is not counted
    /// (a noise-free simulation reads it out of contact), so a driver that
    /// fills a dropped stream with zeros must catch that itself.
    pub frozen_ticks: u32,
    /// Largest work the environment may do on the tool along tool x or y,
    /// J, in a forgetting sum over `work_time`
    /// ([`Fault::ActiveWork`]; `None`: no check).
    /// Friction and a surface at rest only take energy from a moving tool,
    /// and a contact gives back at most what it stored, so more than that
    /// means `Fx` or `Fy` has the wrong sign (or frame). Set it above the
    /// energy a lateral contact stores at the lateral stop: `F²/2k`,
    /// 0.63 J at 50 N on the 2000 N/m that the reaching floor assumes.
    /// Needs the tool to move; a moving plate or obstacle does work too.
    pub max_active_work: Option<f64>,
    /// The same about tool x and y (`Fα`, `Fβ` against the tool's angular
    /// velocity), J: above what the tilt compliance stores at the torque
    /// stop (`T²/2k`: 0.17 J at 3 N·m on 27 N·m/rad).
    pub max_active_work_torque: Option<f64>,
    /// Forgetting time of the work sum, s (> 0).
    pub work_time: f64,
    /// Stop this far inside a joint's URDF limits, rad or m
    /// ([`Fault::JointLimit`]; `None`: no check).
    pub joint_limit_margin: Option<f64>,
}

impl Safety {
    /// The library's stops for a Sawyer-sized arm and an ATI Nano25-class
    /// sensor: 100 N normal, 50 N lateral, 3 N·m (the Nano25's Tx, Ty
    /// range is 3.4 N·m), 5 N of pull, 10 frozen ticks (0.2 s at 50 Hz),
    /// 1 J of active work along x, y and 0.1 J about them over 30 s,
    /// 0.01 rad inside the joint limits.
    pub const fn default_stops() -> Self {
        Self {
            max_normal_force: 100.0,
            max_lateral_force: 50.0,
            max_torque: 3.0,
            max_pull: 5.0,
            min_singular_value: 1e-6,
            frozen_ticks: 10,
            max_active_work: Some(1.0),
            max_active_work_torque: Some(0.1),
            work_time: 30.0,
            joint_limit_margin: Some(0.01),
        }
    }

    /// Checks every field; `fz_ref` is the controller's pressing force.
    pub fn validate(&self, fz_ref: f64) -> Result<(), ConfigError> {
        positive("safety.max_normal_force", self.max_normal_force)?;
        positive("safety.max_lateral_force", self.max_lateral_force)?;
        positive("safety.max_torque", self.max_torque)?;
        non_negative("safety.max_pull", self.max_pull)?;
        non_negative("safety.min_singular_value", self.min_singular_value)?;
        if let Some(w) = self.max_active_work {
            positive("safety.max_active_work", w)?;
        }
        if let Some(w) = self.max_active_work_torque {
            positive("safety.max_active_work_torque", w)?;
        }
        positive("safety.work_time", self.work_time)?;
        if let Some(m) = self.joint_limit_margin {
            non_negative("safety.joint_limit_margin", m)?;
        }
        check(
            self.max_normal_force > -fz_ref,
            "safety.max_normal_force",
            "above |fz_ref|",
            self.max_normal_force,
        )
    }
}

/// The joint state and the reference of `input` finite (its wrench is
/// [`check_wrench`]'s).
pub(crate) fn check_state<const N: usize>(input: &Input<N>) -> Result<(), Fault> {
    check_finite(input.q.as_slice(), "q")?;
    check_finite(input.qd.as_slice(), "qd")?;
    match &input.reference {
        Reference::Pose(p) => check_finite(p.as_slice(), "reference")?,
        Reference::Trajectory {
            pose,
            velocity,
            acceleration,
        } => {
            for v in [pose, velocity, acceleration] {
                check_finite(v.as_slice(), "reference")?;
            }
        }
    }
    Ok(())
}

/// The wrench finite, its forces and torques within the safety limits, no
/// pull.
pub(crate) fn check_wrench(f: &Vector6<f64>, safety: &Safety) -> Result<(), Fault> {
    check_finite(f.as_slice(), "wrench")?;
    let (lateral, torque) = (safety.max_lateral_force, safety.max_torque);
    let limits = [
        lateral,
        lateral,
        safety.max_normal_force,
        torque,
        torque,
        torque,
    ];
    for (axis, &limit) in limits.iter().enumerate() {
        if libm::fabs(f[axis]) > limit {
            return Err(Fault::ForceLimit {
                axis,
                value: f[axis],
                limit,
            });
        }
    }
    if f[2] > safety.max_pull {
        return Err(Fault::Pull {
            value: f[2],
            limit: safety.max_pull,
        });
    }
    Ok(())
}

/// `Fault::NonFinite` naming `field` and the first bad index, if any.
#[inline(always)]
pub(crate) fn check_finite(x: &[f64], field: &'static str) -> Result<(), Fault> {
    match first_non_finite(x) {
        Some(index) => Err(Fault::NonFinite { field, index }),
        None => Ok(()),
    }
}
