//! asmc against its Rust peers on the same Sawyer URDF and the same joint
//! states, in one process, back to back: the `k` crate (openrr) for the
//! pose and tool Jacobian, and the plain eqs. (7)–(8) hierarchy with
//! nalgebra `DMatrix` SVD pseudoinverses (what a straightforward port costs).
//!
//! `asmc-peers OUT_DIR` prints one JSON line per measurement and writes
//! `OUT_DIR/states.txt` and `OUT_DIR/problems.txt` (the same states and
//! hierarchy problems, for the Pinocchio peer) with our answers beside them.
//! Run by `benches/run.sh`.

use std::fmt::Write as _;
use std::hint::black_box;

use asmc_benches::{
    TickProblem, all_run, bench_admittance, bench_config, random_vectors, sawyer, tick_inputs,
    tick_problems,
};
use asmc_core::admittance::Admittance;
use asmc_core::asmc::Asmc;
use asmc_core::hierarchy::{DEFAULT_TOLERANCE, pseudo_inverse};
use asmc_core::{Hierarchy, RowMask};
use asmc_peers::time;
use nalgebra::{DMatrix, DVector, SVector};

/// States and problems per measurement (cycled).
const COUNT: usize = 256;

/// Eqs. (7)–(8), plainly: a full SVD pseudoinverse (nalgebra's) per level,
/// inactive rows zeroed (eq. 14). `None` where the SVD fails.
fn plain_hierarchy(p: &TickProblem) -> Option<DVector<f64>> {
    let mut a1 = DMatrix::from_column_slice(5, 7, p.a1.as_slice());
    let mut b1 = DVector::from_column_slice(p.b1.as_slice());
    for r in 0..5 {
        if !p.mask1.contains(r) {
            a1.row_mut(r).fill(0.0);
            b1[r] = 0.0;
        }
    }
    let tasks = [
        (a1, b1),
        (
            DMatrix::from_column_slice(6, 7, p.a2.as_slice()),
            DVector::from_column_slice(p.b2.as_slice()),
        ),
        (
            DMatrix::identity(7, 7),
            DVector::from_column_slice(p.b3.as_slice()),
        ),
    ];
    let mut qdd = DVector::zeros(7);
    let mut proj = DMatrix::identity(7, 7);
    for (a, b) in &tasks {
        let an = a * &proj;
        let pinv = an.clone().pseudo_inverse(DEFAULT_TOLERANCE).ok()?;
        qdd += &pinv * (b - a * &qdd);
        proj -= &pinv * an;
    }
    Some(qdd)
}

fn ours(h: &mut Hierarchy<7>, p: &TickProblem) -> SVector<f64, 7> {
    h.reset();
    let _ = h.add_task(&p.a1, &p.b1, p.mask1);
    let _ = h.add_task(&p.a2, &p.b2, RowMask::ALL);
    let _ = h.add_identity_task(&p.b3);
    h.solution()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).ok_or("usage: asmc-peers OUT_DIR")?;
    std::fs::create_dir_all(&out)?;
    let chain = sawyer()?;
    let q0 = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    let qs: Vec<_> = random_vectors(COUNT, 0.5, 1)
        .into_iter()
        .map(|d| q0 + d)
        .collect();
    let qds = random_vectors(COUNT, 1.0, 2);

    // Ours: whole ticks (kinematics, levels 1–3, hierarchy), with the
    // inequality rows off and with the x row active.
    for (what, lateral) in [("inequality off", 2.0), ("inequality active", 24.0)] {
        let set = tick_inputs(lateral);
        let mut asmc = Asmc::new(sawyer()?, bench_config())?;
        if !all_run(&set, |x| asmc.step(x).map(drop)) {
            return Err("a refused ASMC tick".into());
        }
        time(&format!("asmc/ASMC tick, {what}"), 20_000, |i| {
            black_box(asmc.step(black_box(&set[i % set.len()])).ok());
        });
        let mut cac = Admittance::new(sawyer()?, bench_admittance())?;
        if !all_run(&set, |x| cac.step(x).map(drop)) {
            return Err("a refused CAC tick".into());
        }
        time(&format!("asmc/CAC tick, {what}"), 20_000, |i| {
            black_box(cac.step(black_box(&set[i % set.len()])).ok());
        });
    }
    time("asmc/pose", 20_000, |i| {
        black_box(chain.pose(black_box(&qs[i % COUNT])).ok());
    });
    time("asmc/pose + J0 + Jn + J̇q̇", 20_000, |i| {
        black_box(
            chain
                .kinematics(black_box(&qs[i % COUNT]), black_box(&qds[i % COUNT]))
                .ok(),
        );
    });

    // k: typical use (checked positions, all transforms, a Jacobian that
    // allocates) and its best use (unchecked positions, end transform only).
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
    let tree = k::Chain::<f64>::from_urdf_file(urdf)?;
    let end = tree.find("tool_tip").ok_or("k: no node tool_tip")?;
    let serial = k::SerialChain::from_end(end);
    let base: Vec<Vec<f64>> = qs.iter().map(|q| q.iter().copied().collect()).collect();
    time("k/pose + J (checked positions)", 5_000, |i| {
        serial.set_joint_positions(black_box(&base[i % COUNT])).ok();
        serial.update_transforms();
        black_box(k::jacobian(&serial));
    });
    time("k/pose + J (best use)", 5_000, |i| {
        serial.set_joint_positions_unchecked(black_box(&base[i % COUNT]));
        black_box(serial.end_transform());
        black_box(k::jacobian(&serial));
    });
    // The same pose as ours? (k's tool frame is the URDF's tool_tip.)
    let mut worst = 0.0f64;
    for (q, qv) in qs.iter().zip(&base) {
        serial.set_joint_positions_unchecked(qv);
        let t = serial.end_transform();
        let p = chain.pose(q)?;
        for r in 0..3 {
            worst = worst.max((t.translation.vector[r] - p.position[r]).abs());
        }
    }
    println!("{{\"check\": \"k pose vs asmc\", \"max_abs_m\": {worst:e}}}");

    // The hierarchy: ours against the plain DMatrix port.
    let problems = tick_problems(&chain, COUNT);
    let mut h = Hierarchy::<7>::new(DEFAULT_TOLERANCE)?;
    time("asmc/hierarchy, 3 levels", 20_000, |i| {
        black_box(ours(&mut h, black_box(&problems[i % problems.len()])));
    });
    time("asmc/pseudoinverse 6 × 7", 20_000, |i| {
        black_box(
            pseudo_inverse(
                black_box(&problems[i % problems.len()].a2),
                DEFAULT_TOLERANCE,
            )
            .ok(),
        );
    });
    let dynamic: Vec<DMatrix<f64>> = problems
        .iter()
        .map(|p| DMatrix::from_column_slice(6, 7, p.a2.as_slice()))
        .collect();
    time("nalgebra DMatrix port/pseudoinverse 6 × 7", 5_000, |i| {
        black_box(
            dynamic[i % dynamic.len()]
                .clone()
                .pseudo_inverse(DEFAULT_TOLERANCE)
                .ok(),
        );
    });
    time("nalgebra DMatrix port/hierarchy, 3 levels", 2_000, |i| {
        black_box(plain_hierarchy(black_box(&problems[i % problems.len()])));
    });
    // Where the two disagree, the plain port is wrong: nalgebra's SVD returns
    // inaccurate factors for some rank-deficient matrices (asmc-core's
    // hierarchy tests, `reference::pinv`), and the solver is checked against
    // an independent oracle there.
    let (mut failed, mut differ, mut worst) = (0usize, 0usize, 0.0f64);
    for p in &problems {
        match plain_hierarchy(p) {
            Some(x) => {
                let d = (x - DVector::from_column_slice(ours(&mut h, p).as_slice())).amax();
                differ += usize::from(d > 1e-6);
                worst = worst.max(d);
            }
            None => failed += 1,
        }
    }
    println!(
        "{{\"check\": \"DMatrix port vs asmc\", \"max_abs\": {worst:e}, \"differ\": {differ}, \"svd_failures\": {failed}, \"problems\": {}}}",
        problems.len()
    );

    // For the Pinocchio peer: states with our tool positions, problems with our q̈.
    let mut s = String::new();
    for q in &qs {
        let p = chain.pose(q)?;
        for v in q.iter().chain(p.position.iter()) {
            write!(s, "{v:.17e} ")?;
        }
        s.push('\n');
    }
    std::fs::write(format!("{out}/states.txt"), s)?;
    let mut s = String::new();
    for p in &problems {
        let x = ours(&mut h, p);
        let rows = |m: &dyn Fn(usize, usize) -> f64, r: usize, s: &mut String| {
            for i in 0..r {
                for j in 0..7 {
                    let _ = write!(s, "{:.17e} ", m(i, j));
                }
            }
        };
        rows(&|i, j| p.a1[(i, j)], 5, &mut s);
        for r in 0..5 {
            write!(s, "{} ", u8::from(p.mask1.contains(r)))?;
        }
        for v in p.b1.iter() {
            write!(s, "{v:.17e} ")?;
        }
        rows(&|i, j| p.a2[(i, j)], 6, &mut s);
        for v in p.b2.iter().chain(p.b3.iter()).chain(x.iter()) {
            write!(s, "{v:.17e} ")?;
        }
        s.push('\n');
    }
    std::fs::write(format!("{out}/problems.txt"), s)?;
    Ok(())
}
