//! Per-tick kinematics allocates nothing once the chain is built, proven with
//! a counting global allocator.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::counting_alloc::{CountingAlloc, allocations_in};
use nalgebra::SVector;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn pose_and_jacobians_do_not_allocate() {
    let chain = common::sawyer();
    let q = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    let qd = SVector::<f64, 7>::from([0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7]);

    // The counter itself works: a Vec allocates.
    let (n, _) = allocations_in(|| vec![1u8; 16]);
    assert!(n >= 1, "the counting allocator saw no allocation");

    let (n, _) = allocations_in(|| chain.pose(&q));
    assert_eq!(n, 0, "pose allocated");
    let (n, k) = allocations_in(|| chain.kinematics(&q, &qd));
    assert_eq!(n, 0, "kinematics allocated");
    let k = k.unwrap();
    let (n, _) = allocations_in(|| {
        (
            k.analytic_jacobian(),
            k.rpy_map(),
            k.pose_vector(),
            k.pose.rpy(),
        )
    });
    assert_eq!(n, 0, "analytic Jacobian allocated");
    let (n, _) = allocations_in(|| {
        (
            chain.lower_limits(),
            chain.upper_limits(),
            chain.velocity_limits(),
        )
    });
    assert_eq!(n, 0, "limits allocated");
    // Errors are values too: no allocation on bad input.
    let mut bad = q;
    bad[3] = f64::NAN;
    let (n, r) = allocations_in(|| chain.kinematics(&bad, &qd));
    assert_eq!(n, 0, "an error allocated");
    assert!(r.is_err());
}
