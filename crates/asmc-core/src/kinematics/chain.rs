//! The serial chain `Chain<N>` and its per-tick kinematics, eqs. (1)–(4).

use nalgebra::{IsometryMatrix3, Matrix3, SMatrix, SVector, Vector3, Vector6};

use super::joint::{Joint, JointKind, is_finite_isometry};
use super::pose::Pose;
use super::rpy::{RPY_SINGULARITY_COS, rpy_rate_matrix_inverse};
use crate::finite::first_non_finite;
use crate::{ChainError, KinematicsError, Name};

/// A serial kinematic chain of `N` moving joints between a base link and a
/// tip link.
///
/// Built once (from a URDF with `Chain::from_urdf_str` /
/// `Chain::from_urdf_file` under the `std` feature, or from joints with
/// [`Chain::new`]); after that every query works on the stack and allocates
/// nothing. Fixed joints on the path are folded into the moving joints'
/// origins and into [`Chain::tip_offset`].
///
/// ```
/// # #[cfg(feature = "std")] {
/// use asmc_core::Chain;
/// use nalgebra::SVector;
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
/// let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
/// let q = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
/// let k = chain.kinematics(&q, &SVector::zeros())?;
/// // The tool points down at the paper's home posture q0.
/// assert!(k.pose.rotation.matrix()[(2, 2)] < -0.99);
/// let j = k.analytic_jacobian()?; // 6×7, ṗ = J q̇, eq. (2)
/// assert_eq!(j.shape(), (6, 7));
/// # }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Chain<const N: usize> {
    base: Name,
    tip: Name,
    joints: [Joint; N],
    tip_offset: IsometryMatrix3<f64>,
}

/// Everything the controllers need from the kinematics in one tick, computed
/// by [`Chain::kinematics`].
///
/// Twists are ordered `[v; ω]`: linear velocity of the tip frame's origin
/// (m/s), then angular velocity (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics<const N: usize> {
    /// Tip pose `p = l(q)`, eq. (1).
    pub pose: Pose,
    /// `[α β γ]` of the pose (rad), `⁰Rₙ = Rx(α) Ry(β) Rz(γ)`.
    pub rpy: Vector3<f64>,
    /// Base-frame geometric Jacobian `J₀`: `[v; ω] = J₀ q̇`, both in base axes.
    pub jacobian_base: SMatrix<f64, 6, N>,
    /// Tool-frame geometric Jacobian `Jn = blkdiag(⁰Rₙᵀ, ⁰Rₙᵀ) J₀`: the same
    /// twist expressed in tip axes, eq. (4).
    pub jacobian_tool: SMatrix<f64, 6, N>,
    /// `J̇₀ q̇`: the tip's classical linear and angular acceleration at
    /// `q̈ = 0`, base axes (m/s², rad/s²).
    pub jdot_qdot_base: Vector6<f64>,
    /// `J̇n q̇`, with `J̇n` the time derivative of the tool-frame Jacobian
    /// matrix (so that `d/dt (Jn q̇) = Jn q̈ + J̇n q̇`); needed by the
    /// admittance baseline, eq. (44).
    pub jdot_qdot_tool: Vector6<f64>,
}

impl<const N: usize> Default for Kinematics<N> {
    /// The identity pose, zero Jacobians and accelerations (storage for
    /// [`Chain::kinematics_into`]).
    fn default() -> Self {
        Self {
            pose: IsometryMatrix3::identity().into(),
            rpy: Vector3::zeros(),
            jacobian_base: SMatrix::zeros(),
            jacobian_tool: SMatrix::zeros(),
            jdot_qdot_base: Vector6::zeros(),
            jdot_qdot_tool: Vector6::zeros(),
        }
    }
}

impl<const N: usize> Kinematics<N> {
    /// `M(α, β)⁻¹` with `sin`, `cos` of `α, β` read off `⁰Rₙ` (no
    /// trigonometry): `sβ = R₀₂`, `cβ = hypot(R₀₀, R₀₁)`,
    /// `sα = −R₁₂/cβ`, `cα = R₂₂/cβ`.
    fn rpy_rate_inverse(&self) -> Result<Matrix3<f64>, KinematicsError> {
        let r = self.pose.rotation.matrix();
        let cb = libm::hypot(r[(0, 0)], r[(0, 1)]);
        if cb < RPY_SINGULARITY_COS || cb.is_nan() {
            // Also the NaN case; same error as the angle-based inverse.
            return rpy_rate_matrix_inverse(self.rpy[0], self.rpy[1]);
        }
        let (sb, sa, ca) = (r[(0, 2)], -r[(1, 2)] / cb, r[(2, 2)] / cb);
        let tb = sb / cb;
        Ok(Matrix3::new(
            1.0,
            sa * tb,
            -ca * tb,
            0.0,
            ca,
            sa,
            0.0,
            -sa / cb,
            ca / cb,
        ))
    }

    /// The paper's pose vector `p = [x y z α β γ]` (m, rad).
    pub fn pose_vector(&self) -> Vector6<f64> {
        let x = &self.pose.position;
        let a = &self.rpy;
        Vector6::new(x[0], x[1], x[2], a[0], a[1], a[2])
    }

    /// `L = blkdiag(I₃, M(α, β)⁻¹)` of eq. (4), or
    /// [`KinematicsError::RpySingular`] near `cos β = 0`.
    pub fn rpy_map(&self) -> Result<SMatrix<f64, 6, 6>, KinematicsError> {
        let m_inv = self.rpy_rate_inverse()?;
        let mut l = SMatrix::<f64, 6, 6>::identity();
        l.fixed_view_mut::<3, 3>(3, 3).copy_from(&m_inv);
        Ok(l)
    }

    /// Analytic Jacobian `J = L R Jn` of eq. (4): `ṗ = J q̇` with
    /// `p = [x y z α β γ]`. Fails with [`KinematicsError::RpySingular`] where
    /// `|cos β| <` [`RPY_SINGULARITY_COS`](super::RPY_SINGULARITY_COS).
    pub fn analytic_jacobian(&self) -> Result<SMatrix<f64, 6, N>, KinematicsError> {
        let mut j = SMatrix::zeros();
        self.analytic_jacobian_into(&mut j)?;
        Ok(j)
    }

    /// [`Kinematics::analytic_jacobian`] into caller-owned storage (a
    /// control loop keeps one and avoids moving 6 × N values a tick); on
    /// error `j` is left unchanged.
    ///
    /// ```
    /// # #[cfg(feature = "std")] {
    /// use asmc_core::Chain;
    /// use nalgebra::{SMatrix, SVector};
    /// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
    /// let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
    /// let q = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    /// let k = chain.kinematics(&q, &SVector::zeros())?;
    /// let mut j = SMatrix::<f64, 6, 7>::zeros();
    /// k.analytic_jacobian_into(&mut j)?;
    /// assert_eq!(j, k.analytic_jacobian()?);
    /// # }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn analytic_jacobian_into(
        &self,
        j: &mut SMatrix<f64, 6, N>,
    ) -> Result<(), KinematicsError> {
        // R Jn = J₀, so J = L J₀: rows 0–2 unchanged, rows 3–5 mapped by M⁻¹.
        let m_inv = self.rpy_rate_inverse()?;
        j.fixed_rows_mut::<3>(0)
            .copy_from(&self.jacobian_base.fixed_rows::<3>(0));
        j.fixed_rows_mut::<3>(3)
            .copy_from(&(m_inv * self.jacobian_base.fixed_rows::<3>(3)));
        Ok(())
    }
}

impl<const N: usize> Chain<N> {
    /// A chain from its moving joints (base to tip) and the fixed transform
    /// from the last joint's child frame to the tip frame.
    pub fn new(
        base: Name,
        tip: Name,
        joints: [Joint; N],
        tip_offset: IsometryMatrix3<f64>,
    ) -> Result<Self, ChainError> {
        if !is_finite_isometry(&tip_offset) {
            return Err(ChainError::NonFinite {
                joint: tip,
                field: "origin",
            });
        }
        Ok(Self {
            base,
            tip,
            joints,
            tip_offset,
        })
    }

    /// Name of the base link: the frame every base-frame quantity is in.
    pub fn base_link(&self) -> &Name {
        &self.base
    }

    /// Name of the tip link: the controlled (tool) frame.
    pub fn tip_link(&self) -> &Name {
        &self.tip
    }

    /// The moving joints, base to tip.
    pub fn joints(&self) -> &[Joint; N] {
        &self.joints
    }

    /// Fixed transform from the last moving joint's child frame to the tip.
    pub fn tip_offset(&self) -> &IsometryMatrix3<f64> {
        &self.tip_offset
    }

    /// Lower position limits (rad or m).
    pub fn lower_limits(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.joints[i].limits.lower)
    }

    /// Upper position limits (rad or m).
    pub fn upper_limits(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.joints[i].limits.upper)
    }

    /// Velocity limits (rad/s or m/s).
    pub fn velocity_limits(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.joints[i].limits.velocity)
    }

    /// Effort limits (N·m or N).
    pub fn effort_limits(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.joints[i].limits.effort)
    }

    /// Tip pose `p = l(q)`, eq. (1). `q` in rad (m for prismatic joints).
    pub fn pose(&self, q: &SVector<f64, N>) -> Result<Pose, KinematicsError> {
        check_finite(q, "q")?;
        let mut t = IsometryMatrix3::identity();
        for (joint, &qi) in self.joints.iter().zip(q.iter()) {
            t *= joint.transform(qi);
        }
        Ok((t * self.tip_offset).into())
    }

    /// Pose, Jacobians (base, tool; analytic on demand) and `J̇ q̇` at joint
    /// positions `q` and velocities `qd` (rad, rad/s; m, m/s for prismatic
    /// joints), without heap allocation.
    #[inline]
    pub fn kinematics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<Kinematics<N>, KinematicsError> {
        let mut k = Kinematics::default();
        self.kinematics_into(q, qd, &mut k)?;
        Ok(k)
    }

    /// [`Chain::kinematics`] into caller-owned storage: the per-tick form
    /// for a controller that keeps one [`Kinematics`] (the result is
    /// ~0.9 KB for seven joints, and a moved result is a copy). On error
    /// `out` is unspecified.
    pub fn kinematics_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut Kinematics<N>,
    ) -> Result<(), KinematicsError> {
        self.fill::<true>(q, qd, out)
    }

    /// The pose and the Jacobians only, for a controller that needs no
    /// `J̇ q̇` (the ASMC tick): both `jdot_qdot_*` are set to NaN.
    pub(crate) fn jacobians_into(
        &self,
        q: &SVector<f64, N>,
        out: &mut Kinematics<N>,
    ) -> Result<(), KinematicsError> {
        self.fill::<false>(q, &SVector::zeros(), out)
    }

    /// [`Chain::kinematics_into`], with the velocity terms (`RATES`) or
    /// without.
    #[inline(always)]
    fn fill<const RATES: bool>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut Kinematics<N>,
    ) -> Result<(), KinematicsError> {
        check_finite(q, "q")?;
        if RATES {
            check_finite(qd, "qd")?;
        }

        // Forward pass: each joint's child-frame origin o_k and axis z_k (base
        // frame), with the velocity v_k of o_k, the child link's angular
        // velocity ω_k and ż_k = ω_k × z_k.
        let zero = Vector3::zeros();
        let mut origin = [zero; N];
        let mut axis = [zero; N];
        let mut vel = [zero; N];
        let mut axis_rate = [zero; N];
        let mut t = IsometryMatrix3::identity();
        let (mut o_prev, mut v_prev, mut w) = (zero, zero, zero);
        for k in 0..N {
            let joint = &self.joints[k];
            t *= joint.transform(q[k]);
            let o = t.translation.vector;
            let z = t.rotation * joint.axis.into_inner(); // column 2 for z axes
            origin[k] = o;
            axis[k] = z;
            if RATES {
                let mut v = v_prev + w.cross(&(o - o_prev));
                match joint.kind {
                    JointKind::Revolute => w += z * qd[k],
                    JointKind::Prismatic => v += z * qd[k],
                }
                vel[k] = v;
                axis_rate[k] = w.cross(&z);
                (o_prev, v_prev) = (o, v);
            }
        }
        let tip = t * self.tip_offset;
        let p = tip.translation.vector;
        let p_dot = v_prev + w.cross(&(p - o_prev));

        // Geometric Jacobian (base frame) and J̇₀ q̇, column by column:
        // revolute  J_k = [z_k × (p − o_k); z_k],
        //           J̇_k = [ż_k × (p − o_k) + z_k × (ṗ − v_k); ż_k];
        // prismatic J_k = [z_k; 0],  J̇_k = [ż_k; 0].
        let j0 = &mut out.jacobian_base;
        let (mut acc_lin, mut acc_ang) = (zero, zero);
        for k in 0..N {
            let (z, zd) = (axis[k], axis_rate[k]);
            match self.joints[k].kind {
                JointKind::Revolute => {
                    let r = p - origin[k];
                    j0.fixed_view_mut::<3, 1>(0, k).copy_from(&z.cross(&r));
                    j0.fixed_view_mut::<3, 1>(3, k).copy_from(&z);
                    if RATES {
                        acc_lin += (zd.cross(&r) + z.cross(&(p_dot - vel[k]))) * qd[k];
                        acc_ang += zd * qd[k];
                    }
                }
                JointKind::Prismatic => {
                    j0.fixed_view_mut::<3, 1>(0, k).copy_from(&z);
                    j0.fixed_view_mut::<3, 1>(3, k).fill(0.0);
                    if RATES {
                        acc_lin += zd * qd[k];
                    }
                }
            }
        }

        // Tool frame: Jn = blkdiag(Rᵀ, Rᵀ) J₀, and since Ṙᵀ x = −Rᵀ (ω × x),
        // J̇n q̇ = [Rᵀ (J̇v q̇ − ω × ṗ); Rᵀ J̇ω q̇].
        let rt: Matrix3<f64> = tip.rotation.matrix().transpose();
        let jn = &mut out.jacobian_tool;
        jn.fixed_rows_mut::<3>(0)
            .copy_from(&(rt * j0.fixed_rows::<3>(0)));
        jn.fixed_rows_mut::<3>(3)
            .copy_from(&(rt * j0.fixed_rows::<3>(3)));
        out.pose = Pose::from(tip);
        out.rpy = out.pose.rpy();
        if RATES {
            let tool_lin = rt * (acc_lin - w.cross(&p_dot));
            let tool_ang = rt * acc_ang;
            out.jdot_qdot_base = stack(&acc_lin, &acc_ang);
            out.jdot_qdot_tool = stack(&tool_lin, &tool_ang);
        } else {
            out.jdot_qdot_base = Vector6::repeat(f64::NAN);
            out.jdot_qdot_tool = Vector6::repeat(f64::NAN);
        }
        Ok(())
    }
}

fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}

fn check_finite<const N: usize>(
    x: &SVector<f64, N>,
    argument: &'static str,
) -> Result<(), KinematicsError> {
    match first_non_finite(x.as_slice()) {
        Some(index) => Err(KinematicsError::NonFinite { argument, index }),
        None => Ok(()),
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// Revolute about a skew axis, prismatic, revolute about z.
    const URDF: &str = r#"<robot name="t">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.1"/><axis xyz="0 1 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
        <origin xyz="0 0.3 0" rpy="0 0.5 0"/><axis xyz="1 0 0.3"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="j3" type="revolute"><parent link="c"/><child link="d"/>
        <origin xyz="0 0 0.15"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    /// The ASMC's kinematics without velocity terms: the pose and both
    /// Jacobians exactly as the full computation gives them, `J̇ q̇` NaN.
    #[test]
    fn jacobians_into_matches_kinematics_without_the_rates() {
        let chain = Chain::<3>::from_urdf_str(URDF, "a", "d").expect("chain");
        let (q, qd) = (
            SVector::from([0.4, -0.2, 1.1]),
            SVector::from([0.3, 0.5, -0.7]),
        );
        let full = chain.kinematics(&q, &qd).expect("kinematics");
        let mut k = Kinematics::default();
        chain.jacobians_into(&q, &mut k).expect("jacobians");
        assert_eq!(k.pose, full.pose);
        assert_eq!(k.rpy, full.rpy);
        assert_eq!(k.jacobian_base, full.jacobian_base);
        assert_eq!(k.jacobian_tool, full.jacobian_tool);
        assert!(
            k.jdot_qdot_base
                .iter()
                .chain(&k.jdot_qdot_tool)
                .all(|v| v.is_nan())
        );
        let mut bad = q;
        bad[1] = f64::NAN;
        assert!(chain.jacobians_into(&bad, &mut k).is_err());
    }
}
