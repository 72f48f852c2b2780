//! `ticks WHAT N`: run N calls of one of asmc's hot paths on the bench
//! states, for instruction counts under `valgrind --tool=callgrind` (two N,
//! the difference over the calls: set-up cancels). WHAT: asmc-off,
//! asmc-active, cac, kinematics, hierarchy. Run by `benches/run.sh`.

use std::hint::black_box;

use asmc_benches::{
    bench_admittance, bench_config, random_vectors, sawyer, tick_inputs, tick_problems,
};
use asmc_core::admittance::Admittance;
use asmc_core::asmc::Asmc;
use asmc_core::hierarchy::DEFAULT_TOLERANCE;
use asmc_core::{Hierarchy, RowMask};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let what = args.next().ok_or("usage: ticks WHAT N")?;
    let n: usize = args.next().ok_or("usage: ticks WHAT N")?.parse()?;
    let chain = sawyer()?;
    let config = bench_config();
    match what.as_str() {
        "asmc-off" | "asmc-active" => {
            let set = tick_inputs(if what == "asmc-off" { 2.0 } else { 24.0 });
            let mut ctl = Asmc::new(chain, config)?;
            for i in 0..n {
                black_box(ctl.step(black_box(&set[i % set.len()])).ok());
            }
        }
        "cac" => {
            let set = tick_inputs(2.0);
            let mut ctl = Admittance::new(chain, bench_admittance())?;
            for i in 0..n {
                black_box(ctl.step(black_box(&set[i % set.len()])).ok());
            }
        }
        "kinematics" => {
            let q0 = config.posture.q0;
            let qs = random_vectors(64, 0.5, 1);
            let qds = random_vectors(64, 1.0, 2);
            for i in 0..n {
                black_box(
                    chain
                        .kinematics(black_box(&(q0 + qs[i % 64])), black_box(&qds[i % 64]))
                        .ok(),
                );
            }
        }
        "hierarchy" => {
            let ps = tick_problems(&chain, 64);
            let mut h = Hierarchy::<7>::new(DEFAULT_TOLERANCE)?;
            for i in 0..n {
                let p = &ps[i % ps.len()];
                h.reset();
                let _ = h.add_task(black_box(&p.a1), black_box(&p.b1), p.mask1);
                let _ = h.add_task(black_box(&p.a2), black_box(&p.b2), RowMask::ALL);
                let _ = h.add_identity_task(black_box(&p.b3));
                black_box(h.solution());
            }
        }
        other => return Err(format!("unknown WHAT {other}").into()),
    }
    Ok(())
}
