//! The Sawyer at q = 0 against the reference positions published with its
//! description (world positions of the joint anchors and of the flange with
//! the base at the origin, computed by MuJoCo on the Menagerie model, which
//! has the same joint origins as Rethink's URDF), and the tool frames asmc
//! adds below the flange.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::Chain;
use nalgebra::{SVector, Vector3};

const TOL: f64 = 1e-6; // the published positions have 4–5 decimals

fn origin_at_zero<const N: usize>(tip: &str) -> Vector3<f64> {
    let chain =
        Chain::<N>::from_urdf_file(common::SAWYER_URDF, "right_arm_base_link", tip).unwrap();
    chain.pose(&SVector::zeros()).unwrap().position
}

#[test]
fn joint_anchors_at_zero() {
    let expected = [
        (
            "right_j1",
            origin_at_zero::<2>("right_l1"),
            [0.081, 0.05, 0.317],
        ),
        (
            "right_j2",
            origin_at_zero::<3>("right_l2"),
            [0.221, 0.1925, 0.317],
        ),
        (
            "right_j3",
            origin_at_zero::<4>("right_l3"),
            [0.481, 0.1505, 0.317],
        ),
        (
            "right_j4",
            origin_at_zero::<5>("right_l4"),
            [0.606, 0.024, 0.317],
        ),
        (
            "right_j5",
            origin_at_zero::<6>("right_l5"),
            [0.881, 0.055, 0.317],
        ),
        (
            "right_j6",
            origin_at_zero::<7>("right_l6"),
            [0.991, 0.1603, 0.317],
        ),
    ];
    for (joint, got, want) in expected {
        let e = (got - Vector3::from(want)).norm();
        assert!(e < TOL, "{joint}: anchor {got:?}, expected {want:?}");
    }
}

#[test]
fn flange_and_tool_tip_at_zero() {
    let flange = origin_at_zero::<7>("right_hand");
    assert!(
        (flange - Vector3::new(1.0155, 0.1603, 0.317)).norm() < TOL,
        "{flange:?}"
    );

    // tool_tip is 21.6 mm (sensor) + 10 mm (tool) along the flange's z axis.
    let hand = Chain::<7>::from_urdf_file(common::SAWYER_URDF, "right_arm_base_link", "right_hand")
        .unwrap()
        .pose(&SVector::zeros())
        .unwrap();
    let tip = common::sawyer().pose(&SVector::zeros()).unwrap();
    let offset = hand.rotation.inverse() * (tip.position - hand.position);
    assert!(
        (offset - Vector3::new(0.0, 0.0, 0.0316)).norm() < 1e-12,
        "{offset:?}"
    );
    assert!(
        hand.rotation
            .matrix()
            .relative_eq(tip.rotation.matrix(), 1e-12, 1e-12)
    );
}

/// At the paper's home posture q0 the tool points down near the centre of the
/// paper's circle (x ≈ 0.40 m, y ≈ 0.16 m in its top views).
#[test]
fn paper_home_posture_points_the_tool_down() {
    let q0 = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    let pose = common::sawyer().pose(&q0).unwrap();
    let z = pose.rotation.matrix().column(2).into_owned();
    assert!(
        z.dot(&Vector3::new(0.0, 0.0, -1.0)) > 0.999,
        "tool z = {z:?}"
    );
    assert!((pose.position.x - 0.45).abs() < 0.05 && (pose.position.y - 0.16).abs() < 0.02);
}

#[test]
fn joint_names_and_limits_come_from_the_urdf() {
    let chain = common::sawyer();
    let names: Vec<&str> = chain.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "right_j0", "right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6"
        ]
    );
    let v = chain.velocity_limits();
    let e = chain.effort_limits();
    assert_eq!(
        v.as_slice(),
        [1.74, 1.328, 1.957, 1.957, 3.485, 3.485, 4.545]
    );
    assert_eq!(e.as_slice(), [80.0, 80.0, 40.0, 40.0, 9.0, 9.0, 9.0]);
    assert_eq!(chain.upper_limits()[6], 4.7124);
    assert_eq!(chain.lower_limits()[1], -3.8095);
    assert_eq!(chain.base_link(), &"right_arm_base_link");
    assert_eq!(chain.tip_link(), &"tool_tip");
}
