//! Bad descriptions and bad states give typed errors that name the culprit;
//! nothing panics.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::kinematics::{RPY_SINGULARITY_COS, rpy_rate_matrix_inverse};
use asmc_core::{Chain, ChainError, KinematicsError, Name};
use nalgebra::SVector;

const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="JTYPE"><parent link="a"/><child link="c"/>
    <origin xyz="ORIGIN"/><axis xyz="AXIS"/><limit lower="LOWER" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

fn urdf(jtype: &str, origin: &str, axis: &str, lower: &str) -> String {
    TWO_LINKS
        .replace("JTYPE", jtype)
        .replace("ORIGIN", origin)
        .replace("AXIS", axis)
        .replace("LOWER", lower)
}

fn good() -> String {
    urdf("revolute", "0 0 0.1", "0 1 0", "-1")
}

#[test]
fn missing_links_are_named() {
    let e = Chain::<1>::from_urdf_str(&good(), "a", "nope").unwrap_err();
    assert_eq!(
        e,
        ChainError::LinkNotFound {
            link: Name::new("nope").unwrap()
        }
    );
    assert!(e.to_string().contains("`nope`"));
    let e = Chain::<1>::from_urdf_str(&good(), "base", "b").unwrap_err();
    assert!(matches!(e, ChainError::LinkNotFound { link } if link == "base"));
}

#[test]
fn a_branch_off_the_path_is_rejected() {
    // b and c are siblings under a: no serial chain from b to c.
    let e = Chain::<2>::from_urdf_str(&good(), "b", "c").unwrap_err();
    assert!(matches!(e, ChainError::NotAnAncestor { base, tip } if base == "b" && tip == "c"));
    // Upside down.
    let e = Chain::<1>::from_urdf_str(&good(), "c", "a").unwrap_err();
    assert!(matches!(e, ChainError::NotAnAncestor { .. }));
    // The Sawyer's head is on a branch off the arm.
    let e = Chain::<7>::from_urdf_file(common::SAWYER_URDF, "head", "tool_tip").unwrap_err();
    assert!(matches!(e, ChainError::NotAnAncestor { .. }), "{e}");
}

#[test]
fn unsupported_joint_types_are_named() {
    for kind in ["floating", "planar", "spherical"] {
        let e =
            Chain::<1>::from_urdf_str(&urdf(kind, "0 0 0", "0 0 1", "-1"), "a", "c").unwrap_err();
        assert!(
            matches!(e, ChainError::UnsupportedJoint { joint, kind: k } if joint == "j2" && k == kind),
            "{kind}: {e}"
        );
    }
}

#[test]
fn wrong_joint_count_says_both_counts() {
    let e = Chain::<3>::from_urdf_file(common::SAWYER_URDF, "right_arm_base_link", "tool_tip")
        .unwrap_err();
    assert_eq!(
        e,
        ChainError::JointCount {
            expected: 3,
            found: 7
        }
    );
    assert_eq!(
        e.to_string(),
        "the chain has 7 moving joints but 3 were expected"
    );
    // A fixed-only path is a chain of 0 joints.
    let c = Chain::<0>::from_urdf_file(common::SAWYER_URDF, "right_hand", "tool_tip").unwrap();
    let p = c.pose(&SVector::zeros()).unwrap();
    assert!((p.position.z - 0.0316).abs() < 1e-12);
}

#[test]
fn non_finite_numbers_are_rejected() {
    for (origin, axis, lower, field) in [
        ("0 nan 0", "0 0 1", "-1", "origin"),
        ("0 0 inf", "0 0 1", "-1", "origin"),
        ("0 0 0", "0 NaN 1", "-1", "axis"),
        ("0 0 0", "0 0 1", "nan", "limit"),
    ] {
        let e = Chain::<1>::from_urdf_str(&urdf("revolute", origin, axis, lower), "a", "c")
            .unwrap_err();
        assert!(
            matches!(e, ChainError::NonFinite { joint, field: f } if joint == "j2" && f == field),
            "{origin} / {axis} / {lower}: {e}"
        );
    }
}

#[test]
fn bad_axes_and_limits_are_rejected() {
    let e =
        Chain::<1>::from_urdf_str(&urdf("revolute", "0 0 0", "0 0 0", "-1"), "a", "c").unwrap_err();
    assert!(matches!(e, ChainError::ZeroAxis { joint } if joint == "j2"));
    let e =
        Chain::<1>::from_urdf_str(&urdf("revolute", "0 0 0", "0 0 1", "2"), "a", "c").unwrap_err();
    assert!(matches!(e, ChainError::InvalidLimits { joint } if joint == "j2"));
    // Continuous joints have no position limits.
    let c =
        Chain::<1>::from_urdf_str(&urdf("continuous", "0 0 0", "0 0 1", "2"), "a", "c").unwrap();
    assert_eq!(c.lower_limits()[0], f64::NEG_INFINITY);
    assert_eq!(c.upper_limits()[0], f64::INFINITY);
}

#[test]
fn unparseable_urdf_and_missing_files_are_parse_errors() {
    let e = Chain::<1>::from_urdf_str("<robot", "a", "b").unwrap_err();
    assert!(matches!(e, ChainError::Parse(_)), "{e}");
    let e = Chain::<1>::from_urdf_file("/no/such/file.urdf", "a", "b").unwrap_err();
    assert!(
        matches!(&e, ChainError::Parse(m) if m.contains("/no/such/file.urdf")),
        "{e}"
    );
}

#[test]
fn overlong_names_are_rejected() {
    let long = "l".repeat(Name::CAPACITY + 1);
    let e = Chain::<1>::from_urdf_str(&good(), &long, "b").unwrap_err();
    assert!(matches!(e, ChainError::NameTooLong { name } if name.as_str().len() == Name::CAPACITY));
}

#[test]
fn non_finite_states_name_the_argument_and_index() {
    let chain = common::sawyer();
    let mut q = SVector::<f64, 7>::zeros();
    q[4] = f64::NAN;
    let e = chain.kinematics(&q, &SVector::zeros()).unwrap_err();
    assert_eq!(
        e,
        KinematicsError::NonFinite {
            argument: "q",
            index: 4
        }
    );
    assert_eq!(e.to_string(), "`q[4]` is NaN or infinite");
    assert!(chain.pose(&q).is_err());
    let mut qd = SVector::<f64, 7>::zeros();
    qd[6] = f64::INFINITY;
    let e = chain.kinematics(&SVector::zeros(), &qd).unwrap_err();
    assert_eq!(
        e,
        KinematicsError::NonFinite {
            argument: "qd",
            index: 6
        }
    );
}

#[test]
fn rpy_singularity_is_reported() {
    let beta = core::f64::consts::FRAC_PI_2;
    let e = rpy_rate_matrix_inverse(0.3, beta).unwrap_err();
    assert!(
        matches!(e, KinematicsError::RpySingular { cos_beta } if cos_beta.abs() < RPY_SINGULARITY_COS)
    );
    assert!(rpy_rate_matrix_inverse(0.3, beta - 1e-3).is_ok());

    // A one-joint arm that pitches the tool to β = π/2.
    let urdf = r#"<robot name="p"><link name="a"/><link name="b"/>
      <joint name="pitch" type="revolute"><parent link="a"/><child link="b"/>
      <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"#;
    let chain = Chain::<1>::from_urdf_str(urdf, "a", "b").unwrap();
    let k = chain
        .kinematics(&SVector::from([beta]), &SVector::zeros())
        .unwrap();
    assert!(matches!(
        k.analytic_jacobian(),
        Err(KinematicsError::RpySingular { .. })
    ));
    let k = chain
        .kinematics(&SVector::from([0.5]), &SVector::zeros())
        .unwrap();
    assert!(k.analytic_jacobian().is_ok());
}
