//! Helpers shared by the integration tests (each test binary uses a part).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod counting_alloc;
pub mod plant;
pub mod random;
pub mod sensor;

use asmc_core::Chain;

/// A proptest configuration with `cases` cases and a fixed seed, so that
/// every run (and CI) explores the same inputs; `PROPTEST_RNG_SEED` can
/// still choose another.
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    let seed = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x00a5_3c00);
    proptest::test_runner::Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..proptest::test_runner::Config::default()
    }
}

/// The project's Sawyer URDF.
pub const SAWYER_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
/// Committed reference data (written by `tests/mujoco_reference.py`).
pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/fixtures");

/// The Sawyer chain `right_arm_base_link → tool_tip`.
pub fn sawyer() -> Chain<7> {
    Chain::from_urdf_file(SAWYER_URDF, "right_arm_base_link", "tool_tip").expect("sawyer.urdf")
}

/// The project's UR5e URDF (6 joints, written by `urdf/generate.py`).
pub const UR5E_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/ur5e.urdf");

/// The UR5e chain `base → tool_tip`.
pub fn ur5e() -> Chain<6> {
    Chain::from_urdf_file(UR5E_URDF, "base", "tool_tip").expect("ur5e.urdf")
}

/// A CSV fixture as its header and rows of fields.
pub fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let path = format!("{FIXTURES}/{name}");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect::<Vec<_>>());
    let header = lines.next().expect("header");
    (header, lines.collect())
}

/// The fields of `row` whose column names start with `prefix`, as numbers, in
/// column order.
pub fn columns(header: &[String], row: &[String], prefix: &str) -> Vec<f64> {
    header
        .iter()
        .zip(row)
        .filter(|(h, _)| h.starts_with(prefix))
        .map(|(_, v)| v.parse::<f64>().expect("number"))
        .collect()
}
