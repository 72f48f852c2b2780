//! Kinematics of a serial arm, eqs. (1)–(4): tool pose, geometric Jacobians in
//! the base and tool frames, the analytic (roll-pitch-yaw) Jacobian and
//! `J̇ q̇`.

mod chain;
mod joint;
mod pose;
mod rpy;
#[cfg(feature = "std")]
mod urdf;

pub use chain::{Chain, Kinematics};
pub use joint::{Joint, JointKind, JointLimits};
pub use pose::Pose;
pub use rpy::{
    RPY_SINGULARITY_COS, rotation_from_rpy, rpy_from_rotation, rpy_rate_matrix,
    rpy_rate_matrix_inverse, wrap_angle,
};
