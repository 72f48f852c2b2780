//! `worst N`: N ASMC ticks of the Sawyer, each timed on its own, and the
//! distribution: p50, p99, p99.99 and the maximum (ns), as one JSON line.
//! `benches/run.sh` runs it while the other core is busy. The clock is
//! `Instant` (the vDSO's clock_gettime: no system call), read twice a tick.

use std::hint::black_box;
use std::time::Instant;

use asmc_benches::{all_run, bench_config, sawyer, tick_inputs};
use asmc_core::asmc::Asmc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args().nth(1).ok_or("usage: worst N")?.parse()?;
    let mut ctl = Asmc::new(sawyer()?, bench_config())?;
    let set = [tick_inputs(2.0), tick_inputs(24.0)].concat();
    if !all_run(&set, |x| ctl.step(x).map(drop)) {
        return Err("a refused tick".into());
    }
    let mut ns = vec![0u32; n];
    for (i, slot) in ns.iter_mut().enumerate() {
        let input = &set[i % set.len()];
        let start = Instant::now();
        black_box(ctl.step(black_box(input)).ok());
        *slot = u32::try_from(start.elapsed().as_nanos()).unwrap_or(u32::MAX);
    }
    ns.sort_unstable();
    let at = |q: f64| ns[((n as f64 - 1.0) * q).round() as usize];
    println!(
        "{{\"worst\": \"ASMC tick\", \"ticks\": {n}, \"p50_ns\": {}, \"p99_ns\": {}, \"p9999_ns\": {}, \"max_ns\": {}}}",
        at(0.5),
        at(0.99),
        at(0.9999),
        ns[n - 1]
    );
    Ok(())
}
