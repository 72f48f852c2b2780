//! The plain, obviously-correct implementation of eqs. (7)–(8), kept as the
//! test oracle for [`Hierarchy`](super::Hierarchy) (`std` only; allocates).
//!
//! Dynamic matrices, a full singular-value pseudoinverse per level
//! ([`pinv`]) and the literal recursions; inactive rows are zeroed, as in
//! eq. (14). Its numerics differ from the fast solver's on purpose (a
//! symmetric eigen-solver here, QR and one-sided Jacobi there).

use std::vec::Vec;

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// One task `A q̈ = b`, with the rows that take part.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// `A`, `m × n`.
    pub a: DMatrix<f64>,
    /// `b`, length `m`.
    pub b: DVector<f64>,
    /// Active rows (`m` entries); inactive rows count as zero rows.
    pub active: Vec<bool>,
}

/// A pseudoinverse from [`pinv`].
#[derive(Debug, Clone, PartialEq)]
pub struct Pinv {
    /// `A†`.
    pub matrix: DMatrix<f64>,
    /// Singular values above the tolerance.
    pub rank: usize,
    /// `σ_max / σ_min` over the singular values kept (1 at rank 0).
    pub condition: f64,
}

/// The oracle's answer, level by level.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// `q̈` after the last level.
    pub qdd: DVector<f64>,
    /// `q̈ᵢ − q̈ᵢ₋₁` for each level.
    pub contributions: Vec<DVector<f64>>,
    /// `rank(Aᵢ Nᵢ₋₁)` for each level.
    pub ranks: Vec<usize>,
    /// Condition number of the part of `Aᵢ Nᵢ₋₁` that was inverted.
    pub conditions: Vec<f64>,
    /// `Aᵢ q̈ − bᵢ` with the final `q̈` (masked rows zero).
    pub residuals: Vec<DVector<f64>>,
    /// `Nᵢ` after each level.
    pub projectors: Vec<DMatrix<f64>>,
}

/// Moore–Penrose pseudoinverse with singular values `≤ tol` dropped, and the
/// rank, from the symmetric eigenproblem of the Jordan–Wielandt matrix
/// `H = [[0, A], [Aᵀ, 0]]` (Golub & Van Loan §8.6): its eigenvalues are
/// `±σᵢ` (and zeros), with eigenvectors `[uᵢ; vᵢ]/√2` for `+σᵢ`, so
/// `A† = Σ_{σᵢ > tol} vᵢ uᵢᵀ / σᵢ = Σ_{λ > tol} 2 y xᵀ / λ` over the
/// eigenpairs `(λ, [x; y])` of `H`. Unlike `σ²` from `AᵀA`, `σ` keeps its
/// absolute accuracy `≈ ε ‖A‖`.
///
/// Not nalgebra's `SVD`: even with a convergence threshold below machine
/// precision it returned factors with `‖A − U S Vᵀ‖` up to `‖A‖` for 8 of
/// 3000 random rank-deficient 6 × 7 matrices (and for their transposes).
/// `None` if the eigen-solver did not converge.
pub fn pinv(a: &DMatrix<f64>, tol: f64) -> Option<Pinv> {
    let (m, n) = a.shape();
    let mut h = DMatrix::zeros(m + n, m + n);
    h.view_mut((0, m), (m, n)).copy_from(a);
    h.view_mut((m, 0), (n, m)).copy_from(&a.transpose());
    let eigen = SymmetricEigen::try_new(h, 1e-17, 100_000)?;
    let mut p = DMatrix::zeros(n, m);
    let mut rank = 0;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (i, &lambda) in eigen.eigenvalues.iter().enumerate() {
        if lambda > tol {
            let e = eigen.eigenvectors.column(i);
            p += e.rows(m, n) * e.rows(0, m).transpose() * (2.0 / lambda);
            rank += 1;
            (lo, hi) = (lo.min(lambda), hi.max(lambda));
        }
    }
    let condition = if rank > 0 { hi / lo } else { 1.0 };
    Some(Pinv {
        matrix: p,
        rank,
        condition,
    })
}

/// Eqs. (7)–(8) for `tasks` (highest priority first) on `n` joints.
pub fn solve(tasks: &[Task], n: usize, tol: f64) -> Option<Solution> {
    solve_with(tasks, n, |_| tol)
}

/// [`solve`] with a relative tolerance as well, as NumPy's
/// `pinv(A N, rcond)`: each level drops the singular values of `Aᵢ Nᵢ₋₁`
/// at or below `max(tol, rcond · σ_max(Aᵢ Nᵢ₋₁))`.
pub fn solve_relative(tasks: &[Task], n: usize, tol: f64, rcond: f64) -> Option<Solution> {
    solve_with(tasks, n, |an| {
        let sigma_max = an.singular_values().iter().copied().fold(0.0, f64::max);
        tol.max(rcond * sigma_max)
    })
}

fn solve_with(tasks: &[Task], n: usize, tol: impl Fn(&DMatrix<f64>) -> f64) -> Option<Solution> {
    let mut qdd = DVector::zeros(n);
    let mut proj = DMatrix::identity(n, n);
    let mut out = Solution {
        qdd: qdd.clone(),
        contributions: Vec::new(),
        ranks: Vec::new(),
        conditions: Vec::new(),
        residuals: Vec::new(),
        projectors: Vec::new(),
    };
    let masked: Vec<(DMatrix<f64>, DVector<f64>)> = tasks.iter().map(zero_inactive).collect();
    for (a, b) in &masked {
        let an = a * &proj;
        let p = pinv(&an, tol(&an))?;
        let step = &p.matrix * (b - a * &qdd); // (7)
        qdd += &step;
        proj = &proj * (DMatrix::identity(n, n) - &p.matrix * &an); // (8)
        out.contributions.push(step);
        out.ranks.push(p.rank);
        out.conditions.push(p.condition);
        out.projectors.push(proj.clone());
    }
    out.residuals = masked.iter().map(|(a, b)| a * &qdd - b).collect();
    out.qdd = qdd;
    Some(out)
}

fn zero_inactive(task: &Task) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = task.a.clone();
    let mut b = task.b.clone();
    for (i, &on) in task.active.iter().enumerate() {
        if !on {
            a.row_mut(i).fill(0.0);
            b[i] = 0.0;
        }
    }
    (a, b)
}
