//! Identities of the kinematics that must hold for every state: Jacobians
//! against finite differences of the pose, `J = L R Jn`, `Jn` against the
//! rotated base Jacobian, `J̇ q̇` against differences of the Jacobians, and
//! the RPY maps of eq. (4). On the Sawyer and on a chain that mixes
//! revolute, prismatic, continuous and fixed joints.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::Chain;
use asmc_core::kinematics::{
    rotation_from_rpy, rpy_from_rotation, rpy_rate_matrix, rpy_rate_matrix_inverse, wrap_angle,
};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};
use proptest::prelude::*;

/// Revolute (skew axis), prismatic, fixed (rotated), continuous, prismatic.
const MIXED_URDF: &str = r#"<robot name="mixed">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="tip"/>
  <joint name="rev" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.1"/><axis xyz="0 1 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.3 0" rpy="0 0.5 0"/><axis xyz="1 0 0.3"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="bracket" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.05 0.02 0.1" rpy="1.0 0.2 -0.4"/></joint>
  <joint name="spin" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.15"/><axis xyz="0.2 0 1"/></joint>
  <joint name="lift" type="prismatic"><parent link="d"/><child link="tip"/>
    <origin xyz="0.02 0 0.05" rpy="0 0 0.7"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

fn mixed() -> Chain<4> {
    Chain::from_urdf_str(MIXED_URDF, "base", "tip").unwrap()
}

/// Base-frame Jacobian by central differences of the pose; the angular part
/// from the rotation between the two perturbed poses.
fn fd_jacobian_base<const N: usize>(chain: &Chain<N>, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
    let h = 1e-6;
    let mut j = SMatrix::<f64, 6, N>::zeros();
    for i in 0..N {
        let mut qp = *q;
        let mut qm = *q;
        qp[i] += h;
        qm[i] -= h;
        let (pp, pm) = (chain.pose(&qp).unwrap(), chain.pose(&qm).unwrap());
        let v = (pp.position - pm.position) / (2.0 * h);
        let w = small_rotation_vector(&(pp.rotation * pm.rotation.inverse())) / (2.0 * h);
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
    }
    j
}

/// Analytic Jacobian by central differences of `p = [x y z α β γ]`, angle
/// differences wrapped.
fn fd_jacobian_analytic<const N: usize>(
    chain: &Chain<N>,
    q: &SVector<f64, N>,
) -> SMatrix<f64, 6, N> {
    let h = 1e-6;
    SMatrix::from_fn(|r, c| {
        let mut qp = *q;
        let mut qm = *q;
        qp[c] += h;
        qm[c] -= h;
        let d = chain.pose(&qp).unwrap().to_vector()[r] - chain.pose(&qm).unwrap().to_vector()[r];
        (if r >= 3 { wrap_angle(d) } else { d }) / (2.0 * h)
    })
}

/// `J̇ q̇` by central differences of the Jacobian along `q + t q̇`.
fn fd_jdot_qdot<const N: usize>(
    chain: &Chain<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> (Vector6<f64>, Vector6<f64>) {
    let h = 1e-6;
    let kp = chain.kinematics(&(q + qd * h), qd).unwrap();
    let km = chain.kinematics(&(q - qd * h), qd).unwrap();
    (
        (kp.jacobian_base - km.jacobian_base) * qd / (2.0 * h),
        (kp.jacobian_tool - km.jacobian_tool) * qd / (2.0 * h),
    )
}

/// Rotation vector of a small rotation `r` (its skew part; exact to O(θ³)).
/// Better than `scaled_axis()`, whose `acos` loses half the digits near 0.
fn small_rotation_vector(r: &nalgebra::Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) / 2.0
}

fn blkdiag(r: &Matrix3<f64>) -> SMatrix<f64, 6, 6> {
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m
}

fn check_identities<const N: usize>(chain: &Chain<N>, q: SVector<f64, N>, qd: SVector<f64, N>) {
    let k = chain.kinematics(&q, &qd).unwrap();
    let r = *k.pose.rotation.matrix();
    let scale = 1.0 + k.jacobian_base.abs().max();

    // Jacobians against the pose.
    let fd = fd_jacobian_base(chain, &q);
    let e = (k.jacobian_base - fd).abs().max();
    assert!(e < 1e-7 * scale, "J0 vs finite differences: {e:e}");

    // Jn is J0 in tool axes, and J = L R Jn.
    let e = (blkdiag(&r) * k.jacobian_tool - k.jacobian_base)
        .abs()
        .max();
    assert!(e < 1e-13 * scale, "R Jn vs J0: {e:e}");
    let e = (blkdiag(&r.transpose()) * k.jacobian_base - k.jacobian_tool)
        .abs()
        .max();
    assert!(e < 1e-13 * scale, "Rᵀ J0 vs Jn: {e:e}");

    if libm::cos(k.rpy[1]).abs() > 0.2 {
        let j = k.analytic_jacobian().unwrap();
        let l = k.rpy_map().unwrap();
        let e = (l * blkdiag(&r) * k.jacobian_tool - j).abs().max();
        assert!(e < 1e-12 * scale, "J vs L R Jn: {e:e}");
        let fd = fd_jacobian_analytic(chain, &q);
        let e = (j - fd).abs().max();
        assert!(e < 1e-6 * scale, "J vs finite differences of p: {e:e}");
        assert!((k.pose_vector() - k.pose.to_vector()).norm() < 1e-15);
    }

    // J̇ q̇ against differences of J0 and of Jn.
    let (fd_base, fd_tool) = fd_jdot_qdot(chain, &q, &qd);
    let s = 1.0 + fd_base.abs().max();
    let e = (k.jdot_qdot_base - fd_base).abs().max();
    assert!(e < 1e-6 * s, "J̇0 q̇ vs finite differences: {e:e}");
    let e = (k.jdot_qdot_tool - fd_tool).abs().max();
    assert!(e < 1e-6 * s, "J̇n q̇ vs finite differences: {e:e}");
}

fn vector<const N: usize>(lo: f64, hi: f64) -> impl Strategy<Value = SVector<f64, N>> {
    proptest::collection::vec(lo..hi, N).prop_map(|v| SVector::from_column_slice(&v))
}

fn sawyer_state() -> impl Strategy<Value = (SVector<f64, 7>, SVector<f64, 7>)> {
    let chain = common::sawyer();
    let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
    (vector::<7>(0.0, 1.0), vector::<7>(-2.0, 2.0))
        .prop_map(move |(u, qd)| (lo + (hi - lo).component_mul(&u), qd))
}

proptest! {
    #![proptest_config(common::proptest_config(300))]

    #[test]
    fn sawyer_identities((q, qd) in sawyer_state()) {
        check_identities(&common::sawyer(), q, qd);
    }

    #[test]
    fn mixed_chain_identities(q in vector::<4>(-1.0, 1.0), qd in vector::<4>(-2.0, 2.0)) {
        check_identities(&mixed(), q, qd);
    }

    #[test]
    fn rpy_round_trip(a in -3.1f64..3.1, b in -1.5f64..1.5, c in -3.1f64..3.1) {
        let rpy = Vector3::new(a, b, c);
        let r = rotation_from_rpy(&rpy);
        prop_assert!((rpy_from_rotation(&r) - rpy).norm() < 1e-9);
        // Rx(α) Ry(β) Rz(γ), written out.
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), c);
        prop_assert!((rx * ry * rz).matrix().relative_eq(r.matrix(), 1e-14, 1e-14));
    }

    /// ω = M(α, β) [α̇ β̇ γ̇]ᵀ, and M⁻¹ inverts it.
    #[test]
    fn rpy_rate_matrix_maps_rates_to_angular_velocity(
        a in -3.1f64..3.1, b in -1.4f64..1.4, c in -3.1f64..3.1,
        rates in vector::<3>(-1.0, 1.0),
    ) {
        let rpy = Vector3::new(a, b, c);
        let h = 1e-6;
        let rp = rotation_from_rpy(&(rpy + rates * h));
        let rm = rotation_from_rpy(&(rpy - rates * h));
        let w = small_rotation_vector(&(rp * rm.inverse())) / (2.0 * h);
        let m = rpy_rate_matrix(a, b);
        prop_assert!((m * rates - w).norm() < 1e-8);
        let m_inv = rpy_rate_matrix_inverse(a, b).unwrap();
        prop_assert!((m_inv * m - Matrix3::identity()).norm() < 1e-9 / libm::cos(b).abs());
    }

    #[test]
    fn wrap_angle_is_in_range_and_equivalent(x in -100.0f64..100.0) {
        let w = wrap_angle(x);
        prop_assert!(w > -core::f64::consts::PI && w <= core::f64::consts::PI);
        let turns = (x - w) / core::f64::consts::TAU;
        prop_assert!((turns - turns.round()).abs() < 1e-9);
    }
}

#[test]
fn rpy_at_gimbal_lock_still_reproduces_the_rotation() {
    for b in [core::f64::consts::FRAC_PI_2, -core::f64::consts::FRAC_PI_2] {
        let r = rotation_from_rpy(&Vector3::new(0.7, b, -0.3));
        let rpy = rpy_from_rotation(&r);
        assert!(
            rotation_from_rpy(&rpy)
                .matrix()
                .relative_eq(r.matrix(), 1e-12, 1e-12)
        );
        assert_eq!(rpy[2], 0.0);
    }
}

/// `kinematics_into` writes every field: storage reused from another state
/// (here filled with garbage first) gives exactly what `kinematics` returns,
/// also for the prismatic columns' zero angular rows.
#[test]
fn kinematics_into_reused_storage_equals_kinematics() {
    let chain = mixed();
    let mut k = chain
        .kinematics(
            &SVector::from([0.7, -0.3, 1.1, 0.2]),
            &SVector::from([0.5, 0.4, -0.3, 0.2]),
        )
        .unwrap();
    k.jacobian_base.fill(f64::NAN);
    k.jacobian_tool.fill(f64::NAN);
    for (q, qd) in [
        ([0.1, 0.2, -0.4, 0.3], [0.3, -0.2, 0.1, 0.05]),
        ([-1.0, 0.0, 2.0, -0.5], [0.0, 0.0, 0.0, 0.0]),
    ] {
        let (q, qd) = (SVector::from(q), SVector::from(qd));
        chain.kinematics_into(&q, &qd, &mut k).unwrap();
        assert_eq!(k, chain.kinematics(&q, &qd).unwrap());
    }
    assert_eq!(k.jacobian_base.fixed_view::<3, 1>(3, 1), Vector3::zeros());
}
