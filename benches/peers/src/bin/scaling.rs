//! How asmc's cost grows: the kinematics, the 3-level hierarchy and a whole
//! ASMC tick on generated serial chains of 6, 7, 9 and 12 revolute joints
//! (axes alternating z and y, 0.1–0.3 m links, a 0.1 m tool), and the tick
//! against the number of active level-1 rows (3: contact only; 4 and 5: one
//! and both lateral rows). One JSON line per measurement (`asmc-peers`'
//! format, `what` naming the size). Run by `benches/run.sh`.

use std::fmt::Write as _;
use std::hint::black_box;

use asmc_benches::{all_run, bench_config, bench_safety, sawyer, tick_inputs};
use asmc_core::asmc::{Asmc, Config, Input, Posture};
use asmc_core::hierarchy::DEFAULT_TOLERANCE;
use asmc_core::{Chain, Hierarchy, RowMask};
use asmc_peers::time;
use nalgebra::{SMatrix, SVector, Vector6};

/// A URDF of `n` revolute joints from `base` to `tool_tip`.
fn urdf(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\"><link name=\"base\"/>");
    let mut parent = String::from("base");
    for i in 0..n {
        let child = format!("l{i}");
        let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
        let length = 0.1 + 0.2 * ((i * 7) % 5) as f64 / 4.0;
        let _ = write!(
            s,
            "<link name=\"{child}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/>\
             <child link=\"{child}\"/><origin xyz=\"0 0 {length}\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"2\"/></joint>"
        );
        parent = child;
    }
    let _ = write!(
        s,
        "<link name=\"tool_tip\"/><joint name=\"tip\" type=\"fixed\"><parent link=\"{parent}\"/>\
         <child link=\"tool_tip\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint></robot>"
    );
    s
}

/// The Sawyer preset's controller settings on `N` joints, home posture `q0`.
fn config<const N: usize>(q0: SVector<f64, N>) -> Config<N> {
    let c = Config::sawyer();
    Config {
        approach: asmc_core::asmc::Approach {
            enabled: false,
            ..c.approach
        },
        safety: bench_safety(),
        ..c.with_posture(Posture {
            kv: c.posture.kv,
            kp: c.posture.kp,
            q0,
        })
    }
}

fn sized<const N: usize>() -> Result<(), Box<dyn std::error::Error>> {
    let chain = Chain::<N>::from_urdf_str(&urdf(N), "base", "tool_tip")?;
    // A bent, non-singular posture, and states around it.
    let q0 = SVector::<f64, N>::from_fn(|i, _| if i % 2 == 0 { 0.3 } else { 0.6 });
    let mut state = 7u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let qs: Vec<SVector<f64, N>> = (0..64)
        .map(|_| q0 + SVector::from_fn(|_, _| 0.4 * next()))
        .collect();
    let qds: Vec<SVector<f64, N>> = (0..64).map(|_| SVector::from_fn(|_, _| next())).collect();
    time(&format!("asmc/kinematics, {N} joints"), 20_000, |i| {
        black_box(
            chain
                .kinematics(black_box(&qs[i % 64]), black_box(&qds[i % 64]))
                .ok(),
        );
    });
    // Hierarchy problems as a tick builds them: level 1 rows of K Jn, level 2 J.
    let problems: Vec<_> = qs
        .iter()
        .filter_map(|q| {
            let k = chain.kinematics(q, &SVector::zeros()).ok()?;
            let mut a1 = SMatrix::<f64, 5, N>::zeros();
            for (row, src) in [2usize, 3, 4, 0, 1].iter().enumerate() {
                a1.row_mut(row)
                    .copy_from(&(k.jacobian_tool.row(*src) * -0.15));
            }
            Some((a1, k.analytic_jacobian().ok()?))
        })
        .collect();
    let b1 = SVector::<f64, 5>::from_fn(|i, _| 0.1 * i as f64);
    let b2 = Vector6::from_fn(|i, _| 0.05 * i as f64);
    let b3 = SVector::<f64, N>::from_fn(|i, _| 0.01 * i as f64);
    let mut h = Hierarchy::<N>::new(DEFAULT_TOLERANCE)?;
    time(&format!("asmc/hierarchy, {N} joints"), 20_000, |i| {
        let (a1, a2) = &problems[i % problems.len()];
        h.reset();
        let _ = h.add_task(
            black_box(a1),
            black_box(&b1),
            RowMask::ALL.with(3, false).with(4, false),
        );
        let _ = h.add_task(black_box(a2), black_box(&b2), RowMask::ALL);
        let _ = h.add_identity_task(black_box(&b3));
        black_box(h.solution());
    });
    let inputs: Vec<Input<N>> = qs
        .iter()
        .zip(&qds)
        .enumerate()
        .filter_map(|(i, (q, qd))| {
            let p = chain.kinematics(q, qd).ok()?.pose_vector();
            // A live sensor: the reading changes from tick to tick.
            let fz = -14.0 + (i % 5) as f64;
            Some(Input::new(
                *q,
                *qd,
                Vector6::new(2.0, 0.6, fz, 0.02, -0.01, 0.0),
                p,
            ))
        })
        .collect();
    let mut ctl = Asmc::new(chain, config(q0))?;
    if !all_run(&inputs, |x| ctl.step(x).map(drop)) {
        return Err(format!("a refused tick on {N} joints").into());
    }
    time(&format!("asmc/ASMC tick, {N} joints"), 20_000, |i| {
        black_box(ctl.step(black_box(&inputs[i % inputs.len()])).ok());
    });
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    sized::<6>()?;
    sized::<7>()?;
    sized::<9>()?;
    sized::<12>()?;
    // The Sawyer's tick against the active level-1 rows.
    for (rows, fx, fy) in [(3, 2.0, 0.6), (4, 24.0, 0.6), (5, 24.0, 24.0)] {
        let set: Vec<Input<7>> = tick_inputs(0.0)
            .into_iter()
            .map(|mut input| {
                input.wrench[0] = fx;
                input.wrench[1] = fy;
                input
            })
            .collect();
        let mut ctl = Asmc::new(sawyer()?, bench_config())?;
        if !all_run(&set, |x| ctl.step(x).map(drop)) {
            return Err("a refused tick".into());
        }
        time(
            &format!("asmc/ASMC tick, {rows} active level-1 rows"),
            20_000,
            |i| {
                black_box(ctl.step(black_box(&set[i % set.len()])).ok());
            },
        );
    }
    Ok(())
}
