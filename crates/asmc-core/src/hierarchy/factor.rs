//! One level's block in the free coordinates, factored: the pseudoinverse
//! `B†` applied on demand and the directions the level uses, as Householder
//! reflectors that extend the hierarchy's basis. The one numerical kernel
//! behind [`pseudo_inverse`](super::pseudo_inverse) and
//! [`Hierarchy`](super::Hierarchy).
//!
//! With the basis `Q` of the levels above (see [`super::reflectors`]), the
//! `m` active rows `aᵢ` of a task become the columns `Qᵀ aᵢ`; rows
//! `first..L` of them (`first` = directions already used) are `Bᵀ`, with
//! `B = A Z` the block of eq. (7). The Householder QR `Bᵀ Π = Q' [R; 0]`
//! (`s = min(m, L − first)` steps, `Π` a column pivoting) then gives
//!
//! 1. **full row rank** (`m ≤ L − first`, tried first without pivoting): if
//!    `1/‖R⁻¹‖_F > τ`, every singular value exceeds `τ`
//!    (`σ_min ≥ 1/‖R⁻¹‖₂ ≥ 1/‖R⁻¹‖_F`): `B† = Q'ₘ R⁻ᵀ Πᵀ`, and the level uses
//!    the directions `Q'ₘ` (the first `m` columns);
//! 2. **proven rank `p`** (pivoted): if the trailing block `R₂₂` below row
//!    `p` is at round-off level and `σ_min(R₁₁) > τ`, then
//!    `σ_p > τ ≥ ‖R₂₂‖_F ≥ σ_{p+1}` (interlacing); dropping `R₂₂`, which is
//!    what the SVD truncation does to round-off, `Πᵀ B = L Q'ₚᵀ` with
//!    `L = [R₁₁ R₁₂]ᵀ` of full column rank, whose QR `L = Z [T; 0]` (a
//!    complete orthogonal decomposition) gives `B† = Q'ₚ T⁻¹ Zₚᵀ Πᵀ`;
//! 3. otherwise a one-sided (Hestenes) Jacobi SVD of `X = Rᵀ` (`m × s`)
//!    gives the singular values to high relative accuracy; those `≤ τ` are
//!    dropped exactly as a textbook SVD pseudoinverse drops them, and a QR
//!    of the kept right singular vectors gives the reflectors of the
//!    directions used.
//!
//! In every case the level's null space is the rest of the free
//! coordinates, so nothing but reflectors is ever stored. Everything lives
//! in one [`Factor`] value on the caller's stack; nothing allocates and
//! every loop is bounded.

use super::reflectors::{Reflectors, axpy, dot, householder, reflect};

/// Jacobi sweeps at most (small matrices converge in 5–10).
const MAX_SWEEPS: usize = 60;

/// How the block was factored (for tests).
#[cfg(test)]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Path {
    /// Nothing to factor (`m = 0`, no free direction, or rank 0).
    Empty,
    /// Step 1 (or step 2 with `p = m`): a triangular solve.
    Triangular,
    /// Step 2 with `p < m`: complete orthogonal decomposition.
    Cod,
    /// Step 3: Jacobi SVD.
    Svd,
}

/// What each path needs for `B† t`.
enum Solver<const M: usize, const N: usize> {
    Empty,
    /// `p = m`: `u = R⁻ᵀ Πᵀ t`; `inv[c]` is column `c` of `R⁻¹`.
    Triangular {
        inv: [[f64; N]; N],
    },
    /// `u = T⁻¹ (Zᵀ Πᵀ t)[..p]`; `t_inv[c]` is column `c` of `T⁻¹`.
    Cod {
        z: Reflectors<M, N>,
        t_inv: [[f64; N]; N],
    },
    /// `y = Q'ₛ X† Πᵀ t`; `pinv[r]` is column `r` of `X†` (`s × m`);
    /// `basis`: reflectors of the kept right singular vectors.
    Svd {
        pinv: [[f64; N]; M],
        basis: Reflectors<N, N>,
    },
}

/// The factored block of one level. `M` bounds the task's rows, `N` is the
/// length of the coordinate vectors (the number of joints).
pub(crate) struct Factor<const M: usize, const N: usize> {
    first: usize,
    m: usize,
    rank: usize,
    sigma_min: f64,
    /// Reflectors of the QR of `Bᵀ`, acting from coordinate `first` on.
    qr: Reflectors<N, N>,
    /// Column `j` of `Bᵀ Π` is column `perm[j]` of `Bᵀ`.
    perm: [usize; M],
    solver: Solver<M, N>,
}

/// `R(i, c)` (`i ≤ c`) of a QR done in place on the columns `w`.
#[inline(always)]
fn r_at<const M: usize, const N: usize>(
    w: &[[f64; N]; M],
    first: usize,
) -> impl Fn(usize, usize) -> f64 + '_ {
    move |i, c| w[c][first + i]
}

impl<const M: usize, const N: usize> Factor<M, N> {
    /// Factor `Bᵀ`: rows `first..N` of the first `m` columns of `w`.
    pub(crate) fn new(w: &[[f64; N]; M], m: usize, first: usize, tol: f64) -> Self {
        let m = m.min(M);
        let first = first.min(N);
        let free = N - first;
        let mut f = Self {
            first,
            m,
            rank: 0,
            sigma_min: 0.0,
            qr: Reflectors::new(),
            perm: core::array::from_fn(|j| j),
            solver: Solver::Empty,
        };
        if m == 0 || free == 0 {
            return f;
        }
        // Full row rank is the rule for a wide block (level 1 of a healthy
        // tick): try without pivoting first. A tall block (more rows than
        // free directions) always loses rank, which needs the pivoting.
        let tries: &[bool] = if m <= free { &[false, true] } else { &[true] };
        for &pivot in tries {
            let mut wq = *w;
            f.qr.clear();
            f.perm = core::array::from_fn(|j| j);
            let p = f.factor_qr(&mut wq, pivot, tol);
            if p == 0 {
                return f; // every singular value ≤ ‖Bᵀ‖_F ≤ τ: rank 0
            }
            let r = r_at(&wq, first);
            let mut inv = [[0.0; N]; N];
            if let Some(bound) = upper_inverse(p, tol, &r, &mut inv) {
                if p == m {
                    (f.rank, f.sigma_min) = (p, bound);
                    f.solver = Solver::Triangular { inv };
                    return f;
                }
                if let Some((z, t_inv)) = complete_orthogonal::<M, N>(&r, m, p) {
                    (f.rank, f.sigma_min) = (p, bound);
                    f.solver = Solver::Cod { z, t_inv };
                    return f;
                }
            }
            if pivot {
                // Step 3, on the rows of R above the negligible block.
                f.svd(&r, p, tol);
            }
        }
        f
    }

    /// Householder QR of `Bᵀ` in place (`R` in the upper part of `w`'s
    /// columns, reflectors into `self.qr`); returns the number of steps.
    /// With `pivot`, each step takes the remaining column of largest norm
    /// (Businger–Golub) and the QR stops as soon as the remaining block
    /// `R₂₂` is at round-off level, `‖R₂₂‖_F ≤ min(100 ε ‖Bᵀ‖_F, τ)`: the
    /// revealed rank `p`, with `σ_{p+1} ≤ ‖R₂₂‖_F ≤ τ`.
    fn factor_qr(&mut self, w: &mut [[f64; N]; M], pivot: bool, tol: f64) -> usize {
        let (m, first) = (self.m, self.first);
        let s = m.min(N - first);
        let mut negligible = 0.0;
        for step in 0..s {
            let j = first + step;
            if pivot {
                let mut norms = [0.0f64; M];
                for (n, x) in norms.iter_mut().zip(w.iter()).take(m).skip(step) {
                    for (i, xi) in x.iter().enumerate() {
                        if i >= j {
                            *n += xi * xi;
                        }
                    }
                }
                let rest: f64 = norms[step..m].iter().sum();
                if step == 0 {
                    negligible = (100.0 * f64::EPSILON * libm::sqrt(rest)).min(tol);
                }
                if libm::sqrt(rest) <= negligible {
                    return step;
                }
                let mut best = step;
                for c in step + 1..m {
                    if norms[c] > norms[best] {
                        best = c;
                    }
                }
                if best != step {
                    w.swap(step, best);
                    self.perm.swap(step, best);
                }
            }
            let (v, beta, alpha) = householder(&w[step], j);
            w[step][j] = alpha;
            for col in w.iter_mut().take(m).skip(step + 1) {
                reflect(&v, beta, col);
            }
            self.qr.push(&v, beta);
        }
        s
    }

    /// Step 3: SVD of `X = Rᵀ` (`m × s`), singular values `≤ tol` dropped.
    fn svd(&mut self, r: impl Fn(usize, usize) -> f64, s: usize, tol: f64) {
        let (m, first) = (self.m, self.first);
        // Column c of X is row c of R.
        let mut x = [[0.0f64; M]; N];
        for (c, col) in x.iter_mut().enumerate().take(s) {
            for (i, xi) in col.iter_mut().enumerate().take(m).skip(c) {
                *xi = r(c, i);
            }
        }
        let (x, v) = jacobi_svd(x, s);
        let mut pinv = [[0.0f64; N]; M];
        let mut basis = Reflectors::<N, N>::new();
        let (mut rank, mut sigma_min) = (0, f64::INFINITY);
        for c in 0..s {
            let sigma = libm::sqrt(dot(&x[c], &x[c]));
            if sigma <= tol {
                continue;
            }
            // X = Σ x_c v_cᵀ  ⇒  X† = Σ v_c x_cᵀ / σ_c².
            for (r, col) in pinv.iter_mut().enumerate().take(m) {
                axpy(x[c][r] / (sigma * sigma), &v[c], col);
            }
            // The right singular vector in the free coordinates, Q'ₛ v_c,
            // and the reflector that takes it into the basis (a QR of the
            // kept vectors, which are orthonormal).
            let mut e = [0.0f64; N];
            e[first..first + s].copy_from_slice(&v[c][..s]);
            self.qr.apply_q(&mut e);
            basis.apply_qt(&mut e);
            let (h, beta, _) = householder(&e, first + rank);
            basis.push(&h, beta);
            rank += 1;
            sigma_min = sigma_min.min(sigma);
        }
        self.rank = rank;
        self.sigma_min = if rank == 0 { 0.0 } else { sigma_min };
        self.solver = Solver::Svd { pinv, basis };
    }

    /// How the block was factored.
    #[cfg(test)]
    pub(crate) fn path(&self) -> Path {
        match self.solver {
            Solver::Empty => Path::Empty,
            Solver::Triangular { .. } => Path::Triangular,
            Solver::Cod { .. } => Path::Cod,
            Solver::Svd { .. } => Path::Svd,
        }
    }

    /// `rank(B)`.
    pub(crate) fn rank(&self) -> usize {
        self.rank
    }

    /// Smallest singular value kept (exact on the SVD path, a lower bound
    /// otherwise); 0 at rank 0.
    pub(crate) fn sigma_min(&self) -> f64 {
        self.sigma_min
    }

    /// `B† t` in the coordinates of the basis above (zero before `first`).
    pub(crate) fn solve(&self, t: &[f64; M]) -> [f64; N] {
        let (m, p, first) = (self.m, self.rank, self.first);
        let mut y = [0.0f64; N];
        match &self.solver {
            Solver::Empty => {}
            Solver::Triangular { inv } => {
                let mut tp = [0.0f64; N];
                for (c, tc) in tp.iter_mut().enumerate().take(m) {
                    *tc = t[self.perm[c]];
                }
                // u = R⁻ᵀ Πᵀ t: entry i is column i of R⁻¹ dotted with Πᵀ t.
                for i in 0..p {
                    y[first + i] = dot(&inv[i], &tp);
                }
                self.qr.apply_q_first(p, &mut y);
            }
            Solver::Cod { z, t_inv } => {
                let mut h = [0.0f64; M];
                for (c, hc) in h.iter_mut().enumerate().take(m) {
                    *hc = t[self.perm[c]];
                }
                z.apply_qt(&mut h);
                let mut u = [0.0f64; N];
                for (c, col) in t_inv.iter().enumerate().take(p) {
                    axpy(h[c], col, &mut u);
                }
                y[first..first + p].copy_from_slice(&u[..p]);
                self.qr.apply_q_first(p, &mut y);
            }
            Solver::Svd { pinv, .. } => {
                let mut c = [0.0f64; N];
                for (r, col) in pinv.iter().enumerate().take(m) {
                    axpy(t[self.perm[r]], col, &mut c);
                }
                let s = self.qr.len();
                y[first..first + s].copy_from_slice(&c[..s]);
                self.qr.apply_q(&mut y);
            }
        }
        y
    }

    /// Append the reflectors of the directions this level uses (`rank` of
    /// them) to `basis`.
    pub(crate) fn extend_basis(&self, basis: &mut Reflectors<N, N>) {
        match &self.solver {
            Solver::Empty => {}
            Solver::Triangular { .. } | Solver::Cod { .. } => basis.extend(&self.qr, self.rank),
            Solver::Svd { basis: b, .. } => basis.extend(b, self.rank),
        }
    }
}

/// The QR `L = Z [T; 0]` of `L = [R₁₁ R₁₂]ᵀ` (`m × p`, rows of `R` from the
/// accessor) and `T⁻¹`, if `T` is invertible.
fn complete_orthogonal<const M: usize, const N: usize>(
    r: impl Fn(usize, usize) -> f64,
    m: usize,
    p: usize,
) -> Option<(Reflectors<M, N>, [[f64; N]; N])> {
    // Column i of L is row i of R.
    let mut l = [[0.0f64; M]; N];
    for (i, col) in l.iter_mut().enumerate().take(p) {
        for (c, lc) in col.iter_mut().enumerate().take(m).skip(i) {
            *lc = r(i, c);
        }
    }
    let mut z = Reflectors::<M, N>::new();
    for i in 0..p {
        let (v, beta, alpha) = householder(&l[i], i);
        l[i][i] = alpha;
        for col in l.iter_mut().take(p).skip(i + 1) {
            reflect(&v, beta, col);
        }
        z.push(&v, beta);
    }
    let mut t_inv = [[0.0f64; N]; N];
    upper_inverse(p, 0.0, |i, c| l[c][i], &mut t_inv)?;
    Some((z, t_inv))
}

/// `inv ← U⁻¹` (`inv[c]` = column `c`) for the upper triangle
/// `U[i][c] = u(i, c)` (`i ≤ c < k`), and `1/‖U⁻¹‖_F`, if that bound proves
/// every singular value exceeds `tol`. `inv` must be zero.
#[allow(clippy::needless_range_loop)] // triangular index arithmetic
fn upper_inverse<const K: usize>(
    k: usize,
    tol: f64,
    u: impl Fn(usize, usize) -> f64,
    inv: &mut [[f64; K]; K],
) -> Option<f64> {
    let k = k.min(K);
    // σ_min ≤ min |U_ii| for a triangle: a small diagonal proves rank loss.
    if (0..k).any(|i| libm::fabs(u(i, i)) <= tol || u(i, i).is_nan()) {
        return None;
    }
    let mut f2 = 0.0;
    for j in 0..k {
        let d = 1.0 / u(j, j);
        inv[j][j] = d;
        f2 += d * d;
        for i in (0..j).rev() {
            let mut s = 0.0;
            for l in i + 1..=j {
                s += u(i, l) * inv[j][l];
            }
            let x = -s / u(i, i);
            inv[j][i] = x;
            f2 += x * x;
        }
    }
    let bound = 1.0 / libm::sqrt(f2);
    (bound > tol && bound.is_finite()).then_some(bound)
}

/// One-sided Jacobi SVD of the first `k` columns `x` (rows beyond the
/// matrix zero): returns `W` and `V` with `X V = W`, `V` orthogonal (`k × k`,
/// `v[c]` = column `c`), the columns of `W` mutually orthogonal, so that
/// `X = Σ_c w_c v_cᵀ` and `σ_c = ‖w_c‖`.
fn jacobi_svd<const M: usize, const N: usize>(
    mut w: [[f64; M]; N],
    k: usize,
) -> ([[f64; M]; N], [[f64; N]; N]) {
    let mut v = [[0.0f64; N]; N];
    for (i, col) in v.iter_mut().enumerate().take(k) {
        col[i] = 1.0;
    }
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..k {
            for q in p + 1..k {
                let (a, b, g) = (dot(&w[p], &w[p]), dot(&w[q], &w[q]), dot(&w[p], &w[q]));
                if g == 0.0 || libm::fabs(g) <= f64::EPSILON * libm::sqrt(a) * libm::sqrt(b) {
                    continue;
                }
                rotated = true;
                // The rotation that zeroes (WᵀW)_pq: t = tan θ, the root of
                // t² + 2ζt − 1 = 0 of smaller magnitude (|t| ≤ 1).
                let zeta = (b - a) / (2.0 * g);
                let t = if libm::fabs(zeta) > 1e150 {
                    0.5 / zeta
                } else {
                    let t = 1.0 / (libm::fabs(zeta) + libm::sqrt(1.0 + zeta * zeta));
                    if zeta < 0.0 { -t } else { t }
                };
                let c = 1.0 / libm::sqrt(1.0 + t * t);
                let s = c * t;
                rotate(&mut w, p, q, c, s);
                rotate(&mut v, p, q, c, s);
            }
        }
        if !rotated {
            break;
        }
    }
    (w, v)
}

/// Columns `p < q` ← `(c x_p − s x_q, s x_p + c x_q)`.
fn rotate<const L: usize, const K: usize>(
    x: &mut [[f64; L]; K],
    p: usize,
    q: usize,
    c: f64,
    s: f64,
) {
    let (left, right) = x.split_at_mut(q);
    for (a, b) in left[p].iter_mut().zip(right[0].iter_mut()) {
        let (u, v) = (*a, *b);
        *a = c * u - s * v;
        *b = s * u + c * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Matrix6x4, Vector4};

    /// U diag(σ) Vᵀ with fixed orthogonal U (6 × 4) and V (4 × 4).
    fn with_singular_values(s: [f64; 4]) -> Matrix6x4<f64> {
        let g = Matrix6x4::from_fn(|i, j| libm::sin((i * 7 + j * 3 + 1) as f64));
        let u = g.qr().q();
        let h = Matrix4::from_fn(|i, j| libm::cos((i * 5 + j * 11 + 2) as f64));
        let v = h.qr().q();
        u * Matrix4::from_diagonal(&Vector4::from(s)) * v.transpose()
    }

    /// The factor of `b` (`R × C`) in the free coordinates `first..C + first`
    /// of an `L`-vector: `Bᵀ`'s columns are the rows of `b`, shifted.
    fn factor_of<const R: usize, const C: usize, const L: usize>(
        b: &nalgebra::SMatrix<f64, R, C>,
        first: usize,
    ) -> Factor<R, L> {
        let w: [[f64; L]; R] = core::array::from_fn(|i| {
            let mut col = [0.0; L];
            for j in 0..C {
                col[first + j] = b[(i, j)];
            }
            col
        });
        Factor::new(&w, R, first, 1e-9)
    }

    /// `y`'s free part as a `C`-vector.
    fn free_part<const L: usize>(y: &[f64; L], first: usize) -> nalgebra::DVector<f64> {
        assert!(
            y[..first].iter().all(|&v| v == 0.0),
            "nonzero before `first`"
        );
        nalgebra::DVector::from_column_slice(&y[first..])
    }

    #[test]
    fn each_path_is_taken_where_it_should_be() {
        for (s, path, rank) in [
            ([3.0, 2.0, 1.0, 0.5], Path::Cod, 4), // tall, full column rank
            ([3.0, 2.0, 1.0, 0.0], Path::Cod, 3), // exactly rank 3
            // σ₄ = 1e-11: below the tolerance but far above round-off, so
            // only the SVD can drop it exactly.
            ([3.0, 2.0, 1.0, 1e-11], Path::Svd, 3),
            ([0.0; 4], Path::Empty, 0),
        ] {
            let f = factor_of::<6, 4, 6>(&with_singular_values(s), 2);
            assert_eq!((f.path(), f.rank()), (path, rank), "tall {s:?}");
        }
        for (s, path, rank) in [
            ([3.0, 2.0, 1.0, 0.5], Path::Triangular, 4),
            ([3.0, 2.0, 1.0, 0.0], Path::Cod, 3),
            ([3.0, 2.0, 1.0, 1e-11], Path::Svd, 3),
        ] {
            let f = factor_of::<4, 6, 7>(&with_singular_values(s).transpose(), 1);
            assert_eq!((f.path(), f.rank()), (path, rank), "wide {s:?}");
        }
    }

    /// `B† t` and the directions used against the truncated SVD, on every
    /// path, tall and wide, in shifted free coordinates.
    #[test]
    fn every_path_solves_the_least_squares_problem() {
        let tol = 1e-9;
        for s in [
            [3.0, 2.0, 1.0, 0.5],
            [3.0, 2.0, 1.0, 0.0],
            [3.0, 2.0, 1.0, 1e-11],
            [3.0, 2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0, 0.0],
        ] {
            let b = with_singular_values(s);
            let svd = b.svd(true, true);
            let mut expect = nalgebra::Matrix4x6::zeros();
            for i in 0..4 {
                if svd.singular_values[i] > tol {
                    expect += svd.v_t.unwrap().row(i).transpose()
                        * svd.u.unwrap().column(i).transpose()
                        / svd.singular_values[i];
                }
            }
            // Tall: B (6 × 4) in coordinates 3..7 of a 7-vector.
            let f = factor_of::<6, 4, 7>(&b, 3);
            let t = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0].map(f64::sqrt);
            let y = free_part(&f.solve(&t), 3);
            let t = nalgebra::Vector6::from_column_slice(&t);
            assert!((&y - expect * t).norm() < 1e-9, "{s:?}: {:?}", f.path());
            check_basis(&f, 3, |z| (b * z).norm());

            // Wide: Bᵀ (4 × 6) in coordinates 1..7; its pseudoinverse is (B†)ᵀ.
            let w = b.transpose();
            let f = factor_of::<4, 6, 7>(&w, 1);
            let t = [1.0, -2.0, 0.5, 3.0];
            let y = free_part(&f.solve(&t), 1);
            let t = Vector4::from(t);
            assert!(
                (&y - expect.transpose() * t).norm() < 1e-9,
                "wide {s:?}: {:?}",
                f.path()
            );
            check_basis(&f, 1, |z| (w * z).norm());
        }
    }

    /// The reflectors of the directions used: the rest of the free
    /// coordinates is an orthonormal basis of `null(B)`, and nothing moves
    /// outside the free coordinates.
    fn check_basis<const M: usize, const L: usize>(
        f: &Factor<M, L>,
        first: usize,
        b_times: impl Fn(&nalgebra::DMatrix<f64>) -> f64,
    ) {
        let mut basis = Reflectors::<L, L>::new();
        f.extend_basis(&mut basis);
        assert_eq!(basis.len(), f.rank());
        for c in 0..first {
            let col = basis.column(c);
            assert!(
                col.iter()
                    .enumerate()
                    .all(|(i, &v)| v == if i == c { 1.0 } else { 0.0 })
            );
        }
        let n = L - first - f.rank();
        let z = nalgebra::DMatrix::from_fn(L - first, n, |i, c| {
            basis.column(first + f.rank() + c)[first + i]
        });
        assert!(b_times(&z) < 1e-9, "B Z ≠ 0 on {:?}", f.path());
        assert!((z.transpose() * &z - nalgebra::DMatrix::identity(n, n)).norm() < 1e-12);
    }
}
