//! Shared set-up of the criterion benches: the Sawyer chain and reproducible
//! random joint states. Run the benches with `cargo bench -p asmc-benches`.

use asmc_core::{Chain, ChainError};
use nalgebra::SVector;

/// Path of the project's Sawyer URDF.
pub const SAWYER_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../urdf/sawyer.urdf");

/// The Sawyer chain from `right_arm_base_link` to `tool_tip`.
pub fn sawyer() -> Result<Chain<7>, ChainError> {
    Chain::from_urdf_file(SAWYER_URDF, "right_arm_base_link", "tool_tip")
}

/// `count` joint vectors with elements uniform in `[-scale, scale]`, from a
/// fixed-seed generator (the same numbers on every run).
pub fn random_vectors(count: usize, scale: f64, seed: u64) -> Vec<SVector<f64, 7>> {
    let mut state = seed;
    let mut next = move || {
        // splitmix64
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| SVector::from_fn(|_, _| scale * (2.0 * next() - 1.0)))
        .collect()
}
