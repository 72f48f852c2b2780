//! Task-priority resolution, eqs. (6)–(8), and the Moore–Penrose
//! pseudoinverse it rests on.
//!
//! Tasks `Aᵢ q̈ = bᵢ`, level 1 first, are resolved by
//!
//! ```text
//! q̈ᵢ = q̈ᵢ₋₁ + (Aᵢ Nᵢ₋₁)† (bᵢ − Aᵢ q̈ᵢ₋₁)                      (7)
//! Nᵢ = Nᵢ₋₁ (I − (Aᵢ Nᵢ₋₁)† (Aᵢ Nᵢ₋₁)),   q̈₀ = 0, N₀ = I       (8)
//! ```
//!
//! [`Hierarchy`] computes exactly this, but through an orthonormal basis `Z`
//! of the common null space (`Nᵢ = Z Zᵀ`): each level factors only the
//! small block `B = Aᵢ Z` in the free coordinates, whose factor hands back
//! `B† t` and the rest of `Z` at once (from `Bᵀ` for a wide block such as
//! level 1, from `B` for a tall one such as level 2: six rows on two to four
//! free directions), and level 3 of the paper (`A₃ = I`) needs no
//! factorization at all (`N₂† = N₂`). Its answers are
//! tested against the `reference` module (with the `std` feature), a
//! literal implementation of (7)–(8).
//!
//! **Tolerance.** Singular values `≤ τ` count as zero, with `τ` *absolute*
//! (in the units of the task matrices), never relative to the largest
//! singular value: `N₂` may be pure round-off, and a relative tolerance would
//! keep its noise. [`DEFAULT_TOLERANCE`] suits matrices with entries of order
//! 0.01–10, such as the paper's `A₁ = K H Jn` and `A₂ = J`.

mod factor;
#[cfg(feature = "std")]
pub mod reference;
mod reflectors;
mod tall;

use core::fmt;

use nalgebra::{SMatrix, SVector};

use crate::finite::all_finite;

use factor::Factor;
use reflectors::{axpy, dot};
use tall::solve_tall;

/// Levels with at most this many free directions factor their block in
/// vectors of this length instead of `N`.
const SHORT: usize = 4;

/// One level's block, solved in its free coordinates (`L`-vectors); the
/// solvers write an orthonormal basis of `null(B)` beside it, into the
/// first `free − rank` columns of a buffer of the caller's.
struct Solved<const L: usize> {
    /// `rank(B)`.
    rank: usize,
    /// The smallest singular value kept, or a lower bound of it; 0 at rank 0.
    sigma_min: f64,
    /// `B† t`.
    solution: [f64; L],
}

/// Default absolute tolerance on singular values.
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// Why a pseudoinverse or a level of the hierarchy could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HierarchyError {
    /// The tolerance is not a finite number `> 0`.
    InvalidTolerance {
        /// The rejected value.
        tolerance: f64,
    },
    /// The relative tolerance is not a finite number in `[0, 1)`.
    InvalidRelativeTolerance {
        /// The rejected value.
        rcond: f64,
    },
    /// An element of an input is NaN or infinite.
    NonFinite {
        /// Level (1-based) whose input is bad; 0 for [`pseudo_inverse`].
        level: usize,
        /// `"A"` or `"b"`.
        argument: &'static str,
        /// Row of the first bad element.
        row: usize,
    },
    /// The result overflowed (inputs of extreme magnitude).
    Overflow {
        /// Level (1-based); 0 for [`pseudo_inverse`].
        level: usize,
    },
}

impl fmt::Display for HierarchyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidTolerance { tolerance } => {
                write!(f, "tolerance must be finite and > 0, not {tolerance}")
            }
            Self::InvalidRelativeTolerance { rcond } => {
                write!(
                    f,
                    "relative tolerance must be finite and in [0, 1), not {rcond}"
                )
            }
            Self::NonFinite {
                level,
                argument,
                row,
            } => write!(
                f,
                "level {level}: `{argument}` has a NaN or infinite element in row {row}"
            ),
            Self::Overflow { level } => write!(f, "level {level}: the solution overflowed"),
        }
    }
}

impl core::error::Error for HierarchyError {}

/// Which rows of a task take part in a tick; the others count as all-zero
/// rows (`Aᵢ` row and `bᵢ` element zero), as the inactive inequality rows of
/// eq. (14), and are never read (a NaN there is no error). Up to 64 rows.
///
/// ```
/// use asmc_core::hierarchy::RowMask;
/// let mask = RowMask::ALL.with(3, false);
/// assert!(mask.contains(2) && !mask.contains(3));
/// assert_eq!(RowMask::from_bools(&[true, false, true]).count(3), 2);
/// assert_eq!((RowMask::ALL.count(64), RowMask::ALL.count(70)), (64, 64));
/// assert_eq!(RowMask::NONE.count(5), 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowMask(u64);

impl RowMask {
    /// Every row active.
    pub const ALL: Self = Self(u64::MAX);
    /// No row active.
    pub const NONE: Self = Self(0);

    /// Rows `i` with `active[i]` true.
    pub fn from_bools(active: &[bool]) -> Self {
        let mut bits = 0u64;
        for (i, &a) in active.iter().enumerate().take(64) {
            bits |= u64::from(a) << i;
        }
        Self(bits)
    }

    /// This mask with row `row` switched on or off (rows ≥ 64 are ignored).
    #[must_use]
    pub fn with(self, row: usize, active: bool) -> Self {
        if row >= 64 {
            return self;
        }
        let bit = 1u64 << row;
        Self(if active { self.0 | bit } else { self.0 & !bit })
    }

    /// Whether row `row` is active.
    pub fn contains(self, row: usize) -> bool {
        row < 64 && self.0 & (1u64 << row) != 0
    }

    /// Active rows among the first `rows`.
    pub fn count(self, rows: usize) -> usize {
        (self.0 & low_bits(rows)).count_ones() as usize
    }
}

/// A pseudoinverse and the rank it found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PseudoInverse<const R: usize, const C: usize> {
    /// `A†`, `C × R`.
    pub matrix: SMatrix<f64, C, R>,
    /// Number of singular values above the tolerance.
    pub rank: usize,
}

/// Moore–Penrose pseudoinverse of `a` with singular values `≤ tolerance`
/// (absolute) set to zero; any fixed size, meant for up to 7 × 7. No heap
/// allocation; zero, rank-deficient and badly scaled matrices are fine.
///
/// ```
/// use asmc_core::hierarchy::{pseudo_inverse, DEFAULT_TOLERANCE};
/// use nalgebra::Matrix2x3;
/// let a = Matrix2x3::new(1.0, 2.0, 3.0,
///                        2.0, 4.0, 6.0); // rank 1
/// let p = pseudo_inverse(&a, DEFAULT_TOLERANCE).unwrap();
/// assert_eq!(p.rank, 1);
/// assert!((a * p.matrix * a - a).norm() < 1e-12);
/// ```
pub fn pseudo_inverse<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    tolerance: f64,
) -> Result<PseudoInverse<R, C>, HierarchyError> {
    check_tolerance(tolerance)?;
    check_finite(a, 0, "A")?;
    // One level with nothing above it: the columns of Aᵀ are A's rows, and
    // A† = Σᵢ Q eᵢ gᵢᵀ.
    let mut w: [[f64; C]; R] = core::array::from_fn(|i| core::array::from_fn(|j| a[(i, j)]));
    let f = Factor::<R, C>::new(&mut w, R, C, tolerance);
    let columns = f.columns(f.rank());
    let mut matrix = SMatrix::<f64, C, R>::zeros();
    for (column, g) in columns.iter().zip(f.functionals()).take(f.rank()) {
        let column = SVector::<f64, C>::from(*column);
        for (j, &gj) in g.iter().enumerate() {
            matrix.column_mut(j).axpy(gj, &column, 1.0);
        }
    }
    if !matrix.iter().all(|v| v.is_finite()) {
        return Err(HierarchyError::Overflow { level: 0 });
    }
    Ok(PseudoInverse {
        matrix,
        rank: f.rank(),
    })
}

/// What one level of the hierarchy did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level<const M: usize, const N: usize> {
    /// This level's term of (7): `q̈ᵢ − q̈ᵢ₋₁`.
    pub contribution: SVector<f64, N>,
    /// `Aᵢ q̈ᵢ − bᵢ` on the active rows (0 on masked rows). Lower levels act
    /// in the null space of this one, so it is also the final residual.
    pub residual: SVector<f64, M>,
    /// `rank(Aᵢ Nᵢ₋₁)`: directions this level used.
    pub rank: usize,
    /// Smallest singular value of `Aᵢ Nᵢ₋₁` above the tolerance, or a lower
    /// bound of it (exact when the matrix was rank deficient); 0 at rank 0.
    pub sigma_min: f64,
}

/// The task-priority solver of eqs. (6)–(8) for `N` joints, allocation-free.
///
/// Call [`Hierarchy::reset`], then one `add_*` per level from the highest
/// priority down; [`Hierarchy::solution`] is `q̈c`. Tasks may have any
/// number of rows, and rows can be masked out tick by tick.
///
/// ```
/// use asmc_core::hierarchy::{Hierarchy, RowMask, DEFAULT_TOLERANCE};
/// use nalgebra::{SMatrix, SVector};
/// let mut h = Hierarchy::<3>::new(DEFAULT_TOLERANCE).unwrap();
/// // Level 1: q̈₀ + q̈₁ = 1.  Level 2: q̈ = (2, 0, 0), as far as level 1 allows.
/// let a1 = SMatrix::<f64, 1, 3>::new(1.0, 1.0, 0.0);
/// let l1 = h.add_task(&a1, &SVector::from([1.0]), RowMask::ALL).unwrap();
/// let l2 = h.add_identity_task(&SVector::from([2.0, 0.0, 0.0])).unwrap();
/// let q = h.solution();
/// assert!((q[0] + q[1] - 1.0).abs() < 1e-12);  // level 1 holds exactly
/// assert!((q - SVector::from([1.5, -0.5, 0.0])).norm() < 1e-12);
/// assert_eq!((l1.rank, l2.rank), (1, 2));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Hierarchy<const N: usize> {
    tolerance: f64,
    /// `rcond` of [`Hierarchy::with_relative_tolerance`]; 0: off.
    relative: f64,
    qdd: SVector<f64, N>,
    /// Orthonormal basis of the common null space in the first `free`
    /// columns (`z[c]` = column `c`) of `z[current]`, unused while
    /// `identity`; a level writes the next basis into the other buffer,
    /// which it reads from this one, and no copy is made.
    z: [[[f64; N]; N]; 2],
    current: usize,
    /// No level has used a direction yet: the basis is `I`.
    identity: bool,
    free: usize,
    levels: usize,
}

impl<const N: usize> Hierarchy<N> {
    /// A solver with the given absolute tolerance on singular values.
    pub fn new(tolerance: f64) -> Result<Self, HierarchyError> {
        check_tolerance(tolerance)?;
        Ok(Self {
            tolerance,
            relative: 0.0,
            qdd: SVector::zeros(),
            z: [[[0.0; N]; N]; 2],
            current: 0,
            identity: true,
            free: N,
            levels: 0,
        })
    }

    /// The tolerance on singular values.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The same solver with a relative tolerance as well: each level drops
    /// the singular values of `Aᵢ Nᵢ₋₁` at or below
    /// `max(tolerance, rcond · σ_max(Aᵢ Nᵢ₋₁))`, as NumPy's
    /// `pinv(Aᵢ Nᵢ₋₁, rcond)` does (the authors' scripts use
    /// `rcond = 0.01`). `rcond = 0` turns it off. It costs one Jacobi SVD
    /// of each level's block a tick.
    ///
    /// ```
    /// use asmc_core::hierarchy::{Hierarchy, RowMask, DEFAULT_TOLERANCE};
    /// use nalgebra::{SMatrix, SVector};
    /// // σ = 1 and 0.005: kept by the absolute tolerance, dropped at rcond 0.01.
    /// let a = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 0.005);
    /// let b = SVector::from([1.0, 1.0]);
    /// let mut abs = Hierarchy::<2>::new(DEFAULT_TOLERANCE).unwrap();
    /// assert_eq!(abs.add_task(&a, &b, RowMask::ALL).unwrap().rank, 2);
    /// let mut rel = Hierarchy::<2>::new(DEFAULT_TOLERANCE).unwrap().with_relative_tolerance(0.01).unwrap();
    /// assert_eq!(rel.add_task(&a, &b, RowMask::ALL).unwrap().rank, 1);
    /// assert_eq!(rel.solution(), SVector::from([1.0, 0.0]));
    /// ```
    pub fn with_relative_tolerance(mut self, rcond: f64) -> Result<Self, HierarchyError> {
        if !(rcond.is_finite() && (0.0..1.0).contains(&rcond)) {
            return Err(HierarchyError::InvalidRelativeTolerance { rcond });
        }
        self.relative = rcond;
        Ok(self)
    }

    /// The relative tolerance (0: off).
    pub fn relative_tolerance(&self) -> f64 {
        self.relative
    }

    /// A level's tolerance: the absolute one, or `rcond σ_max` of the block
    /// whose first `k` columns are `cols` if that is larger.
    fn level_tolerance<const R: usize, const C: usize>(
        &self,
        cols: &[[f64; R]; C],
        k: usize,
    ) -> f64 {
        if self.relative > 0.0 {
            self.tolerance
                .max(self.relative * factor::sigma_max(cols, k))
        } else {
            self.tolerance
        }
    }

    /// Start a new solve: `q̈₀ = 0`, `N₀ = I`.
    pub fn reset(&mut self) {
        self.qdd = SVector::zeros();
        self.identity = true;
        self.free = N;
        self.levels = 0;
    }

    /// `q̈` after the levels added so far.
    pub fn solution(&self) -> SVector<f64, N> {
        self.qdd
    }

    /// Dimension of the common null space left for lower levels.
    pub fn null_space_dim(&self) -> usize {
        self.free
    }

    /// The projector `Nᵢ` of eq. (8) after the levels added so far.
    pub fn null_space_projector(&self) -> SMatrix<f64, N, N> {
        if self.identity {
            return SMatrix::identity();
        }
        let mut p = SMatrix::<f64, N, N>::zeros();
        for zc in self.basis().iter().take(self.free) {
            let zc = SVector::from(*zc);
            p += zc * zc.transpose();
        }
        p
    }

    /// Add the next level, `A q̈ = b` on the rows in `rows`, by eqs. (7)–(8).
    /// `M ≤ 64` (checked at compile time).
    pub fn add_task<const M: usize>(
        &mut self,
        a: &SMatrix<f64, M, N>,
        b: &SVector<f64, M>,
        rows: RowMask,
    ) -> Result<Level<M, N>, HierarchyError> {
        const { assert!(M <= 64, "a task has at most 64 rows (RowMask)") };
        let level = self.levels + 1;
        // The active rows and the targets bᵢ − aᵢ q̈.
        let qdd: [f64; N] = self.qdd.into();
        let mut active = [[0.0f64; N]; M];
        let mut t = [0.0f64; M];
        let mut m = 0;
        for i in rows_of(rows, M) {
            active[m] = core::array::from_fn(|j| a[(i, j)]);
            t[m] = b[i] - dot(&active[m], &qdd);
            m += 1;
        }
        // q̈ is finite, so tᵢ is finite exactly when row i of A and bᵢ are.
        if !all_finite(&t) {
            return Err(first_non_finite(a, b, rows, level));
        }
        let (contribution, rank, sigma_min) = if m == 0 || self.free == 0 {
            (SVector::zeros(), 0, 0.0)
        } else if self.identity {
            // The first level: Bᵀ = Aᵀ in joint space.
            let tol = self.level_tolerance(&active, m);
            let mut f = Factor::<M, N>::empty();
            if !f.triangular(&mut active, m, N, tol) {
                f.pivoted(&mut active_rows(a, rows), m, N, tol);
            }
            // Null space straight into the next basis.
            let solved = f.solve(&t, N, &mut self.z[1 - self.current]);
            self.commit_first(level, &solved)?
        } else if self.free <= SHORT && SHORT < N {
            // Few free directions (every level below the first, here):
            // work on short vectors.
            self.factor_level::<M, SHORT>(level, &active, &t, m)?
        } else {
            self.factor_level::<M, N>(level, &active, &t, m)?
        };
        self.levels = level;
        let aq = a * self.qdd;
        let mut residual = SVector::<f64, M>::zeros();
        for i in rows_of(rows, M) {
            residual[i] = aq[i] - b[i];
        }
        Ok(Level {
            contribution,
            residual,
            rank,
            sigma_min,
        })
    }

    /// `q̈ += Z (A Z)† (b − A q̈)`, `Z ← Z null(A Z)` for the `m` active
    /// rows below the first level, with the block in `L`-vectors
    /// (`L ≥ free`); returns the contribution, the rank and the smallest
    /// singular value.
    fn factor_level<const M: usize, const L: usize>(
        &mut self,
        level: usize,
        active: &[[f64; N]; M],
        t: &[f64; M],
        m: usize,
    ) -> Result<(SVector<f64, N>, usize, f64), HierarchyError> {
        let free = self.free.min(L);
        let z = self.basis();
        let mut null = [[0.0f64; L]; L];
        let tall = if m >= free {
            // More rows than free directions: factor B = A Z itself, its
            // columns A z_c over all M rows (the inactive ones zero), each
            // formed whole, as the QR reads them in pairs.
            let mut b = [[0.0f64; M]; L];
            for (bc, zc) in b.iter_mut().zip(z).take(free) {
                *bc = core::array::from_fn(|i| dot(zc, &active[i]));
            }
            let tol = self.level_tolerance(&b, free);
            solve_tall(&mut b, m, free, t, tol, &mut null)
        } else {
            None
        };
        let solved = match tall {
            Some(solved) => solved,
            None => {
                // Factor Bᵀ = (A Z)ᵀ, whose columns are Zᵀ aᵢ.
                let project = || {
                    let mut w = [[0.0f64; L]; M];
                    for (wi, ai) in w.iter_mut().zip(active).take(m) {
                        for (wc, zc) in wi.iter_mut().zip(z).take(free) {
                            *wc = dot(zc, ai);
                        }
                    }
                    w
                };
                let tol = self.level_tolerance(&project(), m);
                let mut f = Factor::<M, L>::empty();
                if !f.triangular(&mut project(), m, free, tol) {
                    f.pivoted(&mut project(), m, free, tol);
                }
                f.solve(t, free, &mut null)
            }
        };
        self.commit(level, &solved, &null, free)
    }

    /// The first level's `q̈ = B† t` (joint space itself), with the null
    /// space already written into the spare basis buffer; returns the
    /// contribution, the rank and the smallest singular value.
    fn commit_first(
        &mut self,
        level: usize,
        solved: &Solved<N>,
    ) -> Result<(SVector<f64, N>, usize, f64), HierarchyError> {
        let contribution = SVector::from(solved.solution);
        self.accept(level, contribution)?;
        self.switch_basis(N - solved.rank);
        Ok((contribution, solved.rank, solved.sigma_min))
    }

    /// `q̈ += Z y` for the level's solution `y` in the `free` coordinates,
    /// and `Z ← Z null(A Z)` into the spare buffer; returns the
    /// contribution, the rank and the smallest singular value.
    fn commit<const L: usize>(
        &mut self,
        level: usize,
        solved: &Solved<L>,
        null: &[[f64; L]; L],
        free: usize,
    ) -> Result<(SVector<f64, N>, usize, f64), HierarchyError> {
        let keep = free - solved.rank;
        let [z0, z1] = &mut self.z;
        let (z, next) = if self.current == 0 {
            (z0, z1)
        } else {
            (z1, z0)
        };
        let mut y = [0.0f64; N];
        for (zc, &x) in z.iter().zip(&solved.solution).take(free) {
            axpy(x, zc, &mut y);
        }
        for (zn, n) in next.iter_mut().zip(null).take(keep) {
            *zn = [0.0; N];
            for (zc, &x) in z.iter().zip(n).take(free) {
                axpy(x, zc, zn);
            }
        }
        let contribution = SVector::from(y);
        self.accept(level, contribution)?;
        self.switch_basis(keep);
        Ok((contribution, solved.rank, solved.sigma_min))
    }

    /// Make the spare buffer, with `free` columns, the basis.
    fn switch_basis(&mut self, free: usize) {
        self.current = 1 - self.current;
        self.identity = false;
        self.free = free;
    }

    /// The current basis buffer.
    fn basis(&self) -> &[[f64; N]; N] {
        &self.z[self.current]
    }

    /// Add the next level with `A = I`, `q̈ = b` (the paper's level 3, eq.
    /// (38)): since `Nᵢ₋₁† = Nᵢ₋₁` it is just the projection
    /// `q̈ += Nᵢ₋₁ (b − q̈) = Z Zᵀ (b − q̈)`, and it uses up the whole null
    /// space.
    pub fn add_identity_task(
        &mut self,
        b: &SVector<f64, N>,
    ) -> Result<Level<N, N>, HierarchyError> {
        let level = self.levels + 1;
        check_finite(b, level, "b")?;
        let r = self.free;
        let x: [f64; N] = (b - self.qdd).into();
        let contribution = if self.identity {
            SVector::from(x)
        } else {
            let mut y = [0.0f64; N];
            for zc in self.basis().iter().take(r) {
                axpy(dot(zc, &x), zc, &mut y);
            }
            SVector::from(y)
        };
        self.accept(level, contribution)?;
        self.identity = false;
        self.free = 0;
        self.levels = level;
        Ok(Level {
            contribution,
            residual: self.qdd - b,
            rank: r,
            sigma_min: if r > 0 { 1.0 } else { 0.0 },
        })
    }

    /// `q̈ += contribution`, unless that overflows.
    fn accept(
        &mut self,
        level: usize,
        contribution: SVector<f64, N>,
    ) -> Result<(), HierarchyError> {
        let qdd = self.qdd + contribution;
        if !qdd.iter().all(|v| v.is_finite()) {
            return Err(HierarchyError::Overflow { level });
        }
        self.qdd = qdd;
        Ok(())
    }
}

fn check_tolerance(tolerance: f64) -> Result<(), HierarchyError> {
    if tolerance.is_finite() && tolerance > 0.0 {
        Ok(())
    } else {
        Err(HierarchyError::InvalidTolerance { tolerance })
    }
}

/// The mask of rows `0..count`.
fn low_bits(count: usize) -> u64 {
    if count >= 64 {
        u64::MAX
    } else {
        (1u64 << count) - 1
    }
}

/// Rows `i < count` in the mask, in order.
fn rows_of(rows: RowMask, count: usize) -> impl Iterator<Item = usize> {
    // The set bits, lowest first: no test (and no mispredicted branch) per
    // inactive row.
    let mut bits = rows.0 & low_bits(count);
    core::iter::from_fn(move || {
        (bits != 0).then(|| {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            i
        })
    })
}

/// The rows of `a` in the mask, first to last (as gathered in
/// [`Hierarchy::add_task`]), for a second factorization attempt.
#[cold]
fn active_rows<const M: usize, const N: usize>(
    a: &SMatrix<f64, M, N>,
    rows: RowMask,
) -> [[f64; N]; M] {
    let mut active = [[0.0f64; N]; M];
    for (row, i) in active.iter_mut().zip(rows_of(rows, M)) {
        *row = core::array::from_fn(|j| a[(i, j)]);
    }
    active
}

/// The error for the first active row of `a`, else of `b`, with a
/// non-finite element (inactive rows are never read); with none, finite
/// inputs made `bᵢ − aᵢ q̈` overflow.
fn first_non_finite<const M: usize, const N: usize>(
    a: &SMatrix<f64, M, N>,
    b: &SVector<f64, M>,
    rows: RowMask,
    level: usize,
) -> HierarchyError {
    let bad_a = rows_of(rows, M).find(|&i| a.row(i).iter().any(|v| !v.is_finite()));
    let bad = match bad_a {
        Some(row) => Some(("A", row)),
        None => rows_of(rows, M)
            .find(|&i| !b[i].is_finite())
            .map(|row| ("b", row)),
    };
    match bad {
        Some((argument, row)) => HierarchyError::NonFinite {
            level,
            argument,
            row,
        },
        None => HierarchyError::Overflow { level },
    }
}

fn check_finite<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    level: usize,
    argument: &'static str,
) -> Result<(), HierarchyError> {
    if all_finite(a.as_slice()) {
        return Ok(());
    }
    // Column-major: element k is in row k mod R; report the first bad row.
    let bad = a
        .as_slice()
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_finite());
    match bad.map(|(k, _)| k % R).min() {
        Some(row) => Err(HierarchyError::NonFinite {
            level,
            argument,
            row,
        }),
        None => Ok(()),
    }
}

/// The hierarchy solver of a controller, with its config's `tolerance`
/// and `relative_tolerance`.
pub(crate) fn hierarchy_for<const N: usize>(
    tolerance: f64,
    relative: Option<f64>,
) -> Result<Hierarchy<N>, crate::error::ConfigError> {
    let h = Hierarchy::new(tolerance).map_err(|_| crate::error::ConfigError {
        field: "tolerance",
        expected: "finite and > 0",
        value: tolerance,
    })?;
    match relative {
        None => Ok(h),
        Some(rcond) => h
            .with_relative_tolerance(rcond)
            .map_err(|_| crate::error::ConfigError {
                field: "relative_tolerance",
                expected: "finite and in [0, 1)",
                value: rcond,
            }),
    }
}
