//! The fast task-priority solver against the plain oracle of eqs. (7)–(8),
//! on well-conditioned and exactly rank-deficient random problems; the
//! priority property; projector and pseudoinverse identities.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::hierarchy::reference::{self, Task};
use asmc_core::hierarchy::{DEFAULT_TOLERANCE, Hierarchy, HierarchyError, RowMask, pseudo_inverse};
use common::random::Rng;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use proptest::prelude::*;

const N: usize = 7;
const TOL: f64 = DEFAULT_TOLERANCE;

/// A 3-level problem shaped like the paper's: level 1 has 5 rows (3
/// equalities, 2 switchable inequalities), level 2 has 6, level 3 is either
/// `A = I` or a general 3-row task.
#[derive(Debug, Clone)]
struct Problem {
    a1: SMatrix<f64, 5, N>,
    b1: SVector<f64, 5>,
    mask1: [bool; 5],
    a2: SMatrix<f64, 6, N>,
    b2: SVector<f64, 6>,
    mask2: [bool; 6],
    a3: Option<SMatrix<f64, 3, N>>,
    b3: SVector<f64, N>,
}

/// Problem families: 0 well-conditioned; 1 rank(A1) < active rows; 2 zero
/// rows in A1; 3 A2·N1 of rank 0–4; 4 all of it with badly scaled rows;
/// 5 the Sawyer's own Jacobians at a random posture.
fn problem(seed: u64, family: u8) -> Problem {
    let mut g = Rng::new(seed);
    let mut a1: SMatrix<f64, 5, N> = g.matrix();
    let mut mask1 = [true, true, true, g.bool(), g.bool()];
    let mut a2: SMatrix<f64, 6, N> = g.matrix();
    let mask2 = if g.int(0, 3) == 0 {
        [true, true, g.bool(), true, g.bool(), true]
    } else {
        [true; 6]
    };
    let rank_deficient_a1 = |g: &mut Rng| {
        let k = g.int(0, 4);
        g.matrix_of_rank::<5, N>(k)
    };
    match family {
        0 => {}
        1 => a1 = rank_deficient_a1(&mut g),
        2 => {
            for i in 0..5 {
                if g.int(0, 2) == 0 {
                    a1.row_mut(i).fill(0.0);
                }
            }
        }
        3 | 4 => {
            if g.bool() {
                a1 = rank_deficient_a1(&mut g);
            }
            // A2 = G A1 + (rank-k part): A2 N1 has rank ≤ k.
            let k = g.int(0, 4);
            let g1: SMatrix<f64, 6, 5> = g.matrix();
            let masked_a1 =
                SMatrix::<f64, 5, N>::from_fn(|i, j| if mask1[i] { a1[(i, j)] } else { 0.0 });
            a2 = g1 * masked_a1 + g.matrix_of_rank::<6, N>(k);
            if family == 4 {
                for i in 0..5 {
                    let s = 10f64.powf(g.uniform() * 6.0 - 3.0);
                    a1.row_mut(i).scale_mut(s);
                }
                for i in 0..6 {
                    let s = 10f64.powf(g.uniform() * 4.0 - 2.0);
                    a2.row_mut(i).scale_mut(s);
                }
            }
        }
        _ => {
            let chain = common::sawyer();
            let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
            let q = SVector::<f64, N>::from_fn(|i, _| lo[i] + (hi[i] - lo[i]) * g.uniform());
            let k = chain.kinematics(&q, &SVector::zeros()).unwrap();
            let jn = k.jacobian_tool;
            // Rows z, α, β, x, y of Jn scaled by K = 0.15 (eq. 34), and J.
            for (i, r) in [2usize, 3, 4, 0, 1].iter().enumerate() {
                a1.row_mut(i).copy_from(&(jn.row(*r) * 0.15));
            }
            a2 = k.analytic_jacobian().unwrap_or(k.jacobian_base);
            mask1 = [true, true, true, g.bool(), g.bool()];
        }
    }
    let a3 = g.bool().then(|| g.matrix::<3, N>());
    Problem {
        a1,
        b1: g.vector(),
        mask1,
        a2,
        b2: g.vector(),
        mask2,
        a3,
        b3: g.vector(),
    }
}

struct Fast {
    qdd: SVector<f64, N>,
    contributions: Vec<SVector<f64, N>>,
    ranks: Vec<usize>,
    residuals: Vec<DVector<f64>>,
    projectors: Vec<SMatrix<f64, N, N>>,
}

fn fast(p: &Problem) -> Fast {
    fast_with(p, 0.0)
}

/// [`fast`] with a relative tolerance `rcond` (0: off).
fn fast_with(p: &Problem, rcond: f64) -> Fast {
    let mut h = Hierarchy::<N>::new(TOL)
        .unwrap()
        .with_relative_tolerance(rcond)
        .unwrap();
    let mut out = Fast {
        qdd: SVector::zeros(),
        contributions: vec![],
        ranks: vec![],
        residuals: vec![],
        projectors: vec![],
    };
    let l1 = h
        .add_task(&p.a1, &p.b1, RowMask::from_bools(&p.mask1))
        .unwrap();
    out.projectors.push(h.null_space_projector());
    let l2 = h
        .add_task(&p.a2, &p.b2, RowMask::from_bools(&p.mask2))
        .unwrap();
    out.projectors.push(h.null_space_projector());
    let (c3, r3, res3) = match &p.a3 {
        None => {
            let l = h.add_identity_task(&p.b3).unwrap();
            (
                l.contribution,
                l.rank,
                DVector::from_column_slice(l.residual.as_slice()),
            )
        }
        Some(a3) => {
            let b3 = SVector::<f64, 3>::from_column_slice(&p.b3.as_slice()[..3]);
            let l = h.add_task(a3, &b3, RowMask::ALL).unwrap();
            (
                l.contribution,
                l.rank,
                DVector::from_column_slice(l.residual.as_slice()),
            )
        }
    };
    out.projectors.push(h.null_space_projector());
    out.contributions = vec![l1.contribution, l2.contribution, c3];
    out.ranks = vec![l1.rank, l2.rank, r3];
    out.residuals = vec![
        DVector::from_column_slice(l1.residual.as_slice()),
        DVector::from_column_slice(l2.residual.as_slice()),
        res3,
    ];
    out.qdd = h.solution();
    out
}

fn dyn_task<const M: usize>(a: &SMatrix<f64, M, N>, b: &[f64], active: &[bool]) -> Task {
    Task {
        a: DMatrix::from_column_slice(M, N, a.as_slice()),
        b: DVector::from_column_slice(&b[..M]),
        active: active.to_vec(),
    }
}

fn oracle(p: &Problem, rcond: f64) -> reference::Solution {
    let mut tasks = vec![
        dyn_task(&p.a1, p.b1.as_slice(), &p.mask1),
        dyn_task(&p.a2, p.b2.as_slice(), &p.mask2),
    ];
    tasks.push(match &p.a3 {
        None => dyn_task(
            &SMatrix::<f64, N, N>::identity(),
            p.b3.as_slice(),
            &[true; N],
        ),
        Some(a3) => dyn_task(a3, p.b3.as_slice(), &[true; 3]),
    });
    reference::solve_relative(&tasks, N, TOL, rcond).expect("oracle SVD converged")
}

fn close(fast: &[f64], oracle: &[f64], scale: f64) -> bool {
    let d: f64 = fast
        .iter()
        .zip(oracle)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    d <= 1e-9 * scale
}

/// Largest condition number of a well-posed comparison. Beyond it the
/// least-squares solutions are themselves sensitive to round-off in `Nᵢ`
/// (`δq̈/q̈ ≈ κ² ε`, 1e-8 seen at κ = 4e4 between two correct solvers), so the
/// 1e-9 agreement is not meaningful; such problems are still held to the
/// priority and projector properties below.
const MAX_CONDITION: f64 = 1e3;

/// Compares with the oracle; `false` if the problem is too ill-conditioned
/// for a 1e-9 comparison.
fn check_against_oracle(p: &Problem) -> bool {
    check_against_oracle_with(p, 0.0)
}

/// [`check_against_oracle`] with a relative tolerance on both sides.
fn check_against_oracle_with(p: &Problem, rcond: f64) -> bool {
    let f = fast_with(p, rcond);
    let o = oracle(p, rcond);
    if o.conditions.iter().any(|&c| c > MAX_CONDITION) {
        return false;
    }
    let a_norms = [
        p.a1.norm(),
        p.a2.norm(),
        p.a3.map_or(7f64.sqrt(), |a| a.norm()),
    ];
    let scale = o.qdd.norm().max(1.0);
    assert_eq!(f.ranks, o.ranks, "ranks differ for {p:?}");
    assert!(
        close(f.qdd.as_slice(), o.qdd.as_slice(), scale),
        "q̈: fast {:?} vs oracle {:?}",
        f.qdd.as_slice(),
        o.qdd.as_slice()
    );
    for (i, a_norm) in a_norms.iter().enumerate() {
        assert!(
            close(
                f.contributions[i].as_slice(),
                o.contributions[i].as_slice(),
                scale
            ),
            "level {} contribution",
            i + 1
        );
        // δr = A δq̈: the residual is held to what the q̈ bound implies.
        // The fast solver reports each level's residual as that level left
        // it, the oracle with the final q̈. They agree while the levels'
        // dropped singular values are round-off (lower levels cannot move a
        // higher one's residual). A relative tolerance drops real ones, and
        // lower levels then move along those directions, by up to
        // rcond · σ_max times their step. That is what the truncation means,
        // so only the final q̈ is compared then (above).
        let res_scale = scale * (1.0 + a_norm);
        assert!(
            rcond > 0.0
                || close(
                    f.residuals[i].as_slice(),
                    o.residuals[i].as_slice(),
                    res_scale
                ),
            "level {} residual: {:?} vs {:?}",
            i + 1,
            f.residuals[i].as_slice(),
            o.residuals[i].as_slice()
        );
        let op = &o.projectors[i];
        assert!(
            close(f.projectors[i].as_slice(), op.as_slice(), 1.0),
            "N{} differs",
            i + 1
        );
    }
    true
}

/// The families compared with the oracle. Family 4 (rows scaled over six
/// decades) is left out: there the literal recursion (8) itself accumulates
/// round-off `≈ ε κ` in `Nᵢ`, whose noise singular values then exceed the
/// absolute tolerance and change the oracle's ranks (seen: `N₂` of rank 4
/// where the exact null space has dimension 3). The fast solver works with
/// orthonormal bases and is held to the priority and projector properties
/// on that family instead (below).
const ORACLE_FAMILIES: [u8; 5] = [0, 1, 2, 3, 5];

proptest! {
    #![proptest_config(ProptestConfig { max_global_rejects: 1_000, ..common::proptest_config(2_500) })]

    /// 5000 random problems compared in two halves that run side by side
    /// (the harness's threads; the second half's problems come from other
    /// seeds), about 1000 per family (ill-conditioned draws are replaced by
    /// new ones; there are about 1 in 100). `PROPTEST_RNG_SEED` draws
    /// others (tests/common).
    #[test]
    fn fast_matches_oracle(seed in any::<u64>()) {
        let compared = check_against_oracle(&problem(seed, ORACLE_FAMILIES[(seed % 5) as usize]));
        prop_assume!(compared, "ill-conditioned");
    }

    /// The second 2500 (see above).
    #[test]
    fn fast_matches_oracle_on_other_seeds(seed in any::<u64>()) {
        let seed = seed ^ SECOND_HALF;
        let compared = check_against_oracle(&problem(seed, ORACLE_FAMILIES[(seed % 5) as usize]));
        prop_assume!(compared, "ill-conditioned");
    }
}

/// The relative tolerance the comparison below uses: large enough to drop
/// singular values in many of the problems (tested), as `rcond = 0.01`
/// does near a singular posture.
const RCOND: f64 = 0.05;

proptest! {
    #![proptest_config(ProptestConfig { max_global_rejects: 1_000, ..common::proptest_config(1_000) })]

    /// With a relative tolerance (NumPy's `pinv(A N, rcond)` at each level,
    /// in the oracle): the same solution, ranks and projectors.
    #[test]
    fn fast_matches_oracle_with_a_relative_tolerance(seed in any::<u64>()) {
        let compared = check_against_oracle_with(&problem(seed, ORACLE_FAMILIES[(seed % 5) as usize]), RCOND);
        prop_assume!(compared, "ill-conditioned");
    }
}

/// The relative tolerance acts: it lowers a level's rank in a good share of
/// the problems compared above (else that comparison tests nothing new).
#[test]
fn a_relative_tolerance_drops_directions_the_absolute_one_keeps() {
    let lowered = (0..500u64)
        .filter(|&seed| {
            let p = problem(seed, ORACLE_FAMILIES[(seed % 5) as usize]);
            fast_with(&p, RCOND).ranks != fast(&p).ranks
        })
        .count();
    println!("{lowered} of 500 problems lose rank at rcond = {RCOND}");
    assert!(lowered >= 50, "only {lowered} of 500");
    assert_eq!(
        Hierarchy::<N>::new(TOL)
            .unwrap()
            .with_relative_tolerance(1.0)
            .unwrap_err(),
        HierarchyError::InvalidRelativeTolerance { rcond: 1.0 }
    );
    assert!(
        Hierarchy::<N>::new(TOL)
            .unwrap()
            .with_relative_tolerance(f64::NAN)
            .is_err()
    );
}

/// What the second half's seeds are XORed with (the golden ratio's bits).
const SECOND_HALF: u64 = 0x9e37_79b9_7f4a_7c15;

/// How many draws the condition bound turns away (it must stay a small
/// minority, or the comparison above would test little).
#[test]
fn few_problems_are_too_ill_conditioned_to_compare() {
    let rejected = (0..1000u64)
        .filter(|&seed| !check_against_oracle(&problem(seed, ORACLE_FAMILIES[(seed % 5) as usize])))
        .count();
    println!("{rejected} of 1000 problems have a condition number above {MAX_CONDITION}");
    assert!(rejected < 50, "{rejected} of 1000 rejected");
}

proptest! {
    #![proptest_config(common::proptest_config(500))]

    /// Changing level 2 or 3 never changes level 1's residual; changing level
    /// 3 never changes level 2's.
    #[test]
    fn lower_levels_never_disturb_higher_ones(seed in any::<u64>(), family in 0u8..6) {
        let p = problem(seed, family);
        let base = fast(&p);
        let mut g = Rng::new(seed ^ 0xdead_beef);
        let mut other2 = p.clone();
        other2.a2 = g.matrix();
        other2.b2 = g.vector();
        let mut other3 = p.clone();
        other3.b3 = g.vector() * 10.0;
        other3.a3 = g.bool().then(|| g.matrix());
        let scale = 1.0 + p.b1.norm() + p.b2.norm();
        for (name, q) in [("level 2", fast(&other2)), ("level 3", fast(&other3))] {
            let d1 = (&q.residuals[0] - &base.residuals[0]).norm();
            prop_assert!(d1 < 1e-11 * scale * (1.0 + q.qdd.norm()), "{name} changed level 1's residual by {d1:e}");
        }
        let q = fast(&other3);
        let d2 = (&q.residuals[1] - &base.residuals[1]).norm();
        prop_assert!(d2 < 1e-11 * scale * (1.0 + q.qdd.norm()), "level 3 changed level 2's residual by {d2:e}");
    }

    /// `Nᵢ` is an orthogonal projector (`N = Nᵀ = N²`) onto the common null
    /// space: `Aⱼ Nᵢ ≈ 0` for `j ≤ i`.
    #[test]
    fn projectors_are_orthogonal_projectors_onto_the_null_space(seed in any::<u64>(), family in 0u8..6) {
        let p = problem(seed, family);
        let f = fast(&p);
        let masked = |a: &DMatrix<f64>, mask: &[bool]| {
            let mut a = a.clone();
            for (i, &on) in mask.iter().enumerate() {
                if !on { a.row_mut(i).fill(0.0); }
            }
            a
        };
        let a1 = masked(&DMatrix::from_column_slice(5, N, p.a1.as_slice()), &p.mask1);
        let a2 = masked(&DMatrix::from_column_slice(6, N, p.a2.as_slice()), &p.mask2);
        for (i, n) in f.projectors.iter().enumerate() {
            prop_assert!((n - n.transpose()).norm() < 1e-12, "N{} not symmetric", i + 1);
            prop_assert!((n * n - n).norm() < 1e-12, "N{} not idempotent", i + 1);
            let nd = DMatrix::from_column_slice(N, N, n.as_slice());
            // A N ≈ 0 relative to A's size, for the levels at or above i.
            prop_assert!((&a1 * &nd).norm() < 1e-10 * (1.0 + a1.norm()), "A1 N{} ≠ 0", i + 1);
            if i >= 1 {
                prop_assert!((&a2 * &nd).norm() < 1e-10 * (1.0 + a2.norm()), "A2 N{} ≠ 0", i + 1);
            }
        }
    }
}

fn penrose<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) {
    let p = pseudo_inverse(a, TOL).unwrap();
    let x = p.matrix;
    let s = 1.0 + a.norm() * x.norm();
    assert!(
        (a * x * a - a).norm() < 1e-10 * s * a.norm().max(1.0),
        "A A† A ≠ A"
    );
    assert!(
        (x * a * x - x).norm() < 1e-10 * s * x.norm().max(1.0),
        "A† A A† ≠ A†"
    );
    assert!(
        ((a * x).transpose() - a * x).norm() < 1e-10 * s,
        "A A† not symmetric"
    );
    assert!(
        ((x * a).transpose() - x * a).norm() < 1e-10 * s,
        "A† A not symmetric"
    );
    let o = reference::pinv(&DMatrix::from_column_slice(R, C, a.as_slice()), TOL).unwrap();
    assert_eq!(p.rank, o.rank);
    // A† itself is sensitive to round-off in proportion to κ.
    let d = (DMatrix::from_column_slice(C, R, x.as_slice()) - &o.matrix).norm();
    let bound = 1e-9 * o.condition.max(1.0) * o.matrix.norm().max(1.0);
    assert!(
        d <= bound,
        "pinv differs from the oracle's by {d:e} (κ = {})",
        o.condition
    );
}

proptest! {
    #![proptest_config(common::proptest_config(1000))]

    /// The four Penrose conditions, and agreement with the oracle's SVD
    /// pseudoinverse, for every shape the controllers use, full and
    /// deficient rank.
    #[test]
    fn pseudo_inverse_satisfies_the_penrose_conditions(seed in any::<u64>()) {
        let mut g = Rng::new(seed);
        let full = g.bool();
        let k = g.int(0, 7);
        macro_rules! check { ($r:literal, $c:literal) => {{
            let a: SMatrix<f64, $r, $c> = if full { g.matrix() } else { g.matrix_of_rank(k) };
            penrose(&a);
        }}}
        check!(5, 7); check!(6, 7); check!(7, 7); check!(3, 7); check!(7, 3); check!(2, 2); check!(1, 7);
    }
}

#[test]
fn pseudo_inverse_of_zero_and_badly_scaled_matrices() {
    let z = SMatrix::<f64, 6, 7>::zeros();
    let p = pseudo_inverse(&z, TOL).unwrap();
    assert_eq!(p.rank, 0);
    assert_eq!(p.matrix, SMatrix::<f64, 7, 6>::zeros());

    let d = SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(1e6, 1.0, 1e-6));
    let p = pseudo_inverse(&d, TOL).unwrap();
    assert_eq!(p.rank, 3);
    let expect = SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(1e-6, 1.0, 1e6));
    assert!((p.matrix - expect).norm() < 1e-6 * 1e-9 * 1e6);

    // Below the tolerance: dropped, not inverted.
    let d = SMatrix::<f64, 2, 2>::from_diagonal(&nalgebra::Vector2::new(1.0, 1e-12));
    let p = pseudo_inverse(&d, TOL).unwrap();
    assert_eq!(p.rank, 1);
    assert!(
        (p.matrix - SMatrix::<f64, 2, 2>::from_diagonal(&nalgebra::Vector2::new(1.0, 0.0))).norm()
            < 1e-15
    );

    // Tiny but above the (absolute) tolerance: inverted.
    let tiny = SMatrix::<f64, 1, 2>::new(1e-8, 0.0);
    let p = pseudo_inverse(&tiny, TOL).unwrap();
    assert_eq!(p.rank, 1);
    assert!((p.matrix[(0, 0)] - 1e8).abs() < 1e-3);

    // Huge entries stay finite.
    let big = SMatrix::<f64, 2, 3>::new(1e150, 0.0, 1.0, 0.0, 1e150, 1.0);
    let p = pseudo_inverse(&big, TOL).unwrap();
    assert!(p.matrix.iter().all(|v| v.is_finite()));
    assert_eq!(p.rank, 2);
}

#[test]
fn bad_inputs_are_typed_errors() {
    assert_eq!(
        Hierarchy::<7>::new(0.0).unwrap_err(),
        HierarchyError::InvalidTolerance { tolerance: 0.0 }
    );
    assert!(Hierarchy::<7>::new(f64::NAN).is_err());
    assert!(pseudo_inverse(&SMatrix::<f64, 2, 2>::identity(), -1.0).is_err());

    let mut a = SMatrix::<f64, 2, 3>::zeros();
    a[(1, 2)] = f64::NAN;
    assert_eq!(
        pseudo_inverse(&a, TOL).unwrap_err(),
        HierarchyError::NonFinite {
            level: 0,
            argument: "A",
            row: 1
        }
    );
    let mut h = Hierarchy::<3>::new(TOL).unwrap();
    h.add_task(
        &SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0),
        &SVector::from([1.0]),
        RowMask::ALL,
    )
    .unwrap();
    let e = h.add_task(&a, &SVector::zeros(), RowMask::ALL).unwrap_err();
    assert_eq!(
        e,
        HierarchyError::NonFinite {
            level: 2,
            argument: "A",
            row: 1
        }
    );
    assert_eq!(
        e.to_string(),
        "level 2: `A` has a NaN or infinite element in row 1"
    );
    let e = h
        .add_identity_task(&SVector::from([0.0, f64::INFINITY, 0.0]))
        .unwrap_err();
    assert_eq!(
        e,
        HierarchyError::NonFinite {
            level: 2,
            argument: "b",
            row: 1
        }
    );
    // Finite inputs whose target bᵢ − aᵢ q̈ overflows: not a bad input.
    let mut big = Hierarchy::<3>::new(TOL).unwrap();
    big.add_task(
        &SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0),
        &SVector::from([1e300]),
        RowMask::ALL,
    )
    .unwrap();
    assert_eq!(
        big.add_task(
            &SMatrix::<f64, 1, 3>::new(1e300, 0.0, 0.0),
            &SVector::from([0.0]),
            RowMask::ALL
        )
        .unwrap_err(),
        HierarchyError::Overflow { level: 2 }
    );
    // The failed levels changed nothing.
    assert!((h.solution() - SVector::from([1.0, 0.0, 0.0])).norm() < 1e-15);
    assert_eq!(h.null_space_dim(), 2);
}

/// Inactive rows take no part at all: a NaN there is no error and changes
/// nothing, while the same value in an active row is an error naming it.
#[test]
fn inactive_rows_are_never_read() {
    let mut g = Rng::new(5);
    let a: SMatrix<f64, 5, N> = g.matrix();
    let b: SVector<f64, 5> = g.vector();
    let mut bad_a = a;
    bad_a.row_mut(4).fill(f64::NAN);
    let mut bad_b = b;
    bad_b[3] = f64::INFINITY;
    let mask = RowMask::ALL.with(3, false).with(4, false);
    let mut h = Hierarchy::<N>::new(TOL).unwrap();
    let clean = h.add_task(&a, &b, mask).unwrap();
    let q = h.solution();
    h.reset();
    assert_eq!(h.add_task(&bad_a, &bad_b, mask).unwrap(), clean);
    assert_eq!(h.solution(), q);
    for (a, b, argument, row) in [
        (&bad_a, &b, "A", 4),
        (&a, &bad_b, "b", 3),
        (&bad_a, &bad_b, "A", 4),
    ] {
        h.reset();
        assert_eq!(
            h.add_task(a, b, RowMask::ALL).unwrap_err(),
            HierarchyError::NonFinite {
                level: 1,
                argument,
                row
            }
        );
    }
}

#[test]
fn masked_rows_are_zero_rows_and_switch_tick_by_tick() {
    let mut g = Rng::new(3);
    let a: SMatrix<f64, 5, N> = g.matrix();
    let b: SVector<f64, 5> = g.vector();
    let mut h = Hierarchy::<N>::new(TOL).unwrap();
    let mut zeroed = a;
    zeroed.row_mut(4).fill(0.0);
    let mut bz = b;
    bz[4] = 0.0;
    for (mask, a_eff, b_eff) in [
        (RowMask::ALL, a, b),
        (RowMask::ALL.with(4, false), zeroed, bz),
        (RowMask::ALL, a, b),
    ] {
        h.reset();
        let l = h.add_task(&a, &b, mask).unwrap();
        let mut h2 = Hierarchy::<N>::new(TOL).unwrap();
        let l2 = h2.add_task(&a_eff, &b_eff, RowMask::ALL).unwrap();
        assert!((h.solution() - h2.solution()).norm() < 1e-12);
        assert_eq!(l.rank, l2.rank);
        assert_eq!(
            l.residual[4],
            if mask.contains(4) {
                l2.residual[4]
            } else {
                0.0
            }
        );
    }
    // No active rows: nothing happens.
    h.reset();
    let l = h.add_task(&a, &b, RowMask::NONE).unwrap();
    assert_eq!((l.rank, h.null_space_dim()), (0, N));
    assert_eq!(h.solution(), SVector::<f64, N>::zeros());
}

/// A draw that once failed in CI: an infeasible level 2 with a large
/// residual (|r| ≈ 324), where the residual must be compared with what the
/// q̈ agreement implies (δr = A δq̈), not relative to |r| alone.
#[test]
fn a_large_residual_case_from_ci() {
    let seed = 8_444_523_420_562_134_434u64;
    assert!(check_against_oracle(&problem(
        seed,
        ORACLE_FAMILIES[(seed % 5) as usize]
    )));
}
