//! Pseudoinverse and null space of a small dense block: the one numerical
//! kernel behind [`pseudo_inverse`](super::pseudo_inverse) and
//! [`Hierarchy`](super::Hierarchy).
//!
//! For an `m × r` block `B` with an absolute tolerance `τ` on singular values:
//!
//! - **wide** (`m ≤ r`): QR of `Bᵀ Π = Q [R; 0]` (rows of `B` pivoted only
//!   when the unpivoted triangle fails step 1), so `B = Π X Q₁ᵀ` with
//!   `X = Rᵀ` and `null(B) = Q₁ null(X) ⊕ range(Q₂)`;
//! - **tall** (`m > r`): pivoted QR `B Π = Q [R; 0]`, so `B = Q₁ X Πᵀ` with
//!   `X = R` and `null(B) = Π null(X)`.
//!
//! Then, for the `k × k` triangle `R`:
//!
//! 1. if `1/‖R⁻¹‖_F > τ`, every singular value exceeds `τ`
//!    (`σ_min ≥ 1/‖R⁻¹‖₂ ≥ 1/‖R⁻¹‖_F`): `X† = X⁻¹`, `null(X) = {0}`;
//! 2. if the pivoted `R` proves a rank `p < k` — `σ_p ≥ σ_min(R₁₁) > τ` by
//!    interlacing and `σ_{p+1} ≤ ‖R₂₂‖_F` with `R₂₂` at round-off level — a
//!    second QR `[R₁₁ R₁₂]ᵀ = Z [T; 0]` gives a complete orthogonal
//!    decomposition (tall: `B Π = Q₁ Tᵀ Z₁ᵀ`, `B† = Π Z₁ T⁻ᵀ Q₁ᵀ`,
//!    `null(B) = Π Z₂`; wide: `B = Π Z₁ T Q₁ₚᵀ`, `B† = Q₁ₚ T⁻¹ Z₁ᵀ Πᵀ`,
//!    `null(B) = range(Q[:, p..])`). Dropping a round-off-sized `R₂₂` is
//!    what the SVD truncation does, to round-off;
//! 3. otherwise a one-sided (Hestenes) Jacobi SVD of `X` gives its singular
//!    values to high relative accuracy, and those `≤ τ` are dropped, exactly
//!    as a textbook SVD pseudoinverse drops them.
//!
//! `Q` is never formed: its reflectors are applied to the vectors that need
//! it. Everything lives in one [`Factor`] value on the caller's stack;
//! nothing allocates and every loop is bounded.

use nalgebra::{SMatrix, SVector};

/// Jacobi sweeps at most (small matrices converge in 5–10).
const MAX_SWEEPS: usize = 60;

/// Householder QR of the first `cols` columns (each `rows` long) of a
/// column-major `R × C` matrix, reflectors kept in place: column `j` holds
/// `v_j` in rows `j..rows` and `R`'s strict upper part in rows `0..j`.
#[derive(Clone, Copy)]
struct HouseholderQr<const R: usize, const C: usize> {
    a: SMatrix<f64, R, C>,
    /// `R`'s diagonal.
    diag: [f64; C],
    /// `β_j = 2 / v_jᵀ v_j`, 0 where no reflection was needed.
    beta: [f64; C],
    /// Column `j` of `Q R` is column `perm[j]` of the input.
    perm: [usize; C],
    rows: usize,
    k: usize,
}

impl<const R: usize, const C: usize> HouseholderQr<R, C> {
    /// QR of the first `rows × cols` block of `a`; with `pivot`, each step
    /// takes the remaining column of largest norm (Businger–Golub), so that
    /// a rank deficiency shows as a small trailing block of `R`.
    fn factor(a: SMatrix<f64, R, C>, rows: usize, cols: usize, pivot: bool) -> Self {
        let rows = rows.min(R);
        let cols = cols.min(C);
        let k = cols.min(rows);
        let mut perm = [0usize; C];
        for (j, p) in perm.iter_mut().enumerate() {
            *p = j;
        }
        let mut this = Self {
            a,
            diag: [0.0; C],
            beta: [0.0; C],
            perm,
            rows,
            k,
        };
        let data = this.a.as_mut_slice();
        for j in 0..k {
            if pivot {
                let norm2 = |d: &[f64], c: usize| -> f64 {
                    d[c * R + j..c * R + rows].iter().map(|x| x * x).sum()
                };
                let (mut best, mut best_norm) = (j, norm2(data, j));
                for c in j + 1..cols {
                    let n = norm2(data, c);
                    if n > best_norm {
                        (best, best_norm) = (c, n);
                    }
                }
                if best != j {
                    let (left, right) = data.split_at_mut(best * R);
                    left[j * R..j * R + rows].swap_with_slice(&mut right[..rows]);
                    this.perm.swap(j, best);
                }
            }
            let (left, right) = data.split_at_mut((j + 1) * R);
            let v = &mut left[j * R + j..j * R + rows];
            let below = dot(&v[1..], &v[1..]);
            if below == 0.0 {
                this.diag[j] = v[0];
                v[0] = 0.0;
                continue; // already triangular: H = I
            }
            let norm = libm::sqrt(v[0] * v[0] + below);
            let alpha = if v[0] > 0.0 { -norm } else { norm };
            v[0] -= alpha;
            let b = 2.0 / (v[0] * v[0] + below);
            this.diag[j] = alpha;
            this.beta[j] = b;
            // Columns j+1..cols ← H_j · column.
            for col in right.chunks_exact_mut(R).take(cols - j - 1) {
                let x = &mut col[j..rows];
                let s = b * dot(v, x);
                axpy(-s, v, x);
            }
        }
        this
    }

    /// `x ← Qᵀ x` (first `rows` entries).
    fn apply_qt(&self, x: &mut [f64]) {
        for j in 0..self.k {
            self.reflect(j, x);
        }
    }

    /// `x ← Q x` (first `rows` entries).
    fn apply_q(&self, x: &mut [f64]) {
        for j in (0..self.k).rev() {
            self.reflect(j, x);
        }
    }

    #[inline]
    fn reflect(&self, j: usize, x: &mut [f64]) {
        let b = self.beta[j];
        if b != 0.0 {
            let v = &self.a.as_slice()[j * R + j..j * R + self.rows];
            let x = &mut x[j..self.rows];
            let s = b * dot(v, x);
            axpy(-s, v, x);
        }
    }

    /// `R[i][c]` for `i ≤ c` (`i < k`).
    #[inline]
    fn r(&self, i: usize, c: usize) -> f64 {
        if i == c { self.diag[i] } else { self.a[(i, c)] }
    }

    /// `Πᵀ t`: entry `j` is `t[perm[j]]` (`t` has `C` entries).
    fn permute(&self, t: &SVector<f64, C>) -> SVector<f64, C> {
        SVector::from_fn(|j, _| t[self.perm[j]])
    }

    /// `y ← Π x`: entry `j` of `x` goes to `perm[j]`.
    fn unpermute(&self, x: &[f64], y: &mut [f64]) {
        for (j, &p) in self
            .perm
            .iter()
            .enumerate()
            .take(self.k.max(x.len().min(C)))
        {
            if p < y.len() && j < x.len() {
                y[p] = x[j];
            }
        }
    }

    /// The first `len` entries of `Qᵀ t`, zero-padded.
    fn qt_head<const L: usize>(&self, t: &SVector<f64, R>, len: usize) -> SVector<f64, L> {
        let mut u = *t;
        self.apply_qt(u.as_mut_slice());
        let mut head = SVector::<f64, L>::zeros();
        let len = len.min(L).min(R);
        head.as_mut_slice()[..len].copy_from_slice(&u.as_slice()[..len]);
        head
    }
}

/// How the block was factored (for tests).
#[cfg(test)]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Path {
    /// Nothing to factor (`m = 0` or `r = 0`).
    Empty,
    /// Wide, triangle inverted.
    WideInverse,
    /// Wide, complete orthogonal decomposition.
    WideCod,
    /// Wide, Jacobi SVD of `X = Rᵀ`.
    WideSvd,
    /// Tall, triangle inverted.
    TallInverse,
    /// Tall, complete orthogonal decomposition.
    TallCod,
    /// Tall, Jacobi SVD of `X = R`.
    TallSvd,
}

/// What each path keeps (only the variant in use is initialised).
enum Data<const M: usize, const N: usize> {
    Empty,
    /// QR of `Bᵀ`; `X† = R⁻ᵀ`.
    WideInverse {
        qr: HouseholderQr<N, M>,
        x_pinv: SMatrix<f64, M, M>,
    },
    /// Pivoted QR of `Bᵀ`, second QR `[R₁₁ R₁₂]ᵀ = Z [T; 0]`, `T⁻¹`.
    WideCod {
        qr: HouseholderQr<N, M>,
        cod: HouseholderQr<M, M>,
        t_inv: SMatrix<f64, M, M>,
    },
    /// QR of `Bᵀ`; `X†` and `null(X)` from the SVD of `X = Rᵀ`.
    WideSvd {
        qr: HouseholderQr<N, M>,
        x_pinv: SMatrix<f64, M, M>,
        x_null: SMatrix<f64, M, M>,
        null_dim: usize,
    },
    /// Pivoted QR of `B`; `X† = R⁻¹`.
    TallInverse {
        qr: HouseholderQr<M, N>,
        x_pinv: SMatrix<f64, N, N>,
    },
    /// Pivoted QR of `B`, second QR `[R₁₁ R₁₂]ᵀ = Z [T; 0]`, `T⁻ᵀ`.
    TallCod {
        qr: HouseholderQr<M, N>,
        cod: HouseholderQr<N, N>,
        t_inv_t: SMatrix<f64, N, N>,
    },
    /// Pivoted QR of `B`; `X†` and `null(X)` from the SVD of `X = R`.
    TallSvd {
        qr: HouseholderQr<M, N>,
        x_pinv: SMatrix<f64, N, N>,
        x_null: SMatrix<f64, N, N>,
        null_dim: usize,
    },
}

/// The factored block: `B†` applied on demand, `null(B)` as an explicit
/// basis. `M` bounds the rows `m`, `N` the columns `r`.
pub(crate) struct Factor<const M: usize, const N: usize> {
    m: usize,
    r: usize,
    rank: usize,
    sigma_min: f64,
    data: Data<M, N>,
}

impl<const M: usize, const N: usize> Factor<M, N> {
    /// Factor `B`, given as `Bᵀ`: the first `m` columns of `bt`, `r` rows each.
    pub(crate) fn new(bt: &SMatrix<f64, N, M>, m: usize, r: usize, tol: f64) -> Self {
        let (m, r) = (m.min(M), r.min(N));
        let mut f = Self {
            m,
            r,
            rank: 0,
            sigma_min: 0.0,
            data: Data::Empty,
        };
        if m == 0 || r == 0 {
            return f;
        }
        if m <= r {
            // Full row rank is the rule here (level 1 of a healthy tick):
            // try without pivoting first, pivot only to reveal a rank loss.
            let plain = HouseholderQr::factor(*bt, r, m, false);
            let mut inv = SMatrix::<f64, M, M>::zeros();
            let (qr, full) = match upper_inverse(m, tol, |i, c| plain.r(i, c), &mut inv) {
                Some(bound) => (plain, Some(bound)),
                None => (HouseholderQr::factor(*bt, r, m, true), None),
            };
            if let Some(bound) = full {
                // X = Rᵀ, X† = R⁻ᵀ.
                (f.rank, f.sigma_min) = (m, bound);
                f.data = Data::WideInverse {
                    qr,
                    x_pinv: inv.transpose(),
                };
            } else if let Some((p, bound, cod, t_inv)) = complete_orthogonal::<N, M, M>(&qr, m, tol)
            {
                (f.rank, f.sigma_min) = (p, bound);
                f.data = Data::WideCod { qr, cod, t_inv };
            } else {
                let mut x = SMatrix::<f64, M, M>::zeros();
                for c in 0..m {
                    for i in 0..=c {
                        x[(c, i)] = qr.r(i, c);
                    }
                }
                let mut x_null = SMatrix::zeros();
                let (rank, sigma_min, null_dim) = svd_pinv(&x, m, tol, &mut inv, &mut x_null);
                (f.rank, f.sigma_min) = (rank, sigma_min);
                f.data = Data::WideSvd {
                    qr,
                    x_pinv: inv,
                    x_null,
                    null_dim,
                };
            }
        } else {
            let qr = HouseholderQr::factor(bt.transpose(), m, r, true);
            let mut inv = SMatrix::<f64, N, N>::zeros();
            if let Some(bound) = upper_inverse(r, tol, |i, c| qr.r(i, c), &mut inv) {
                (f.rank, f.sigma_min) = (r, bound);
                f.data = Data::TallInverse { qr, x_pinv: inv };
            } else if let Some((p, bound, cod, t_inv)) = complete_orthogonal::<M, N, N>(&qr, r, tol)
            {
                (f.rank, f.sigma_min) = (p, bound);
                f.data = Data::TallCod {
                    qr,
                    cod,
                    t_inv_t: t_inv.transpose(),
                };
            } else {
                let mut x = SMatrix::<f64, N, N>::zeros();
                for c in 0..r {
                    for i in 0..=c {
                        x[(i, c)] = qr.r(i, c);
                    }
                }
                let mut x_null = SMatrix::zeros();
                let (rank, sigma_min, null_dim) = svd_pinv(&x, r, tol, &mut inv, &mut x_null);
                (f.rank, f.sigma_min) = (rank, sigma_min);
                f.data = Data::TallSvd {
                    qr,
                    x_pinv: inv,
                    x_null,
                    null_dim,
                };
            }
        }
        f
    }

    /// How the block was factored.
    #[cfg(test)]
    pub(crate) fn path(&self) -> Path {
        match self.data {
            Data::Empty => Path::Empty,
            Data::WideInverse { .. } => Path::WideInverse,
            Data::WideCod { .. } => Path::WideCod,
            Data::WideSvd { .. } => Path::WideSvd,
            Data::TallInverse { .. } => Path::TallInverse,
            Data::TallCod { .. } => Path::TallCod,
            Data::TallSvd { .. } => Path::TallSvd,
        }
    }

    /// `rank(B)`.
    pub(crate) fn rank(&self) -> usize {
        self.rank
    }

    /// Smallest singular value kept (exact on the SVD paths, a lower bound
    /// otherwise); 0 at rank 0.
    pub(crate) fn sigma_min(&self) -> f64 {
        self.sigma_min
    }

    /// `B† t` (`t`: `m` entries; result: `r` entries, the rest zero).
    pub(crate) fn solve(&self, t: &SVector<f64, M>) -> SVector<f64, N> {
        let mut y = SVector::<f64, N>::zeros();
        let m = self.m;
        match &self.data {
            Data::Empty => {}
            // B = Π X Q₁ᵀ, B† = Q₁ X† Πᵀ: y = Q [X† Πᵀ t; 0].
            Data::WideInverse { qr, x_pinv } | Data::WideSvd { qr, x_pinv, .. } => {
                let z = x_pinv * qr.permute(t);
                y.as_mut_slice()[..m].copy_from_slice(&z.as_slice()[..m]);
                qr.apply_q(y.as_mut_slice());
            }
            // B = Π Z₁ T Q₁ₚᵀ, B† = Q₁ₚ T⁻¹ Z₁ᵀ Πᵀ: y = Q [T⁻¹ (Zᵀ Πᵀ t)[..p]; 0].
            Data::WideCod { qr, cod, t_inv } => {
                let u = cod.qt_head::<M>(&qr.permute(t), self.rank);
                let z = t_inv * u;
                y.as_mut_slice()[..self.rank].copy_from_slice(&z.as_slice()[..self.rank]);
                qr.apply_q(y.as_mut_slice());
            }
            // B† = Π X† Q₁ᵀ: y = Π X† (Qᵀ t)[..r].
            Data::TallInverse { qr, x_pinv } | Data::TallSvd { qr, x_pinv, .. } => {
                let u = qr.qt_head(t, self.r);
                qr.unpermute(&(x_pinv * u).as_slice()[..self.r], y.as_mut_slice());
            }
            // COD: y = Π Z [T⁻ᵀ (Qᵀ t)[..p]; 0].
            Data::TallCod { qr, cod, t_inv_t } => {
                let u = qr.qt_head(t, self.rank);
                let mut z = t_inv_t * u;
                cod.apply_q(z.as_mut_slice());
                qr.unpermute(&z.as_slice()[..self.r], y.as_mut_slice());
            }
        }
        y
    }

    /// Writes an orthonormal basis of `null(B)` (`r` rows) into the first
    /// columns of `basis` (which must be zero) and returns its dimension.
    pub(crate) fn null_space(&self, basis: &mut SMatrix<f64, N, N>) -> usize {
        let (m, r) = (self.m, self.r);
        let data = basis.as_mut_slice();
        match &self.data {
            Data::Empty => {
                for c in 0..r {
                    data[c * N + c] = 1.0;
                }
                r
            }
            // [Q [null(X); 0], Q e_c for c = m..r].
            Data::WideInverse { qr, .. } | Data::WideSvd { qr, .. } => {
                let (x_null, core) = match &self.data {
                    Data::WideSvd {
                        x_null, null_dim, ..
                    } => (Some(x_null), *null_dim),
                    _ => (None, 0),
                };
                for n in 0..core + (r - m) {
                    let col = &mut data[n * N..(n + 1) * N];
                    match x_null {
                        Some(x) if n < core => {
                            col[..m].copy_from_slice(&x.as_slice()[n * M..n * M + m])
                        }
                        _ => col[m + n - core] = 1.0,
                    }
                    qr.apply_q(col);
                }
                core + (r - m)
            }
            // Q e_c for c = p..r.
            Data::WideCod { qr, .. } => {
                for c in self.rank..r {
                    let col = &mut data[(c - self.rank) * N..(c - self.rank + 1) * N];
                    col[c] = 1.0;
                    qr.apply_q(col);
                }
                r - self.rank
            }
            Data::TallInverse { .. } => 0,
            Data::TallSvd {
                qr,
                x_null,
                null_dim,
                ..
            } => {
                for n in 0..*null_dim {
                    qr.unpermute(
                        &x_null.as_slice()[n * N..n * N + r],
                        &mut data[n * N..(n + 1) * N],
                    );
                }
                *null_dim
            }
            // Π Z e_c for c = p..r.
            Data::TallCod { qr, cod, .. } => {
                let p = self.rank;
                for c in p..r {
                    let mut col = SVector::<f64, N>::zeros();
                    col[c] = 1.0;
                    cod.apply_q(col.as_mut_slice());
                    qr.unpermute(
                        &col.as_slice()[..r],
                        &mut data[(c - p) * N..(c - p + 1) * N],
                    );
                }
                r - p
            }
        }
    }
}

/// Step 2 of the module docs for the pivoted `k × k` triangle `R` in `qr`:
/// the rank `p`, the bound on `σ_p`, the second QR `[R₁₁ R₁₂]ᵀ = Z [T; 0]`
/// and `T⁻¹`, if it applies. `K ≥ k` bounds the triangle's size.
#[allow(clippy::type_complexity)]
fn complete_orthogonal<const R: usize, const C: usize, const K: usize>(
    qr: &HouseholderQr<R, C>,
    k: usize,
    tol: f64,
) -> Option<(usize, f64, HouseholderQr<K, K>, SMatrix<f64, K, K>)> {
    let k = k.min(K);
    let mut norm2 = 0.0;
    for c in 0..k {
        for i in 0..=c {
            norm2 += qr.r(i, c) * qr.r(i, c);
        }
    }
    let negligible = (100.0 * f64::EPSILON * libm::sqrt(norm2)).min(tol);
    // Smallest p whose trailing block R₂₂ is negligible: R₂₂ for p − 1 adds
    // row p − 1 (columns p − 1..k) to R₂₂ for p.
    let (mut p, mut tail2) = (k, 0.0);
    while p > 0 {
        let row2: f64 = (p - 1..k).map(|c| qr.r(p - 1, c) * qr.r(p - 1, c)).sum();
        if libm::sqrt(tail2 + row2) > negligible {
            break;
        }
        tail2 += row2;
        p -= 1;
    }
    if p == k {
        return None;
    }
    let mut inv = SMatrix::<f64, K, K>::zeros();
    let bound = if p == 0 {
        0.0
    } else {
        upper_inverse(p, tol, |i, c| qr.r(i, c), &mut inv)?
    };
    // [R₁₁ R₁₂]ᵀ (k × p) = Z [T; 0].
    let mut wt = SMatrix::<f64, K, K>::zeros();
    for i in 0..p {
        for c in i..k {
            wt[(c, i)] = qr.r(i, c);
        }
    }
    let cod = HouseholderQr::factor(wt, k, p, false);
    upper_inverse(p, 0.0, |i, c| cod.r(i, c), &mut inv)?;
    Some((p, bound, cod, inv))
}

#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[inline(always)]
fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// `inv ← U⁻¹` for the upper triangle `U[i][c] = u(i, c)` (`i ≤ c < k`),
/// and `1/‖U⁻¹‖_F`, if that bound proves every singular value exceeds
/// `tol`. `inv` must be zero outside its upper `k × k` triangle.
fn upper_inverse<const K: usize>(
    k: usize,
    tol: f64,
    u: impl Fn(usize, usize) -> f64,
    inv: &mut SMatrix<f64, K, K>,
) -> Option<f64> {
    // σ_min ≤ min |U_ii| for a triangle: a small diagonal proves rank loss.
    if (0..k).any(|i| libm::fabs(u(i, i)) <= tol || u(i, i).is_nan()) {
        return None;
    }
    let mut f2 = 0.0;
    for j in 0..k {
        let d = 1.0 / u(j, j);
        inv[(j, j)] = d;
        f2 += d * d;
        for i in (0..j).rev() {
            let mut s = 0.0;
            for l in i + 1..=j {
                s += u(i, l) * inv[(l, j)];
            }
            let x = -s / u(i, i);
            inv[(i, j)] = x;
            f2 += x * x;
        }
    }
    let bound = 1.0 / libm::sqrt(f2);
    (bound > tol && bound.is_finite()).then_some(bound)
}

/// `pinv ← X†` and `null ← null(X)` for the top-left `k × k` block of `x`
/// by a one-sided Jacobi SVD, singular values `≤ tol` dropped. Returns the
/// rank, the smallest kept singular value (0 at rank 0) and `dim null(X)`.
fn svd_pinv<const K: usize>(
    x: &SMatrix<f64, K, K>,
    k: usize,
    tol: f64,
    pinv: &mut SMatrix<f64, K, K>,
    null: &mut SMatrix<f64, K, K>,
) -> (usize, f64, usize) {
    let (w, v, sigma) = jacobi_svd(*x, k);
    pinv.as_mut_slice().fill(0.0);
    null.as_mut_slice().fill(0.0);
    let (mut rank, mut sigma_min, mut null_dim) = (0, f64::INFINITY, 0);
    for c in 0..k {
        if sigma[c] > tol {
            // X = Σ w_c v_cᵀ  ⇒  X† = Σ v_c w_cᵀ / σ_c².
            let s2 = sigma[c] * sigma[c];
            for j in 0..k {
                let wj = w[(j, c)] / s2;
                for i in 0..k {
                    pinv[(i, j)] += v[(i, c)] * wj;
                }
            }
            rank += 1;
            sigma_min = sigma_min.min(sigma[c]);
        } else {
            null.set_column(null_dim, &v.column(c));
            null_dim += 1;
        }
    }
    (rank, if rank == 0 { 0.0 } else { sigma_min }, null_dim)
}

/// One-sided Jacobi SVD of the top-left `k × k` block of `w`: returns `W`,
/// `V` and `σ` with `X V = W`, `V` orthogonal, the columns of `W` mutually
/// orthogonal with norms `σ` (so `X = Σ_c w_c v_cᵀ`).
fn jacobi_svd<const K: usize>(
    mut w: SMatrix<f64, K, K>,
    k: usize,
) -> (SMatrix<f64, K, K>, SMatrix<f64, K, K>, [f64; K]) {
    let mut v = SMatrix::<f64, K, K>::zeros();
    for i in 0..k {
        v[(i, i)] = 1.0;
    }
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..k {
            for q in p + 1..k {
                let (a, b, g) = column_products(&w, p, q, k);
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
                rotate(&mut w, p, q, c, s, k);
                rotate(&mut v, p, q, c, s, k);
            }
        }
        if !rotated {
            break;
        }
    }
    let mut sigma = [0.0f64; K];
    for (c, s) in sigma.iter_mut().enumerate().take(k) {
        *s = libm::sqrt(dot(
            &w.as_slice()[c * K..c * K + k],
            &w.as_slice()[c * K..c * K + k],
        ));
    }
    (w, v, sigma)
}

/// `(‖x_p‖², ‖x_q‖², x_p·x_q)` over the first `k` rows.
fn column_products<const K: usize>(
    x: &SMatrix<f64, K, K>,
    p: usize,
    q: usize,
    k: usize,
) -> (f64, f64, f64) {
    let d = x.as_slice();
    let (xp, xq) = (&d[p * K..p * K + k], &d[q * K..q * K + k]);
    let (mut a, mut b, mut g) = (0.0, 0.0, 0.0);
    for (u, v) in xp.iter().zip(xq) {
        a += u * u;
        b += v * v;
        g += u * v;
    }
    (a, b, g)
}

/// Columns `p < q` ← `(c x_p − s x_q, s x_p + c x_q)` on the first `k` rows.
fn rotate<const K: usize>(
    x: &mut SMatrix<f64, K, K>,
    p: usize,
    q: usize,
    c: f64,
    s: f64,
    k: usize,
) {
    let (left, right) = x.as_mut_slice().split_at_mut(q * K);
    let xp = &mut left[p * K..p * K + k];
    let xq = &mut right[..k];
    for (a, b) in xp.iter_mut().zip(xq.iter_mut()) {
        let (u, v) = (*a, *b);
        *a = c * u - s * v;
        *b = s * u + c * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Matrix6x4, Vector4};

    fn factor_of(b: &Matrix6x4<f64>, tol: f64) -> Factor<6, 4> {
        Factor::<6, 4>::new(&b.transpose(), 6, 4, tol)
    }

    /// U diag(σ) Vᵀ with fixed orthogonal U (6 × 4) and V (4 × 4).
    fn with_singular_values(s: [f64; 4]) -> Matrix6x4<f64> {
        let g = Matrix6x4::from_fn(|i, j| libm::sin((i * 7 + j * 3 + 1) as f64));
        let u = g.qr().q();
        let h = Matrix4::from_fn(|i, j| libm::cos((i * 5 + j * 11 + 2) as f64));
        let v = h.qr().q();
        u * Matrix4::from_diagonal(&Vector4::from(s)) * v.transpose()
    }

    #[test]
    fn each_path_is_taken_where_it_should_be() {
        let tol = 1e-9;
        assert_eq!(
            factor_of(&with_singular_values([3.0, 2.0, 1.0, 0.5]), tol).path(),
            Path::TallInverse
        );
        // Exactly rank 3: the complete orthogonal decomposition.
        let f = factor_of(&with_singular_values([3.0, 2.0, 1.0, 0.0]), tol);
        assert_eq!((f.path(), f.rank()), (Path::TallCod, 3));
        // σ₄ = 1e-11: below the tolerance but far above round-off, so only
        // the SVD can drop it exactly.
        let f = factor_of(&with_singular_values([3.0, 2.0, 1.0, 1e-11]), tol);
        assert_eq!((f.path(), f.rank()), (Path::TallSvd, 3));
        // Wide: full rank inverts, rank loss goes to the SVD.
        let b = with_singular_values([3.0, 2.0, 1.0, 0.5]).transpose();
        let f = Factor::<4, 6>::new(&b.transpose(), 4, 6, tol);
        assert_eq!(f.path(), Path::WideInverse);
        let b = with_singular_values([3.0, 2.0, 1.0, 0.0]).transpose();
        let f = Factor::<4, 6>::new(&b.transpose(), 4, 6, tol);
        assert_eq!((f.path(), f.rank()), (Path::WideCod, 3));
        let b = with_singular_values([3.0, 2.0, 1.0, 1e-11]).transpose();
        let f = Factor::<4, 6>::new(&b.transpose(), 4, 6, tol);
        assert_eq!((f.path(), f.rank()), (Path::WideSvd, 3));
    }

    #[test]
    fn every_path_solves_the_least_squares_problem() {
        let tol = 1e-9;
        for s in [
            [3.0, 2.0, 1.0, 0.5],
            [3.0, 2.0, 1.0, 0.0],
            [3.0, 2.0, 1.0, 1e-11],
            [3.0, 2.0, 0.0, 0.0],
        ] {
            let b = with_singular_values(s);
            let f = factor_of(&b, tol);
            // The truncated SVD pseudoinverse, written out.
            let svd = b.svd(true, true);
            let mut expect = nalgebra::Matrix4x6::zeros();
            for i in 0..4 {
                if svd.singular_values[i] > tol {
                    expect += svd.v_t.unwrap().row(i).transpose()
                        * svd.u.unwrap().column(i).transpose()
                        / svd.singular_values[i];
                }
            }
            let t = nalgebra::Vector6::from_fn(|i, _| (i as f64 + 1.0).sqrt());
            let y = f.solve(&t);
            assert!((y - expect * t).norm() < 1e-9, "{s:?}: {:?}", f.path());
            let mut null = SMatrix::<f64, 4, 4>::zeros();
            let n = f.null_space(&mut null);
            assert_eq!(n, 4 - f.rank());
            let z = null.columns(0, n);
            assert!((b * z).norm() < 1e-9, "{s:?}: B Z ≠ 0");
            assert!((z.transpose() * z - nalgebra::DMatrix::identity(n, n)).norm() < 1e-12);

            // The wide block Bᵀ (4 × 6): its pseudoinverse is (B†)ᵀ.
            let w = b.transpose();
            let f = Factor::<4, 6>::new(&w.transpose(), 4, 6, tol);
            let t = Vector4::new(1.0, -2.0, 0.5, 3.0);
            let y = f.solve(&t);
            assert!(
                (y - expect.transpose() * t).norm() < 1e-9,
                "wide {s:?}: {:?}",
                f.path()
            );
            let mut null = SMatrix::<f64, 6, 6>::zeros();
            let n = f.null_space(&mut null);
            assert_eq!(n, 6 - f.rank());
            let z = null.columns(0, n);
            assert!((w * z).norm() < 1e-9, "wide {s:?}: B Z ≠ 0");
            assert!((z.transpose() * z - nalgebra::DMatrix::identity(n, n)).norm() < 1e-12);
        }
    }
}
