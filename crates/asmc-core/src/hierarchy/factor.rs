//! One level's block in the free coordinates, factored: the directions the
//! level uses, as Householder reflectors, and the row functionals that give
//! `B† t`. The one numerical kernel behind
//! [`pseudo_inverse`](super::pseudo_inverse) and
//! [`Hierarchy`](super::Hierarchy).
//!
//! With an orthonormal basis `Z` of the null space of the levels above, the
//! `m` active rows `aᵢ` of a task become the columns `Zᵀ aᵢ` of `Bᵀ`, with
//! `B = A Z` the block of eq. (7) (`rows` = `dim Z` coordinates). The
//! Householder QR `Bᵀ Π = Q' [R; 0]` (`Π` a column pivoting) then gives
//!
//! 1. **full row rank** (`m ≤ rows`, tried first without pivoting): if
//!    `1/‖R⁻¹‖_F > τ`, every singular value exceeds `τ`
//!    (`σ_min ≥ 1/‖R⁻¹‖₂ ≥ 1/‖R⁻¹‖_F`): `B† = Q'ₘ R⁻ᵀ Πᵀ`;
//! 2. **proven rank `p`** (pivoted, stopped when the remaining block `R₂₂`
//!    is at round-off level): if `σ_min(R₁₁) > τ`, then
//!    `σ_p > τ ≥ ‖R₂₂‖_F ≥ σ_{p+1}` (interlacing); dropping `R₂₂`, which is
//!    what the SVD truncation does to round-off, `Πᵀ B = L Q'ₚᵀ` with
//!    `L = [R₁₁ R₁₂]ᵀ` of full column rank, whose QR `L = Y [T; 0]` (a
//!    complete orthogonal decomposition) gives `B† = Q'ₚ T⁻¹ Yₚᵀ Πᵀ`;
//! 3. otherwise a one-sided (Hestenes) Jacobi SVD of `X = Rᵀ` gives the
//!    singular values to high relative accuracy; those `≤ τ` are dropped
//!    exactly as a textbook SVD pseudoinverse drops them, and a QR of the
//!    kept right singular vectors gives the reflectors of the directions.
//!
//! Every path ends in the same form: reflectors `H₀ ⋯ H_{p−1}` (`p` =
//! rank) whose product `Q` has the directions used in its first `p`
//! columns and the level's null space in the others, and functionals `gᵢ`
//! with `B† t = Σᵢ Q eᵢ (gᵢ · t)`. [`Factor::solve`] then forms
//! `B† t = Q [u; 0]` and the null-space columns of `Q` in one backward pass
//! over the reflectors, with no basis of the directions used (the
//! hierarchy needs none). A tall block (more rows than free directions) is
//! better factored from `B` itself: see the `tall` module.
//! Everything lives in one [`Factor`] value on the caller's stack; nothing
//! allocates and every loop is bounded.

use super::Solved;
use super::reflectors::{Reflectors, axpy, dot, householder, householder_of_tail, reflect, tail};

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

/// The factored block of one level. `M` bounds the task's rows, `N` is the
/// length of the coordinate vectors (the number of joints).
pub(crate) struct Factor<const M: usize, const N: usize> {
    rank: usize,
    sigma_min: f64,
    /// `H₀ ⋯ H_{rank−1}` on the free coordinates.
    basis: Reflectors<N, N>,
    /// `gᵢ` over the task's active rows (in the order given).
    g: [[f64; M]; N],
    #[cfg(test)]
    path: Path,
}

impl<const M: usize, const N: usize> Factor<M, N> {
    /// Factor `Bᵀ`: rows `0..rows` of the first `m` columns of `w` (the
    /// rows beyond must be zero), by the first path that applies. `w` is
    /// overwritten.
    pub(crate) fn new(w: &mut [[f64; N]; M], m: usize, rows: usize, tol: f64) -> Self {
        // Full row rank is the rule for a wide block (level 1 of a healthy
        // tick): try without pivoting first. A tall block (more rows than
        // free directions) always loses rank, which needs the pivoting.
        let mut f = Self::empty();
        let saved = *w;
        if !f.triangular(w, m, rows, tol) {
            *w = saved;
            f.pivoted(w, m, rows, tol);
        }
        f
    }

    /// Step 1 alone, without pivoting: whether it proved full row rank
    /// (`m ≤ rows`). If not, `w` is overwritten and the caller refills it
    /// for [`Factor::pivoted`].
    pub(crate) fn triangular(
        &mut self,
        w: &mut [[f64; N]; M],
        m: usize,
        rows: usize,
        tol: f64,
    ) -> bool {
        let (m, rows) = (m.min(M), rows.min(N));
        if m == 0 || m > rows {
            return false;
        }
        let mut perm: [usize; M] = core::array::from_fn(|j| j);
        self.factor(w, m, rows, false, tol, &mut perm)
    }

    /// Steps 1–3 with column pivoting: any block (what an earlier
    /// [`Factor::triangular`] attempt left is discarded).
    pub(crate) fn pivoted(&mut self, w: &mut [[f64; N]; M], m: usize, rows: usize, tol: f64) {
        let (m, rows) = (m.min(M), rows.min(N));
        self.basis.clear();
        if m > 0 && rows > 0 {
            let mut perm: [usize; M] = core::array::from_fn(|j| j);
            self.factor(w, m, rows, true, tol, &mut perm);
        }
    }

    /// Rank 0, nothing factored yet.
    pub(crate) fn empty() -> Self {
        Self {
            rank: 0,
            sigma_min: 0.0,
            basis: Reflectors::new(),
            g: [[0.0; M]; N],
            #[cfg(test)]
            path: Path::Empty,
        }
    }

    /// Steps 1–2 (and 3 when pivoting): whether the block is factored.
    fn factor(
        &mut self,
        w: &mut [[f64; N]; M],
        m: usize,
        rows: usize,
        pivot: bool,
        tol: f64,
        perm: &mut [usize; M],
    ) -> bool {
        let pivoting = if pivot { Some(&mut *perm) } else { None };
        let p = factor_qr(w, m, rows, tol, Some(&mut self.basis), pivoting, None);
        if p == 0 {
            return true; // every singular value ≤ ‖Bᵀ‖_F ≤ τ: rank 0
        }
        let r = |i: usize, c: usize| w[c][i];
        let mut inv = [[0.0; M]; M]; // p ≤ m ≤ M
        if let Some(bound) = upper_inverse(p, tol, r, &mut inv) {
            if p == m {
                // u = R⁻ᵀ Πᵀ t: entry i is column i of R⁻¹ dotted with Πᵀ t.
                for (gi, col) in self.g.iter_mut().zip(&inv).take(p) {
                    if pivot {
                        for (j, &pj) in perm.iter().enumerate().take(m) {
                            gi[pj] = col[j];
                        }
                    } else {
                        *gi = *col; // Π = I (and zero beyond m)
                    }
                }
                (self.rank, self.sigma_min) = (p, bound);
                #[cfg(test)]
                {
                    self.path = Path::Triangular;
                }
                return true;
            }
            if complete_orthogonal(r, m, p, perm, &mut self.g) {
                (self.rank, self.sigma_min) = (p, bound);
                #[cfg(test)]
                {
                    self.path = Path::Cod;
                }
                return true;
            }
        }
        if pivot {
            // Step 3, on the rows of R above the negligible block.
            let qr = self.basis;
            self.basis.clear();
            self.svd(r, m, p, &qr, perm, tol);
            return true;
        }
        false
    }

    /// Step 3: SVD of `X = Rᵀ` (`m × s`), singular values `≤ tol` dropped.
    fn svd(
        &mut self,
        r: impl Fn(usize, usize) -> f64,
        m: usize,
        s: usize,
        qr: &Reflectors<N, N>,
        perm: &[usize; M],
        tol: f64,
    ) {
        // Column c of X is row c of R.
        let mut x = [[0.0f64; M]; N];
        for (c, col) in x.iter_mut().enumerate().take(s) {
            for (i, xi) in col.iter_mut().enumerate().take(m).skip(c) {
                *xi = r(c, i);
            }
        }
        let (x, v) = jacobi_svd(x, s);
        let (mut rank, mut sigma_min) = (0, f64::INFINITY);
        for c in 0..s {
            let sigma = libm::sqrt(dot(&x[c], &x[c]));
            if sigma <= tol {
                continue;
            }
            // X = Σ x_c v_cᵀ ⇒ B† = Q'ₛ X† Πᵀ = Σ e_c (x_c / σ_c²)ᵀ Πᵀ with
            // e_c = Q'ₛ v_c. The reflector that takes e_c into the basis (a
            // QR of the kept e_c, which are orthonormal) leaves
            // e_c = Q (R_E column), so the functionals follow R_E.
            let mut e = [0.0f64; N];
            e[..s].copy_from_slice(&v[c][..s]);
            qr.apply_q(&mut e);
            self.basis.apply_qt(&mut e);
            let (h, beta, alpha) = householder(&e, rank);
            e[rank] = alpha;
            self.basis.push(&h, beta);
            let mut gc = [0.0f64; M];
            for (j, &pj) in perm.iter().enumerate().take(m) {
                gc[pj] = x[c][j] / (sigma * sigma);
            }
            for (i, gi) in self.g.iter_mut().enumerate().take(rank + 1) {
                axpy(e[i], &gc, gi);
            }
            rank += 1;
            sigma_min = sigma_min.min(sigma);
        }
        self.rank = rank;
        self.sigma_min = if rank == 0 { 0.0 } else { sigma_min };
        #[cfg(test)]
        {
            self.path = if rank == 0 { Path::Empty } else { Path::Svd };
        }
    }

    /// How the block was factored.
    #[cfg(test)]
    pub(crate) fn path(&self) -> Path {
        self.path
    }

    /// `rank(B)`.
    pub(crate) fn rank(&self) -> usize {
        self.rank
    }

    /// Column `c` of `Q` in the free coordinates: a direction used for
    /// `c < rank`, the level's null space beyond.
    #[cfg(test)]
    pub(crate) fn column(&self, c: usize) -> [f64; N] {
        self.basis.column(c)
    }

    /// The first `count` columns of `Q`: the directions used, then the
    /// level's null space.
    pub(crate) fn columns(&self, count: usize) -> [[f64; N]; N] {
        self.basis.columns(count)
    }

    /// The functionals `gᵢ` (the first `rank` count).
    pub(crate) fn functionals(&self) -> &[[f64; M]; N] {
        &self.g
    }

    /// `uᵢ = gᵢ · t` for the `rank` directions: `B† t = Σᵢ uᵢ Q eᵢ`.
    pub(crate) fn weights(&self, t: &[f64; M]) -> [f64; N] {
        core::array::from_fn(|i| {
            if i < self.rank {
                dot(&self.g[i], t)
            } else {
                0.0
            }
        })
    }

    /// `B† t = Q [u; 0]`, and the null space of `B` among the first `free`
    /// coordinates into the first `free − rank` columns of `null`.
    pub(crate) fn solve(&self, t: &[f64; M], free: usize, null: &mut [[f64; N]; N]) -> Solved<N> {
        let mut s = Solved {
            rank: self.rank,
            sigma_min: self.sigma_min,
            solution: self.weights(t),
        };
        self.basis.apply_q_and_null(&mut s.solution, free, null);
        s
    }
}

/// Householder QR of `Bᵀ` (`rows × m`) in place (`R` in the upper part of
/// `w`'s columns, the reflectors into `qr` if given); returns the number of
/// steps. A vector `along` is reflected with the columns (never pivoted)
/// into `Qᵀ x`, at no extra latency. Given `perm`, which receives the
/// column order, each step takes the remaining column of largest norm
/// (Businger–Golub) and the QR stops as soon as the remaining block `R₂₂`
/// is at round-off level, `‖R₂₂‖_F ≤ min(100 ε ‖Bᵀ‖_F, τ)`: the revealed
/// rank `p`, with `σ_{p+1} ≤ ‖R₂₂‖_F ≤ τ`.
pub(super) fn factor_qr<const M: usize, const N: usize>(
    w: &mut [[f64; N]; M],
    m: usize,
    rows: usize,
    tol: f64,
    mut qr: Option<&mut Reflectors<N, N>>,
    mut perm: Option<&mut [usize; M]>,
    mut along: Option<&mut [f64; N]>,
) -> usize {
    let s = m.min(rows);
    let mut negligible = 0.0;
    for j in 0..s {
        if let Some(perm) = perm.as_deref_mut() {
            let mut norms = [0.0f64; M];
            for (n, x) in norms.iter_mut().zip(w.iter()).take(m).skip(j) {
                let rest: [f64; N] = core::array::from_fn(|i| if i >= j { x[i] } else { 0.0 });
                *n = dot(&rest, &rest);
            }
            let rest: f64 = norms[j..m].iter().sum();
            if j == 0 {
                negligible = (100.0 * f64::EPSILON * libm::sqrt(rest)).min(tol);
            }
            if libm::sqrt(rest) <= negligible {
                return j;
            }
            // Branch-free: which column wins is random from tick to tick.
            let mut best = j;
            for c in j + 1..m {
                best = if norms[c] > norms[best] { c } else { best };
            }
            w.swap(j, best);
            perm.swap(j, best);
        }
        // v agrees with column j below row j, so the products of that part
        // with the vectors to reflect need no α: they run beside its square
        // root, and only vⱼ xⱼ waits for it.
        let below = tail(&w[j], j);
        let mut cross = [0.0f64; M];
        for (cr, col) in cross.iter_mut().zip(w.iter()).take(m).skip(j + 1) {
            *cr = dot(&below, col);
        }
        let cross_along = along.as_deref().map_or(0.0, |x| dot(&below, x));
        let (v, beta, alpha) = householder_of_tail(&below, w[j][j], j);
        w[j][j] = alpha;
        for (col, &cr) in w.iter_mut().zip(&cross).take(m).skip(j + 1) {
            axpy(-beta * (cr + v[j] * col[j]), &v, col);
        }
        if let Some(x) = along.as_deref_mut() {
            axpy(-beta * (cross_along + v[j] * x[j]), &v, x);
        }
        if let Some(qr) = qr.as_deref_mut() {
            qr.push(&v, beta);
        }
    }
    s
}

/// The QR `L = Y [T; 0]` of `L = [R₁₁ R₁₂]ᵀ` (`m × p`, rows of `R` from the
/// accessor), and from it the functionals of `B† = Q'ₚ T⁻¹ Yₚᵀ Πᵀ`:
/// `gᵢ = Π Y (row i of T⁻¹)`. False if `T` is not invertible.
fn complete_orthogonal<const M: usize, const N: usize>(
    r: impl Fn(usize, usize) -> f64,
    m: usize,
    p: usize,
    perm: &[usize; M],
    g: &mut [[f64; M]; N],
) -> bool {
    // Column i of L is row i of R.
    let mut l = [[0.0f64; M]; N];
    for (i, col) in l.iter_mut().enumerate().take(p) {
        for (c, lc) in col.iter_mut().enumerate().take(m).skip(i) {
            *lc = r(i, c);
        }
    }
    let mut y = Reflectors::<M, N>::new();
    for i in 0..p {
        let (v, beta, alpha) = householder(&l[i], i);
        l[i][i] = alpha;
        for col in l.iter_mut().take(p).skip(i + 1) {
            reflect(&v, beta, col);
        }
        y.push(&v, beta);
    }
    let mut t_inv = [[0.0f64; N]; N];
    if upper_inverse(p, 0.0, |i, c| l[c][i], &mut t_inv).is_none() {
        return false;
    }
    for (i, gi) in g.iter_mut().enumerate().take(p) {
        let mut row = [0.0f64; M];
        for (c, col) in t_inv.iter().enumerate().take(p) {
            row[c] = col[i];
        }
        y.apply_q(&mut row);
        for (j, &pj) in perm.iter().enumerate().take(m) {
            gi[pj] = row[j];
        }
    }
    true
}

/// `inv ← U⁻¹` (`inv[c]` = column `c`) for the upper triangle
/// `U[i][c] = u(i, c)` (`i ≤ c < k`), and `1/‖U⁻¹‖_F`, if that bound proves
/// every singular value exceeds `tol`. `inv` must be zero.
#[allow(clippy::needless_range_loop)] // triangular index arithmetic
pub(super) fn upper_inverse<const K: usize>(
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
    // The reciprocals of the diagonal first: they are independent, and the
    // back substitutions below then chain multiplications, not divisions.
    let mut d = [0.0f64; K];
    for (i, di) in d.iter_mut().enumerate().take(k) {
        *di = 1.0 / u(i, i);
    }
    let mut f2 = 0.0;
    for j in 0..k {
        inv[j][j] = d[j];
        f2 += d[j] * d[j];
        for i in (0..j).rev() {
            let mut s = 0.0;
            for l in i + 1..=j {
                s += u(i, l) * inv[j][l];
            }
            let x = -s * d[i];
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
/// The largest singular value of the matrix whose first `k` columns are
/// `cols` (each of length `R`), from the same one-sided Jacobi SVD; 0 for
/// `k = 0`. For a relative tolerance ([`Hierarchy::with_relative_tolerance`](super::Hierarchy::with_relative_tolerance)).
pub(crate) fn sigma_max<const R: usize, const C: usize>(cols: &[[f64; R]; C], k: usize) -> f64 {
    let k = k.min(C);
    let (x, _) = jacobi_svd(*cols, k);
    x.iter()
        .take(k)
        .map(|c| libm::sqrt(dot(c, c)))
        .fold(0.0, f64::max)
}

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
pub(crate) mod tests {
    use super::*;
    use nalgebra::{Matrix4, Matrix6x4, Vector4};

    /// U diag(σ) Vᵀ with fixed orthogonal U (6 × 4) and V (4 × 4).
    pub(crate) fn with_singular_values(s: [f64; 4]) -> Matrix6x4<f64> {
        let g = Matrix6x4::from_fn(|i, j| libm::sin((i * 7 + j * 3 + 1) as f64));
        let u = g.qr().q();
        let h = Matrix4::from_fn(|i, j| libm::cos((i * 5 + j * 11 + 2) as f64));
        let v = h.qr().q();
        u * Matrix4::from_diagonal(&Vector4::from(s)) * v.transpose()
    }

    /// The factor of `b` (`R × C`) with `C` free coordinates of an
    /// `L`-vector: `Bᵀ`'s columns are the rows of `b`, zero-padded.
    fn factor_of<const R: usize, const C: usize, const L: usize>(
        b: &nalgebra::SMatrix<f64, R, C>,
    ) -> Factor<R, L> {
        let w: [[f64; L]; R] = core::array::from_fn(|i| {
            let mut col = [0.0; L];
            for j in 0..C {
                col[j] = b[(i, j)];
            }
            col
        });
        Factor::new(&mut { w }, R, C, 1e-9)
    }

    /// `B† t = Σᵢ Q eᵢ (gᵢ · t)`, checked zero beyond the free coordinates.
    fn solve<const R: usize, const L: usize>(
        f: &Factor<R, L>,
        t: &[f64; R],
        free: usize,
    ) -> nalgebra::DVector<f64> {
        let mut y = [0.0; L];
        for i in 0..f.rank() {
            axpy(f.weights(t)[i], &f.column(i), &mut y);
        }
        assert!(
            y[free..].iter().all(|&v| v == 0.0),
            "nonzero beyond the block"
        );
        nalgebra::DVector::from_column_slice(&y[..free])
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
            let f = factor_of::<6, 4, 6>(&with_singular_values(s));
            assert_eq!((f.path(), f.rank()), (path, rank), "tall {s:?}");
        }
        for (s, path, rank) in [
            ([3.0, 2.0, 1.0, 0.5], Path::Triangular, 4),
            ([3.0, 2.0, 1.0, 0.0], Path::Cod, 3),
            ([3.0, 2.0, 1.0, 1e-11], Path::Svd, 3),
        ] {
            let f = factor_of::<4, 6, 7>(&with_singular_values(s).transpose());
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
            // Tall: B (6 × 4) in coordinates 0..4 of a 7-vector.
            let f = factor_of::<6, 4, 7>(&b);
            let t = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0].map(f64::sqrt);
            let y = solve(&f, &t, 4);
            let t = nalgebra::Vector6::from_column_slice(&t);
            assert!((&y - expect * t).norm() < 1e-9, "{s:?}: {:?}", f.path());
            check_basis(&f, 4, |z| (b * z).norm());

            // Wide: Bᵀ (4 × 6) in coordinates 0..6 of a 7-vector; its
            // pseudoinverse is (B†)ᵀ.
            let w = b.transpose();
            let f = factor_of::<4, 6, 7>(&w);
            let t = [1.0, -2.0, 0.5, 3.0];
            let y = solve(&f, &t, 6);
            let t = Vector4::from(t);
            assert!(
                (&y - expect.transpose() * t).norm() < 1e-9,
                "wide {s:?}: {:?}",
                f.path()
            );
            check_basis(&f, 6, |z| (w * z).norm());
        }
    }

    /// Columns `rank..free` of `Q` are an orthonormal basis of `null(B)`,
    /// zero beyond the free coordinates.
    fn check_basis<const M: usize, const L: usize>(
        f: &Factor<M, L>,
        free: usize,
        b_times: impl Fn(&nalgebra::DMatrix<f64>) -> f64,
    ) {
        let n = free - f.rank();
        for c in 0..free {
            assert!(f.column(c)[free..].iter().all(|&v| v == 0.0));
        }
        let z = nalgebra::DMatrix::from_fn(free, n, |i, c| f.column(f.rank() + c)[i]);
        assert!(b_times(&z) < 1e-9, "B Z ≠ 0 on {:?}", f.path());
        assert!((z.transpose() * &z - nalgebra::DMatrix::identity(n, n)).norm() < 1e-12);
    }
}
