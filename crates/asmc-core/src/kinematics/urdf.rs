//! Building a [`Chain`] from a URDF description (`std` only).
//!
//! URDF semantics: a joint's `<origin xyz rpy>` places the joint frame in the
//! parent link frame, with `rpy` meaning `Rz(yaw) Ry(pitch) Rx(roll)`; the
//! `<axis>` is in the joint frame; the child link frame is the joint frame
//! moved by the joint. `continuous` joints are revolute without position
//! limits.

use std::path::Path;
use std::string::ToString;
use std::vec::Vec;

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};

use super::chain::Chain;
use super::joint::{Joint, JointKind, JointLimits};
use crate::{ChainError, Name};

impl<const N: usize> Chain<N> {
    /// The chain from link `base` to link `tip` of a URDF file.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base: &str,
        tip: &str,
    ) -> Result<Self, ChainError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ChainError::Parse(std::format!("{}: {e}", path.display())))?;
        Self::from_urdf_str(&text, base, tip)
    }

    /// The chain from link `base` to link `tip` of a URDF document.
    ///
    /// ```
    /// use asmc_core::{Chain, ChainError};
    /// let urdf = r#"<robot name="r">
    ///   <link name="a"/><link name="b"/>
    ///   <joint name="j" type="revolute">
    ///     <parent link="a"/><child link="b"/>
    ///     <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    ///     <limit lower="-1" upper="1" effort="10" velocity="2"/>
    ///   </joint></robot>"#;
    /// let chain = Chain::<1>::from_urdf_str(urdf, "a", "b").unwrap();
    /// assert_eq!(chain.joints()[0].name, "j");
    /// assert!(matches!(
    ///     Chain::<2>::from_urdf_str(urdf, "a", "b"),
    ///     Err(ChainError::JointCount { expected: 2, found: 1 })
    /// ));
    /// ```
    pub fn from_urdf_str(urdf: &str, base: &str, tip: &str) -> Result<Self, ChainError> {
        let robot =
            urdf_rs::read_from_string(urdf).map_err(|e| ChainError::Parse(e.to_string()))?;
        Self::from_urdf_robot(&robot, base, tip)
    }

    /// The chain from link `base` to link `tip` of a parsed URDF robot.
    pub fn from_urdf_robot(
        robot: &urdf_rs::Robot,
        base: &str,
        tip: &str,
    ) -> Result<Self, ChainError> {
        let base_name = name(base)?;
        let tip_name = name(tip)?;
        for (link, n) in [(base, base_name), (tip, tip_name)] {
            if !robot.links.iter().any(|l| l.name == link) {
                return Err(ChainError::LinkNotFound { link: n });
            }
        }

        // Walk up from the tip to the base through each link's parent joint.
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut link = tip;
        while link != base {
            let parent_joint = robot.joints.iter().find(|j| j.child.link == link);
            match parent_joint {
                Some(j) if path.len() <= robot.joints.len() => {
                    path.push(j);
                    link = &j.parent.link;
                }
                _ => {
                    return Err(ChainError::NotAnAncestor {
                        base: base_name,
                        tip: tip_name,
                    });
                }
            }
        }
        path.reverse();

        // Fold fixed joints into the next moving joint's origin (or the tip).
        let mut joints: Vec<Joint> = Vec::with_capacity(N);
        let mut pending = IsometryMatrix3::identity();
        for j in path {
            let joint = name(&j.name)?;
            let origin = pending * origin_of(j);
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    pending = origin;
                    continue;
                }
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Revolute,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Floating => return Err(unsupported(joint, "floating")),
                urdf_rs::JointType::Planar => return Err(unsupported(joint, "planar")),
                urdf_rs::JointType::Spherical => return Err(unsupported(joint, "spherical")),
            };
            let l = &j.limit;
            let limits = if j.joint_type == urdf_rs::JointType::Continuous {
                JointLimits {
                    velocity: l.velocity,
                    effort: l.effort,
                    ..JointLimits::NONE
                }
            } else {
                JointLimits {
                    lower: l.lower,
                    upper: l.upper,
                    velocity: l.velocity,
                    effort: l.effort,
                }
            };
            let axis = Vector3::from(j.axis.xyz.0);
            joints.push(Joint::new(joint, kind, origin, axis, limits)?);
            pending = IsometryMatrix3::identity();
        }
        let found = joints.len();
        let joints: [Joint; N] = joints
            .try_into()
            .map_err(|_| ChainError::JointCount { expected: N, found })?;
        Chain::new(base_name, tip_name, joints, pending)
    }
}

fn name(s: &str) -> Result<Name, ChainError> {
    Name::new(s).ok_or(ChainError::NameTooLong {
        name: Name::truncated(s),
    })
}

fn unsupported(joint: Name, kind: &'static str) -> ChainError {
    ChainError::UnsupportedJoint { joint, kind }
}

/// A URDF `<origin>`: translation `xyz`, rotation `Rz(y) Ry(p) Rx(r)`.
fn origin_of(j: &urdf_rs::Joint) -> IsometryMatrix3<f64> {
    let [x, y, z] = j.origin.xyz.0;
    let [r, p, yaw] = j.origin.rpy.0;
    IsometryMatrix3::from_parts(
        Translation3::new(x, y, z),
        Rotation3::from_euler_angles(r, p, yaw),
    )
}
