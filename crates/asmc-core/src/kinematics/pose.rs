//! Tool pose `p = l(q)` of eq. (1).

use nalgebra::{IsometryMatrix3, Rotation3, Vector3, Vector6};

use super::rpy::rpy_from_rotation;

/// Pose of the tip (tool) frame in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position of the tip frame's origin, m, base frame.
    pub position: Vector3<f64>,
    /// `⁰Rₙ`: rotation base ← tip (its columns are the tip's axes in the base
    /// frame).
    pub rotation: Rotation3<f64>,
}

impl Pose {
    /// The pose as an isometry (tip frame → base frame).
    pub fn isometry(&self) -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(self.position.into(), self.rotation)
    }

    /// Roll-pitch-yaw `[α β γ]` (rad) with `⁰Rₙ = Rx(α) Ry(β) Rz(γ)`; see
    /// [`rpy_from_rotation`].
    pub fn rpy(&self) -> Vector3<f64> {
        rpy_from_rotation(&self.rotation)
    }

    /// The paper's pose vector `p = [x y z α β γ]` of eq. (1) (m, rad).
    pub fn to_vector(&self) -> Vector6<f64> {
        let a = self.rpy();
        let x = &self.position;
        Vector6::new(x[0], x[1], x[2], a[0], a[1], a[2])
    }
}

impl From<IsometryMatrix3<f64>> for Pose {
    fn from(t: IsometryMatrix3<f64>) -> Self {
        Self {
            position: t.translation.vector,
            rotation: t.rotation,
        }
    }
}
