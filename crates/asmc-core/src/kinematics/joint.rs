//! Moving joints of a serial chain.

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Unit, Vector3};

use crate::{ChainError, Name};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation by `q` rad about the axis (URDF `revolute` and `continuous`).
    Revolute,
    /// Translation by `q` m along the axis (URDF `prismatic`).
    Prismatic,
}

/// Position, velocity and effort limits of a joint, as in the URDF `<limit>`
/// element. Units are rad, rad/s, N·m for revolute joints and m, m/s, N for
/// prismatic ones. An absent limit is infinite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position.
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest speed, ≥ 0.
    pub velocity: f64,
    /// Largest effort, ≥ 0.
    pub effort: f64,
}

impl JointLimits {
    /// No limit at all.
    pub const NONE: Self = Self {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };
}

/// One moving joint of a [`Chain`](crate::Chain).
///
/// Its frame at `q = 0` is `origin` in the frame of the previous moving
/// joint's child link (or the chain's base link, for the first joint); any
/// fixed joints in between are folded into `origin`. The joint then moves its
/// child by `q` about or along `axis`, expressed in that joint frame (URDF
/// semantics: child frame = parent frame · origin · motion(q)).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name (of the URDF `<joint>`).
    pub name: Name,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame at `q = 0` in the previous frame.
    pub origin: IsometryMatrix3<f64>,
    /// Unit axis of motion in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits from the URDF.
    pub limits: JointLimits,
}

impl Joint {
    /// A joint with a checked axis (any non-zero finite vector, normalised
    /// here), origin and limits.
    pub fn new(
        name: Name,
        kind: JointKind,
        origin: IsometryMatrix3<f64>,
        axis: Vector3<f64>,
        limits: JointLimits,
    ) -> Result<Self, ChainError> {
        if !is_finite_isometry(&origin) {
            return Err(ChainError::NonFinite {
                joint: name,
                field: "origin",
            });
        }
        if !axis.iter().all(|v| v.is_finite()) {
            return Err(ChainError::NonFinite {
                joint: name,
                field: "axis",
            });
        }
        let axis = Unit::try_new(axis, 1e-12).ok_or(ChainError::ZeroAxis { joint: name })?;
        let l = limits;
        if [l.lower, l.upper, l.velocity, l.effort]
            .iter()
            .any(|v| v.is_nan())
        {
            return Err(ChainError::NonFinite {
                joint: name,
                field: "limit",
            });
        }
        if l.lower > l.upper || l.velocity < 0.0 || l.effort < 0.0 {
            return Err(ChainError::InvalidLimits { joint: name });
        }
        Ok(Self {
            name,
            kind,
            origin,
            axis,
            limits,
        })
    }

    /// The child frame in the joint's parent frame at position `q`:
    /// `origin · motion(q)`.
    #[inline]
    pub fn transform(&self, q: f64) -> IsometryMatrix3<f64> {
        match self.kind {
            JointKind::Revolute if self.axis.into_inner() == Vector3::z() => {
                // origin · Rz(q), column by column: [c r₀ + s r₁, c r₁ − s r₀, r₂].
                let (s, c) = libm::sincos(q);
                let o = self.origin.rotation.matrix();
                let (r0, r1) = (o.column(0), o.column(1));
                let m = Matrix3::from_columns(&[
                    r0 * c + r1 * s,
                    r1 * c - r0 * s,
                    o.column(2).into_owned(),
                ]);
                IsometryMatrix3::from_parts(
                    self.origin.translation,
                    Rotation3::from_matrix_unchecked(m),
                )
            }
            JointKind::Revolute => {
                let r = Rotation3::from_axis_angle(&self.axis, q);
                IsometryMatrix3::from_parts(self.origin.translation, self.origin.rotation * r)
            }
            JointKind::Prismatic => {
                let t = self.origin.translation.vector + self.origin.rotation * (*self.axis * q);
                IsometryMatrix3::from_parts(Translation3::from(t), self.origin.rotation)
            }
        }
    }
}

pub(crate) fn is_finite_isometry(t: &IsometryMatrix3<f64>) -> bool {
    t.translation.vector.iter().all(|v| v.is_finite())
        && t.rotation.matrix().iter().all(|v| v.is_finite())
}
