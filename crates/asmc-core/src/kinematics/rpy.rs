//! The paper's roll-pitch-yaw angles and the rate matrices of eq. (4).
//!
//! Convention (fixed by `M(α, β)` of eq. (4)): the tool orientation
//! `[α β γ]` stands for `⁰Rₙ = Rx(α) Ry(β) Rz(γ)` (Corke's "xyz" RPY),
//! angles in rad. This is **not** the URDF `rpy` attribute, which means
//! `Rz(yaw) Ry(pitch) Rx(roll)`; URDF origins are read with that meaning.
//!
//! With the tool pointing down, `α ≈ ±π`: differences of angles must be
//! wrapped with [`wrap_angle`].

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::KinematicsError;

/// `|cos β|` below which `M(α, β)` counts as singular (the analytic Jacobian
/// is reported as [`KinematicsError::RpySingular`]). At this bound `M⁻¹` has
/// entries of about 10⁶.
pub const RPY_SINGULARITY_COS: f64 = 1e-6;

/// Roll-pitch-yaw angles `[α β γ]` (rad) of `r = Rx(α) Ry(β) Rz(γ)`, with
/// `β ∈ [−π/2, π/2]` and `α, γ ∈ (−π, π]`. At `cos β = 0` (gimbal lock) it
/// returns `γ = 0` and puts the whole rotation about x in `α`.
///
/// ```
/// use asmc_core::kinematics::{rpy_from_rotation, rotation_from_rpy};
/// use nalgebra::Vector3;
/// let a = Vector3::new(3.0, -0.4, -1.5);
/// let r = rotation_from_rpy(&a);
/// assert!((rpy_from_rotation(&r) - a).norm() < 1e-12);
/// ```
pub fn rpy_from_rotation(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    // m = [[cβcγ, −cβsγ, sβ], [·, ·, −sαcβ], [·, ·, cαcβ]]
    let cos_beta = libm::hypot(m[(0, 0)], m[(0, 1)]);
    let beta = libm::atan2(m[(0, 2)], cos_beta);
    if cos_beta > 1e-12 {
        let alpha = libm::atan2(-m[(1, 2)], m[(2, 2)]);
        let gamma = libm::atan2(-m[(0, 1)], m[(0, 0)]);
        Vector3::new(alpha, beta, gamma)
    } else {
        // γ = 0: the second column is Rx(α)·[0 1 0]ᵀ = [0, cα, sα].
        let alpha = libm::atan2(m[(2, 1)], m[(1, 1)]);
        Vector3::new(alpha, beta, 0.0)
    }
}

/// The rotation `Rx(α) Ry(β) Rz(γ)` of roll-pitch-yaw angles `[α β γ]` (rad).
pub fn rotation_from_rpy(rpy: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), rpy[0])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), rpy[1])
        * Rotation3::from_axis_angle(&Vector3::z_axis(), rpy[2])
}

/// `M(α, β)` of eq. (4): maps RPY rates to the angular velocity in the base
/// frame, `ω = M [α̇ β̇ γ̇]ᵀ`.
pub fn rpy_rate_matrix(alpha: f64, beta: f64) -> Matrix3<f64> {
    let (sa, ca) = (libm::sin(alpha), libm::cos(alpha));
    let (sb, cb) = (libm::sin(beta), libm::cos(beta));
    Matrix3::new(
        1.0,
        0.0,
        sb, //
        0.0,
        ca,
        -sa * cb, //
        0.0,
        sa,
        ca * cb,
    )
}

/// `M(α, β)⁻¹` of eq. (4) in closed form: maps the base-frame angular
/// velocity to RPY rates. Fails with [`KinematicsError::RpySingular`] where
/// `|cos β| <` [`RPY_SINGULARITY_COS`].
pub fn rpy_rate_matrix_inverse(alpha: f64, beta: f64) -> Result<Matrix3<f64>, KinematicsError> {
    let (sa, ca) = (libm::sin(alpha), libm::cos(alpha));
    let (sb, cb) = (libm::sin(beta), libm::cos(beta));
    // Written so that a NaN angle is singular too.
    if libm::fabs(cb) < RPY_SINGULARITY_COS || cb.is_nan() {
        return Err(KinematicsError::RpySingular { cos_beta: cb });
    }
    let tb = sb / cb;
    Ok(Matrix3::new(
        1.0,
        sa * tb,
        -ca * tb, //
        0.0,
        ca,
        sa, //
        0.0,
        -sa / cb,
        ca / cb,
    ))
}

/// `angle` wrapped into `(−π, π]` (rad), for pose errors `e = p_ref − p`.
///
/// ```
/// use asmc_core::kinematics::wrap_angle;
/// use core::f64::consts::PI;
/// assert!((wrap_angle(PI - 0.1 - (-PI + 0.1)) - (-0.2)).abs() < 1e-12);
/// assert_eq!(wrap_angle(PI), PI);
/// assert_eq!(wrap_angle(-PI), PI);
/// ```
pub fn wrap_angle(angle: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    let mut a = libm::fmod(angle, TAU); // (−2π, 2π), sign of `angle`
    if a > PI {
        a -= TAU;
    } else if a <= -PI {
        a += TAU;
    }
    a
}
