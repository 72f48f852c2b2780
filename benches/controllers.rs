//! One full tick of each controller (kinematics, level 1–3, hierarchy) on
//! realistic Sawyer states, with and without an active inequality.

#![allow(clippy::expect_used, clippy::unwrap_used, clippy::panic)] // a bench may stop on bad set-up

use asmc_benches::{random_vectors, sawyer};
use asmc_core::admittance::{Admittance, AdmittanceConfig};
use asmc_core::asmc::{Asmc, Config, Input};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector6;
use std::hint::black_box;

fn inputs(lateral: f64) -> Vec<Input<7>> {
    let chain = sawyer().expect("the Sawyer URDF");
    let q0 = Config::sawyer().posture.q0;
    let dq = random_vectors(64, 0.2, 21);
    let qd = random_vectors(64, 0.3, 22);
    (0..64)
        .map(|i| {
            let q = q0 + dq[i];
            let p = chain
                .kinematics(&q, &qd[i])
                .expect("kinematics")
                .pose_vector();
            let w = Vector6::new(
                lateral,
                0.3 * lateral,
                -14.0 + (i % 5) as f64,
                0.02,
                -0.01,
                0.0,
            );
            Input::new(q, qd[i], w, p)
        })
        .collect()
}

fn ticks(c: &mut Criterion) {
    let mut g = c.benchmark_group("tick");
    for (name, lateral) in [("no_inequality", 2.0), ("inequality_active", 24.0)] {
        let set = inputs(lateral);
        let mut config = Config::sawyer();
        config.approach.enabled = false;
        let mut asmc = Asmc::new(sawyer().expect("urdf"), config).expect("config");
        let mut i = 0usize;
        g.bench_function(format!("asmc/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % set.len();
                black_box(asmc.step(black_box(&set[i])))
            })
        });
        let mut cac =
            Admittance::new(sawyer().expect("urdf"), AdmittanceConfig::paper()).expect("config");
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
