//! asmc-core's kinematics against MuJoCo's, on the committed fixture of 1000
//! random Sawyer states written by `tests/mujoco_reference.py` (MuJoCo's own
//! URDF parser, `mj_jacSite`, `mj_jacDot`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::Chain;
use common::{columns, read_csv, sawyer};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};

const TOL: f64 = 1e-9;

fn max_abs_diff<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
) -> f64 {
    (a - b).abs().max()
}

#[test]
fn pose_jacobians_and_jdot_match_mujoco() {
    let chain = sawyer();
    let (header, rows) = read_csv("sawyer_mujoco_kinematics.csv");
    assert!(rows.len() >= 1000, "fixture has {} states", rows.len());
    let mut worst = [0.0f64; 6];
    for (i, row) in rows.iter().enumerate() {
        let q = SVector::<f64, 7>::from_column_slice(&columns(&header, row, "q")[..7]);
        let qd = SVector::<f64, 7>::from_column_slice(&columns(&header, row, "qd"));
        let p = Vector3::from_column_slice(&columns(&header, row, "p"));
        let r = Matrix3::from_row_slice(&columns(&header, row, "R"));
        let jv = SMatrix::<f64, 3, 7>::from_row_slice(&columns(&header, row, "Jv"));
        let jw = SMatrix::<f64, 3, 7>::from_row_slice(&columns(&header, row, "Jw"));
        let jdqd = Vector6::from_column_slice(&columns(&header, row, "Jdqd"));
        let mut j0 = SMatrix::<f64, 6, 7>::zeros();
        j0.fixed_rows_mut::<3>(0).copy_from(&jv);
        j0.fixed_rows_mut::<3>(3).copy_from(&jw);
        // Tool-frame Jacobian from MuJoCo's: both blocks rotated into tool axes.
        let mut jn = SMatrix::<f64, 6, 7>::zeros();
        jn.fixed_rows_mut::<3>(0).copy_from(&(r.transpose() * jv));
        jn.fixed_rows_mut::<3>(3).copy_from(&(r.transpose() * jw));

        let k = chain.kinematics(&q, &qd).unwrap();
        let errors = [
            (k.pose.position - p).abs().max(),
            max_abs_diff(k.pose.rotation.matrix(), &r),
            max_abs_diff(&k.jacobian_base, &j0),
            max_abs_diff(&k.jacobian_tool, &jn),
            (k.jdot_qdot_base - jdqd).abs().max() / jdqd.abs().max().max(1.0),
            (chain.pose(&q).unwrap().position - p).abs().max(),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            *w = w.max(e);
        }
        assert!(
            errors.iter().all(|&e| e <= TOL),
            "state {i} (q = {:?}): errors [pos, R, J0, Jn, J̇q̇, pose()] = {errors:?}",
            q.as_slice()
        );
    }
    println!(
        "worst [pos, R, J0, Jn, J̇q̇ (rel), pose()] over {} states: {worst:?}",
        rows.len()
    );
}

/// Joint limits read from the URDF, and each joint's anchor and axis at
/// `q = 0`, against MuJoCo's model of the same file.
#[test]
fn joint_limits_anchors_and_axes_match_mujoco() {
    let chain = sawyer();
    let (header, rows) = read_csv("sawyer_mujoco_joints.csv");
    assert_eq!(rows.len(), 7);
    let k = chain
        .kinematics(&SVector::zeros(), &SVector::zeros())
        .unwrap();
    let anchors = joint_origins_at_zero();
    for (i, row) in rows.iter().enumerate() {
        let joint = &chain.joints()[i];
        assert_eq!(joint.name, row[0].as_str());
        assert_eq!(joint.limits.lower, row[1].parse::<f64>().unwrap());
        assert_eq!(joint.limits.upper, row[2].parse::<f64>().unwrap());
        let anchor = Vector3::from_column_slice(&columns(&header, row, "anchor_"));
        let axis = Vector3::from_column_slice(&columns(&header, row, "axis_"));
        assert!(
            (anchors[i] - anchor).norm() < TOL,
            "{}: anchor {anchors:?}",
            joint.name
        );
        let z = k.jacobian_base.fixed_view::<3, 1>(3, i).into_owned();
        assert!(
            (z - axis).norm() < TOL,
            "{}: axis {z:?} vs {axis:?}",
            joint.name
        );
    }
}

/// Origins of `right_l0 … right_l6` at q = 0, from sub-chains of the URDF
/// (for a revolute joint the child frame's origin is on its axis).
fn joint_origins_at_zero() -> Vec<Vector3<f64>> {
    fn origin<const N: usize>(link: &str) -> Vector3<f64> {
        let c =
            Chain::<N>::from_urdf_file(common::SAWYER_URDF, "right_arm_base_link", link).unwrap();
        c.pose(&SVector::zeros()).unwrap().position
    }
    vec![
        origin::<1>("right_l0"),
        origin::<2>("right_l1"),
        origin::<3>("right_l2"),
        origin::<4>("right_l3"),
        origin::<5>("right_l4"),
        origin::<6>("right_l5"),
        origin::<7>("right_l6"),
    ]
}
