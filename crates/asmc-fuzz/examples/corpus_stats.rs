//! What a fuzz corpus of the tick harnesses exercises: the ticks stepped,
//! the share accepted (a command, not a fault) and the most accepted ticks
//! one controller state carried, summed over every file of a directory.
//!
//! ```text
//! cargo run --release -p asmc-fuzz --example corpus_stats -- asmc_ticks .fuzz/corpus/asmc_ticks
//! ```

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (run, dirs): (fn(&[u8]) -> asmc_fuzz::TickStats, _) = match args.split_first() {
        Some((t, dirs)) if t == "asmc_ticks" => (asmc_fuzz::asmc_run, dirs),
        Some((t, dirs)) if t == "admittance_ticks" => (asmc_fuzz::admittance_run, dirs),
        _ => {
            eprintln!("usage: corpus_stats asmc_ticks|admittance_ticks DIR...");
            return ExitCode::from(2);
        }
    };
    let (mut files, mut total) = (0usize, asmc_fuzz::TickStats::default());
    for dir in dirs {
        let entries = match std::fs::read_dir(dir) {
            Ok(e) => e,
            Err(e) => {
                eprintln!("{dir}: {e}");
                return ExitCode::FAILURE;
            }
        };
        for entry in entries.flatten() {
            let Ok(data) = std::fs::read(entry.path()) else {
                continue;
            };
            let s = run(&data);
            files += 1;
            total.ticks += s.ticks;
            total.accepted += s.accepted;
            total.carried = total.carried.max(s.carried);
        }
    }
    let share = if total.ticks > 0 {
        100.0 * total.accepted as f64 / total.ticks as f64
    } else {
        0.0
    };
    println!(
        "{files} inputs: {} ticks, {} accepted ({share:.1} %), state carried over {} accepted ticks at most",
        total.ticks, total.accepted, total.carried
    );
    ExitCode::SUCCESS
}
