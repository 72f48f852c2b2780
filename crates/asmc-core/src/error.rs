//! Typed errors of the crate. Nothing in `asmc-core` panics on bad input: every
//! failure is one of these values, and each message names the joint, link,
//! argument or field at fault.

use core::fmt;

use crate::Name;

/// Why a [`Chain`](crate::Chain) could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainError {
    /// The robot description could not be parsed (message of the parser).
    #[cfg(feature = "std")]
    Parse(std::string::String),
    /// No link of this name in the description.
    LinkNotFound {
        /// The requested link.
        link: Name,
    },
    /// `base` is not an ancestor of `tip`: the path between them would leave
    /// the tree at a branch (or `tip` is above `base`).
    NotAnAncestor {
        /// The requested base link.
        base: Name,
        /// The requested tip link.
        tip: Name,
    },
    /// A joint on the path is of a type a serial chain cannot hold
    /// (floating, planar, spherical).
    UnsupportedJoint {
        /// The joint at fault.
        joint: Name,
        /// Its type as written in the description.
        kind: &'static str,
    },
    /// The path has a different number of moving joints than the chain's `N`.
    JointCount {
        /// `N`, the joint count of the requested `Chain<N>`.
        expected: usize,
        /// Moving (revolute, continuous, prismatic) joints on the path.
        found: usize,
    },
    /// A number of the description is NaN or infinite where it must be finite.
    NonFinite {
        /// The joint at fault (empty for the tip offset).
        joint: Name,
        /// Which number: `"origin"`, `"axis"`, `"limit"`.
        field: &'static str,
    },
    /// A joint axis of zero length.
    ZeroAxis {
        /// The joint at fault.
        joint: Name,
    },
    /// A joint whose lower position limit exceeds its upper one, or whose
    /// velocity or effort limit is negative.
    InvalidLimits {
        /// The joint at fault.
        joint: Name,
    },
    /// A joint or link name longer than [`Name::CAPACITY`] bytes.
    NameTooLong {
        /// The name, cut to capacity.
        name: Name,
    },
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            #[cfg(feature = "std")]
            Self::Parse(msg) => write!(f, "cannot parse the URDF: {msg}"),
            Self::LinkNotFound { link } => write!(f, "no link named `{link}` in the URDF"),
            Self::NotAnAncestor { base, tip } => write!(
                f,
                "link `{base}` is not an ancestor of link `{tip}`: no serial chain joins them"
            ),
            Self::UnsupportedJoint { joint, kind } => write!(
                f,
                "joint `{joint}` is {kind}: only revolute, continuous, prismatic and fixed joints are supported"
            ),
            Self::JointCount { expected, found } => write!(
                f,
                "the chain has {found} moving joints but {expected} were expected"
            ),
            Self::NonFinite { joint, field } => {
                write!(f, "joint `{joint}`: {field} has a NaN or infinite number")
            }
            Self::ZeroAxis { joint } => write!(f, "joint `{joint}`: axis has zero length"),
            Self::InvalidLimits { joint } => write!(
                f,
                "joint `{joint}`: limits are invalid (lower > upper, or a negative velocity or effort limit)"
            ),
            Self::NameTooLong { name } => {
                write!(f, "name `{name}…` is longer than {} bytes", Name::CAPACITY)
            }
        }
    }
}

impl core::error::Error for ChainError {}

/// Why a kinematic quantity could not be computed for the given state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KinematicsError {
    /// An element of an input vector is NaN or infinite.
    NonFinite {
        /// The argument: `"q"` or `"qd"`.
        argument: &'static str,
        /// Index of the first bad element.
        index: usize,
    },
    /// The roll-pitch-yaw rate matrix `M(α, β)` of eq. (4) is singular:
    /// `|cos β|` is below [`RPY_SINGULARITY_COS`](crate::kinematics::RPY_SINGULARITY_COS),
    /// so the analytic Jacobian `J = L R Jn` does not exist here.
    RpySingular {
        /// `cos β` at this pose.
        cos_beta: f64,
    },
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite { argument, index } => {
                write!(f, "`{argument}[{index}]` is NaN or infinite")
            }
            Self::RpySingular { cos_beta } => write!(
                f,
                "roll-pitch-yaw singularity: cos(beta) = {cos_beta:e}, the analytic Jacobian does not exist"
            ),
        }
    }
}

impl core::error::Error for KinematicsError {}

/// A bad configuration field, of any controller or of the
/// [`VelocityCommand`](crate::command::VelocityCommand).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfigError {
    /// The field, as a path (`"tracking.kv"`).
    pub field: &'static str,
    /// What it must be.
    pub expected: &'static str,
    /// The rejected value (the first bad element for vectors).
    pub value: f64,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "config field `{}` must be {}, not {}",
            self.field, self.expected, self.value
        )
    }
}

impl core::error::Error for ConfigError {}

/// `Ok` if `ok`, else a [`ConfigError`] for `field`.
pub(crate) fn check(
    ok: bool,
    field: &'static str,
    expected: &'static str,
    value: f64,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError {
            field,
            expected,
            value,
        })
    }
}

/// `field` must be finite and > 0.
pub(crate) fn positive(field: &'static str, v: f64) -> Result<(), ConfigError> {
    check(v.is_finite() && v > 0.0, field, "finite and > 0", v)
}

/// `field` must be finite and ≥ 0.
pub(crate) fn non_negative(field: &'static str, v: f64) -> Result<(), ConfigError> {
    check(v.is_finite() && v >= 0.0, field, "finite and >= 0", v)
}
