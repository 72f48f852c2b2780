//! The task-priority hierarchy and the pseudoinverse: the fast solver beside
//! the plain oracle of eqs. (7)–(8), in the same run, on Sawyer-sized
//! problems built from the Sawyer's own Jacobians.

#![allow(clippy::expect_used, clippy::unwrap_used, clippy::panic)] // a bench may stop on bad set-up

use asmc_benches::{TickProblem, sawyer, tick_problems};
use asmc_core::hierarchy::reference::{self, Task};
use asmc_core::hierarchy::{DEFAULT_TOLERANCE, Hierarchy, pseudo_inverse};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, SMatrix};
use std::hint::black_box;

fn problems() -> Vec<TickProblem> {
    tick_problems(&sawyer().expect("the Sawyer URDF"), 64)
}

fn pinv(c: &mut Criterion) {
    let ps = problems();
    let a57: Vec<SMatrix<f64, 5, 7>> = ps.iter().map(|p| p.a1).collect();
    let a67: Vec<SMatrix<f64, 6, 7>> = ps.iter().map(|p| p.a2).collect();
    let a77: Vec<SMatrix<f64, 7, 7>> = ps
        .iter()
        .map(|p| {
            let mut m = SMatrix::<f64, 7, 7>::zeros();
            m.fixed_rows_mut::<6>(0).copy_from(&p.a2);
            m.fixed_rows_mut::<1>(6).copy_from(&p.a1.fixed_rows::<1>(0));
            m
        })
        .collect();
    let mut g = c.benchmark_group("pinv");
    macro_rules! pair {
        ($name:literal, $set:expr, $r:literal) => {{
            let set = &$set;
            let mut i = 0usize;
            g.bench_function(concat!($name, "/fast"), |b| {
                b.iter(|| {
                    i = (i + 1) % set.len();
                    black_box(pseudo_inverse(black_box(&set[i]), DEFAULT_TOLERANCE))
                })
            });
            let dynamic: Vec<DMatrix<f64>> = set
                .iter()
                .map(|m| DMatrix::from_column_slice($r, 7, m.as_slice()))
                .collect();
            g.bench_function(concat!($name, "/oracle"), |b| {
                b.iter(|| {
                    i = (i + 1) % dynamic.len();
                    black_box(reference::pinv(black_box(&dynamic[i]), DEFAULT_TOLERANCE))
                })
            });
        }};
    }
    pair!("5x7", a57, 5);
    pair!("6x7", a67, 6);
    pair!("7x7", a77, 7);
    g.finish();
}

fn three_levels(c: &mut Criterion) {
    let ps = problems();
    let mut g = c.benchmark_group("hierarchy_3_levels");
    let mut h = Hierarchy::<7>::new(DEFAULT_TOLERANCE).expect("tolerance");
    let mut i = 0usize;
    // All three levels, and where the time goes: the first level alone, the first two.
    for (name, levels) in [("fast", 3), ("fast_level1_only", 1), ("fast_levels_1_2", 2)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % ps.len();
                let p = &ps[i];
                h.reset();
                let _ = h.add_task(black_box(&p.a1), black_box(&p.b1), p.mask1);
                if levels >= 2 {
                    let _ = h.add_task(black_box(&p.a2), black_box(&p.b2), asmc_core::RowMask::ALL);
                }
                if levels >= 3 {
                    let _ = h.add_identity_task(black_box(&p.b3));
                }
                black_box(h.solution())
            })
        });
    }
    // Level 2 on the rows x, y, γ of J only (z, α, β belong to level 1; the
    // controller may select rows this way, which leaves level 3 one degree
    // of freedom instead of none).
    let xyg: Vec<(SMatrix<f64, 3, 7>, nalgebra::SVector<f64, 3>)> = ps
        .iter()
        .map(|p| {
            let mut a = SMatrix::<f64, 3, 7>::zeros();
            for (row, src) in [0usize, 1, 5].iter().enumerate() {
                a.row_mut(row).copy_from(&p.a2.row(*src));
            }
            (a, p.b2.fixed_rows::<3>(0).into_owned())
        })
        .collect();
    g.bench_function("fast_level2_xy_gamma", |b| {
        b.iter(|| {
            i = (i + 1) % ps.len();
            let p = &ps[i];
            h.reset();
            let _ = h.add_task(black_box(&p.a1), black_box(&p.b1), p.mask1);
            let _ = h.add_task(
                black_box(&xyg[i].0),
                black_box(&xyg[i].1),
                asmc_core::RowMask::ALL,
            );
            let _ = h.add_identity_task(black_box(&p.b3));
            black_box(h.solution())
        })
    });
    let tasks: Vec<Vec<Task>> = ps
        .iter()
        .map(|p| {
            vec![
                Task {
                    a: DMatrix::from_column_slice(5, 7, p.a1.as_slice()),
                    b: DVector::from_column_slice(p.b1.as_slice()),
                    active: (0..5).map(|r| p.mask1.contains(r)).collect(),
                },
                Task {
                    a: DMatrix::from_column_slice(6, 7, p.a2.as_slice()),
                    b: DVector::from_column_slice(p.b2.as_slice()),
                    active: vec![true; 6],
                },
                Task {
                    a: DMatrix::identity(7, 7),
                    b: DVector::from_column_slice(p.b3.as_slice()),
                    active: vec![true; 7],
                },
            ]
        })
        .collect();
    g.bench_function("oracle", |b| {
        b.iter(|| {
            i = (i + 1) % tasks.len();
            black_box(reference::solve(black_box(&tasks[i]), 7, DEFAULT_TOLERANCE))
        })
    });
    g.finish();
}

criterion_group!(benches, pinv, three_levels);
criterion_main!(benches);
