//! One full tick of each controller (kinematics, level 1–3, hierarchy) on
//! realistic Sawyer states, with and without an active inequality.

#![allow(clippy::expect_used, clippy::unwrap_used, clippy::panic)] // a bench may stop on bad set-up

use asmc_benches::{all_run, bench_admittance, bench_config, sawyer, tick_inputs as inputs};
use asmc_core::admittance::Admittance;
use asmc_core::asmc::Asmc;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn ticks(c: &mut Criterion) {
    let mut g = c.benchmark_group("tick");
    for (name, lateral) in [("no_inequality", 2.0), ("inequality_active", 24.0)] {
        let set = inputs(lateral);
        let mut asmc = Asmc::new(sawyer().expect("urdf"), bench_config()).expect("config");
        assert!(all_run(&set, |x| asmc.step(x).map(drop)), "a refused tick");
        let mut i = 0usize;
        g.bench_function(format!("asmc/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % set.len();
                black_box(asmc.step(black_box(&set[i])))
            })
        });
        let mut cac = Admittance::new(sawyer().expect("urdf"), bench_admittance()).expect("config");
        assert!(all_run(&set, |x| cac.step(x).map(drop)), "a refused tick");
        g.bench_function(format!("admittance/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % set.len();
                black_box(cac.step(black_box(&set[i])))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, ticks);
criterion_main!(benches);
