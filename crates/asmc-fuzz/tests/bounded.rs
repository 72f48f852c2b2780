//! The fuzz harnesses, bounded, in `cargo test`: every file of the committed
//! seed corpora (`fuzz/corpus/<target>/`, and what fuzzing found and was
//! kept there), then random byte strings (proptest).

#![allow(clippy::panic)]

use std::path::Path;

use proptest::prelude::*;

fn corpus(target: &str, harness: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.map(|e| e.path()).unwrap_or_else(|e| panic!("{e}"));
        harness(&std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())));
        files += 1;
    }
    assert!(files > 0, "{}: an empty seed corpus", dir.display());
}

#[test]
fn the_seed_corpora_pass() {
    corpus("urdf", asmc_fuzz::urdf);
    corpus("asmc_ticks", asmc_fuzz::asmc_ticks);
    corpus("admittance_ticks", asmc_fuzz::admittance_ticks);
    corpus("recording", asmc_fuzz::recording);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn asmc_ticks(data in prop::collection::vec(any::<u8>(), 0..6000)) {
        asmc_fuzz::asmc_ticks(&data);
    }

    #[test]
    fn admittance_ticks(data in prop::collection::vec(any::<u8>(), 0..6000)) {
        asmc_fuzz::admittance_ticks(&data);
    }

    #[test]
    fn recording(data in prop::collection::vec(any::<u8>(), 0..3000)) {
        asmc_fuzz::recording(&data);
    }

    #[test]
    fn urdf_from_random_text(data in prop::collection::vec(any::<u8>(), 0..2000)) {
        asmc_fuzz::urdf(&data);
    }

    #[test]
    fn urdf_with_one_byte_of_the_sawyer_changed(at in 0usize..asmc_fuzz::SAWYER_URDF.len(), byte in any::<u8>()) {
        let mut text = vec![0u8];
        text.extend_from_slice(asmc_fuzz::SAWYER_URDF.as_bytes());
        text[at + 1] = byte;
        asmc_fuzz::urdf(&text);
    }
}

/// The seed corpus of a tick harness, summed: the ticks stepped, accepted,
/// and the most accepted ticks one controller state carried.
fn tick_stats(target: &str, run: fn(&[u8]) -> asmc_fuzz::TickStats) -> asmc_fuzz::TickStats {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut total = asmc_fuzz::TickStats::default();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.map(|e| e.path()).unwrap_or_else(|e| panic!("{e}"));
        let s = run(&std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())));
        eprintln!(
            "{target}/{}: {s:?}",
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        total.ticks += s.ticks;
        total.accepted += s.accepted;
        total.carried = total.carried.max(s.carried);
    }
    total
}

/// The fuzzed ticks reach the control law: at least half of the corpus'
/// ticks are accepted, and some input carries one controller's state
/// through more than 100 accepted ticks (the adaptive gains, the filters,
/// the monitor's sums).
#[test]
fn the_seed_corpora_reach_the_control_law() {
    for (target, run) in [
        (
            "asmc_ticks",
            asmc_fuzz::asmc_run as fn(&[u8]) -> asmc_fuzz::TickStats,
        ),
        ("admittance_ticks", asmc_fuzz::admittance_run),
    ] {
        let s = tick_stats(target, run);
        assert!(
            2 * s.accepted >= s.ticks,
            "{target}: {} of {} ticks accepted",
            s.accepted,
            s.ticks
        );
        assert!(
            s.carried > 100,
            "{target}: state carried over {} accepted ticks at most",
            s.carried
        );
    }
}
