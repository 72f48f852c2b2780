//! Why a tick gives no command ([`Fault`]: the caller stops the arm).

use core::fmt;

use crate::KinematicsError;
use crate::hierarchy::HierarchyError;

/// Why a tick produced no command. The caller must stop the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// An input element is NaN or infinite, or a value the tick computed
    /// from finite inputs overflowed (a configuration at the edge of the
    /// floats: the tick is refused, not returned).
    NonFinite {
        /// An input: `"q"`, `"qd"`, `"wrench"` or `"reference"`; or what
        /// the tick computed: `"qdd"`, `"phi"`, `"gains"`.
        field: &'static str,
        /// Index of the first bad element.
        index: usize,
    },
    /// The active level-1 rows lost rank (§4.6.2): the constraints can no
    /// longer be guaranteed.
    Singular {
        /// Rank found.
        rank: usize,
        /// Active rows.
        rows: usize,
        /// Smallest singular value (or its lower bound).
        sigma_min: f64,
    },
    /// A force or torque beyond the safety limits.
    ForceLimit {
        /// Wrench index (0 = Fx, 1 = Fy, 2 = Fz, 3–5 = Fα, Fβ, Fγ).
        axis: usize,
        /// The force, N (torque, N·m).
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// `Fz` pulls the tool ([`Safety::max_pull`](super::Safety::max_pull)): the sensor's sign or
    /// frame is wrong, or the tool is caught.
    Pull {
        /// `Fz`, N.
        value: f64,
        /// The limit, N.
        limit: f64,
    },
    /// The wrench repeated bit for bit for [`Safety::frozen_ticks`](super::Safety::frozen_ticks) ticks:
    /// the sensor stream has stalled.
    Frozen {
        /// Ticks it has not changed.
        ticks: u32,
    },
    /// The environment did work on the tool along tool x or y or about
    /// tool x or y ([`Safety::max_active_work`](super::Safety::max_active_work)): that axis's sign or frame
    /// is wrong.
    ActiveWork {
        /// Wrench index: 0 = Fx, 1 = Fy, 3 = Fα, 4 = Fβ.
        axis: usize,
        /// The work, J (forgetting sum).
        work: f64,
        /// The limit, J.
        limit: f64,
    },
    /// A joint within [`Safety::joint_limit_margin`](super::Safety::joint_limit_margin) of its URDF limit (or
    /// beyond it).
    JointLimit {
        /// Joint index along the chain.
        joint: usize,
        /// Its position, rad or m.
        value: f64,
        /// Its lower and upper limits.
        lower: f64,
        /// See `lower`.
        upper: f64,
    },
    /// Kinematics failed (e.g. the RPY singularity `cos β = 0`).
    Kinematics(KinematicsError),
    /// The hierarchy failed (overflow).
    Hierarchy(HierarchyError),
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite { field, index } => {
                write!(f, "`{field}[{index}]` is NaN or infinite; stop the arm")
            }
            Self::Singular {
                rank,
                rows,
                sigma_min,
            } => write!(
                f,
                "level 1 is singular: rank {rank} of {rows} rows (sigma_min {sigma_min:e}); stop the arm"
            ),
            Self::ForceLimit { axis, value, limit } => {
                let (name, unit) = AXES[(*axis).min(5)];
                write!(
                    f,
                    "{name} = {value} {unit} is beyond the safety limit {limit} {unit}; stop the arm"
                )
            }
            Self::Pull { value, limit } => write!(
                f,
                "Fz = {value} N pulls the tool (limit {limit} N): a surface only pushes; check the sensor's sign and frame; stop the arm"
            ),
            Self::Frozen { ticks } => write!(
                f,
                "the wrench has not changed for {ticks} ticks: the sensor stream has stalled; stop the arm"
            ),
            Self::ActiveWork { axis, work, limit } => write!(
                f,
                "the contact did {work:.3} J of work on the tool {} (limit {limit} J): a passive surface cannot; check the sign of {}; stop the arm",
                [
                    "along tool x",
                    "along tool y",
                    "along tool z",
                    "about tool x",
                    "about tool y",
                    "about tool z"
                ][(*axis).min(5)],
                AXES[(*axis).min(5)].0
            ),
            Self::JointLimit {
                joint,
                value,
                lower,
                upper,
            } => write!(
                f,
                "joint {joint} at {value} is at its limit [{lower}, {upper}]; stop the arm"
            ),
            Self::Kinematics(e) => write!(f, "kinematics: {e}; stop the arm"),
            Self::Hierarchy(e) => write!(f, "hierarchy: {e}; stop the arm"),
        }
    }
}

impl core::error::Error for Fault {}

impl From<KinematicsError> for Fault {
    fn from(e: KinematicsError) -> Self {
        Self::Kinematics(e)
    }
}

impl From<HierarchyError> for Fault {
    fn from(e: HierarchyError) -> Self {
        Self::Hierarchy(e)
    }
}

/// Names and units of the wrench's axes, for messages.
pub(crate) const AXES: [(&str, &str); 6] = [
    ("Fx", "N"),
    ("Fy", "N"),
    ("Fz", "N"),
    ("Falpha", "N·m"),
    ("Fbeta", "N·m"),
    ("Fgamma", "N·m"),
];
