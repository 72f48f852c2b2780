//! Kinematics per tick on the Sawyer: pose only, and everything the
//! controllers need (pose, J₀, Jn, J̇q̇, analytic J).

#![allow(clippy::expect_used, clippy::unwrap_used, clippy::panic)] // a bench may stop on bad set-up

use asmc_benches::{random_vectors, sawyer};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn kinematics(c: &mut Criterion) {
    let chain = sawyer().expect("the Sawyer URDF");
    let qs = random_vectors(256, 2.5, 1);
    let qds = random_vectors(256, 1.0, 2);
    let mut g = c.benchmark_group("kinematics");
    let mut i = 0usize;
    g.bench_function("pose", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            black_box(chain.pose(black_box(&qs[i])))
        })
    });
    g.bench_function("kinematics", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            black_box(chain.kinematics(black_box(&qs[i]), black_box(&qds[i])))
        })
    });
    g.bench_function("kinematics+analytic_jacobian", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let k = chain.kinematics(black_box(&qs[i]), black_box(&qds[i]));
            black_box(k.map(|k| k.analytic_jacobian()))
        })
    });
    g.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
