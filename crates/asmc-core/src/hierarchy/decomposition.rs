//! Pseudoinverse and null space of a small dense block, the one numerical
//! kernel behind [`pseudo_inverse`](super::pseudo_inverse) and
//! [`Hierarchy`](super::Hierarchy).
//!
//! For an `m × r` block `B` (the active top-left part of a fixed-size
//! matrix), with an absolute tolerance `τ` on singular values:
//!
//! 1. Householder QR reduces `B` to a `k × k` triangle, `k = min(m, r)`:
//!    wide (`m ≤ r`): `Bᵀ = Q [R; 0]`, so `B = Rᵀ Q₁ᵀ` and
//!    `null(B) = Q₁ null(Rᵀ) ⊕ range(Q₂)`;
//!    tall (`m > r`): `B = Q [R; 0]`, so `B = Q₁ R` and `null(B) = null(R)`.
//! 2. Fast path: if `1/‖R⁻¹‖_F > τ`, every singular value of `R` exceeds `τ`
//!    (`σ_min ≥ 1/‖R⁻¹‖₂ ≥ 1/‖R⁻¹‖_F`), so `R` is inverted directly.
//! 3. Otherwise a one-sided (Hestenes) Jacobi SVD of the triangle gives the
//!    singular values to high relative accuracy; those `≤ τ` are dropped,
//!    exactly as a textbook SVD pseudoinverse drops them.
//!
//! Nothing allocates; every loop is bounded.

use nalgebra::SMatrix;

/// Jacobi sweeps at most (small matrices converge in 5–10).
const MAX_SWEEPS: usize = 60;

/// `B†` and an orthonormal basis of `null(B)` for an `m × r` block.
pub(crate) struct Split<const M: usize, const N: usize> {
    /// `B†`, active part `r × m`.
    pub pinv: SMatrix<f64, N, M>,
    /// Orthonormal basis of `null(B)` in its first `null_dim` columns
    /// (`r` rows active).
    pub null: SMatrix<f64, N, N>,
    /// `r − rank`.
    pub null_dim: usize,
    /// Singular values of `B` above the tolerance.
    pub rank: usize,
    /// Smallest singular value kept (exact when the SVD ran, a lower bound
    /// on the fast path); 0 when `rank = 0`.
    pub sigma_min: f64,
}

/// Pseudoinverse and null space of the top-left `m × r` block of `b`, with
/// singular values `≤ tol` treated as zero. `m ≤ M`, `r ≤ N`.
pub(crate) fn split<const M: usize, const N: usize>(
    b: &SMatrix<f64, M, N>,
    m: usize,
    r: usize,
    tol: f64,
) -> Split<M, N> {
    let mut out = Split {
        pinv: SMatrix::zeros(),
        null: SMatrix::zeros(),
        null_dim: 0,
        rank: 0,
        sigma_min: 0.0,
    };
    if m == 0 || r == 0 {
        for i in 0..r {
            out.null[(i, i)] = 1.0;
        }
        out.null_dim = r;
        return out;
    }
    let wide = m <= r;
    let k = if wide { m } else { r };

    // 1. QR. `tri` receives the k × k triangle R (upper), `q` the orthogonal
    //    factor of the reduced matrix (r × r when wide, m × m when tall).
    let mut tri = SMatrix::<f64, N, N>::zeros();
    let mut q_wide = SMatrix::<f64, N, N>::zeros();
    let mut q_tall = SMatrix::<f64, M, M>::zeros();
    if wide {
        let mut bt: SMatrix<f64, N, M> = b.transpose();
        householder(&mut bt, r, m, &mut q_wide);
        copy_triangle(&bt, k, &mut tri);
    } else {
        let mut bb = *b;
        householder(&mut bb, m, r, &mut q_tall);
        copy_triangle(&bb, k, &mut tri);
    }

    // 2./3. Pseudoinverse X† and null space of X, where X = Rᵀ (wide) or R
    //       (tall), so that B = X Q₁ᵀ (wide) or B = Q₁ X (tall).
    let mut x_pinv = SMatrix::<f64, N, N>::zeros();
    let mut x_null = SMatrix::<f64, N, N>::zeros();
    let mut x_null_dim = 0;
    match triangle_inverse(&tri, k, tol) {
        Some((r_inv, bound)) => {
            for i in 0..k {
                for j in 0..k {
                    x_pinv[(i, j)] = if wide { r_inv[(j, i)] } else { r_inv[(i, j)] };
                }
            }
            out.rank = k;
            out.sigma_min = bound;
        }
        None => {
            let mut x = SMatrix::<f64, N, N>::zeros();
            for i in 0..k {
                for j in 0..k {
                    x[(i, j)] = if wide { tri[(j, i)] } else { tri[(i, j)] };
                }
            }
            let (w, v, sigma) = jacobi_svd(x, k);
            out.sigma_min = f64::INFINITY;
            for c in 0..k {
                if sigma[c] > tol {
                    // X† += v_c w_cᵀ / σ_c², since X = Σ w_c v_cᵀ.
                    let s2 = sigma[c] * sigma[c];
                    for i in 0..k {
                        for j in 0..k {
                            x_pinv[(i, j)] += v[(i, c)] * w[(j, c)] / s2;
                        }
                    }
                    out.rank += 1;
                    out.sigma_min = out.sigma_min.min(sigma[c]);
                } else {
                    for i in 0..k {
                        x_null[(i, x_null_dim)] = v[(i, c)];
                    }
                    x_null_dim += 1;
                }
            }
            if out.rank == 0 {
                out.sigma_min = 0.0;
            }
        }
    }

    // Back to B: wide B† = Q₁ X†, null(B) = [Q₁ null(X), Q₂];
    //            tall B† = X† Q₁ᵀ, null(B) = null(X).
    if wide {
        for i in 0..r {
            for j in 0..m {
                let mut s = 0.0;
                for l in 0..k {
                    s += q_wide[(i, l)] * x_pinv[(l, j)];
                }
                out.pinv[(i, j)] = s;
            }
        }
        for c in 0..x_null_dim {
            for i in 0..r {
                let mut s = 0.0;
                for l in 0..k {
                    s += q_wide[(i, l)] * x_null[(l, c)];
                }
                out.null[(i, c)] = s;
            }
        }
        for c in k..r {
            for i in 0..r {
                out.null[(i, x_null_dim + c - k)] = q_wide[(i, c)];
            }
        }
        out.null_dim = x_null_dim + (r - k);
    } else {
        for i in 0..r {
            for j in 0..m {
                let mut s = 0.0;
                for l in 0..k {
                    s += x_pinv[(i, l)] * q_tall[(j, l)];
                }
                out.pinv[(i, j)] = s;
            }
        }
        for c in 0..x_null_dim {
            for i in 0..r {
                out.null[(i, c)] = x_null[(i, c)];
            }
        }
        out.null_dim = x_null_dim;
    }
    out
}

/// In-place Householder QR of the top-left `rows × cols` block of `a`
/// (`rows ≥ cols`): on return its upper triangle holds `R` and `q` the
/// orthogonal `Q` (`rows × rows`) with `A = Q R`.
fn householder<const R: usize, const C: usize>(
    a: &mut SMatrix<f64, R, C>,
    rows: usize,
    cols: usize,
    q: &mut SMatrix<f64, R, R>,
) {
    q.fill(0.0);
    for i in 0..rows {
        q[(i, i)] = 1.0;
    }
    let mut v = [0.0f64; R];
    for j in 0..cols.min(rows) {
        // x = a[j.., j]; reflect it onto ∓‖x‖ e₁.
        let mut norm2 = 0.0;
        for i in j..rows {
            norm2 += a[(i, j)] * a[(i, j)];
        }
        let below: f64 = norm2 - a[(j, j)] * a[(j, j)];
        if below == 0.0 {
            continue; // already triangular in this column
        }
        let norm = libm::sqrt(norm2);
        let alpha = if a[(j, j)] > 0.0 { -norm } else { norm };
        v[j] = a[(j, j)] - alpha;
        for i in j + 1..rows {
            v[i] = a[(i, j)];
        }
        let vtv = v[j] * v[j] + below;
        let beta = 2.0 / vtv;
        // A ← H A on columns j..cols, with H = I − β v vᵀ.
        a[(j, j)] = alpha;
        for i in j + 1..rows {
            a[(i, j)] = 0.0;
        }
        for c in j + 1..cols {
            let mut s = 0.0;
            for i in j..rows {
                s += v[i] * a[(i, c)];
            }
            let s = s * beta;
            for i in j..rows {
                a[(i, c)] -= s * v[i];
            }
        }
        // Q ← Q H.
        for row in 0..rows {
            let mut s = 0.0;
            for i in j..rows {
                s += q[(row, i)] * v[i];
            }
            let s = s * beta;
            for i in j..rows {
                q[(row, i)] -= s * v[i];
            }
        }
    }
}

fn copy_triangle<const R: usize, const C: usize, const N: usize>(
    a: &SMatrix<f64, R, C>,
    k: usize,
    tri: &mut SMatrix<f64, N, N>,
) {
    for j in 0..k {
        for i in 0..=j {
            tri[(i, j)] = a[(i, j)];
        }
    }
}

/// `R⁻¹` of the upper-triangular top-left `k × k` block and `1/‖R⁻¹‖_F`, if
/// that bound proves every singular value of `R` exceeds `tol`.
fn triangle_inverse<const N: usize>(
    tri: &SMatrix<f64, N, N>,
    k: usize,
    tol: f64,
) -> Option<(SMatrix<f64, N, N>, f64)> {
    // σ_min(R) ≤ min |R_ii|: a small diagonal already proves rank loss.
    if (0..k).any(|i| libm::fabs(tri[(i, i)]) <= tol || tri[(i, i)].is_nan()) {
        return None;
    }
    let mut inv = SMatrix::<f64, N, N>::zeros();
    for j in 0..k {
        inv[(j, j)] = 1.0 / tri[(j, j)];
        for i in (0..j).rev() {
            let mut s = 0.0;
            for l in i + 1..=j {
                s += tri[(i, l)] * inv[(l, j)];
            }
            inv[(i, j)] = -s / tri[(i, i)];
        }
    }
    let mut f2 = 0.0;
    for j in 0..k {
        for i in 0..=j {
            f2 += inv[(i, j)] * inv[(i, j)];
        }
    }
    let bound = 1.0 / libm::sqrt(f2);
    (bound > tol && bound.is_finite()).then_some((inv, bound))
}

/// One-sided Jacobi SVD of the top-left `k × k` block of `x`: returns `W`,
/// `V` and `σ` with `X V = W`, `V` orthogonal, the columns of `W` mutually
/// orthogonal with norms `σ` (so `X = Σ_c w_c v_cᵀ`, `X = U Σ Vᵀ` with
/// `u_c = w_c / σ_c`).
fn jacobi_svd<const N: usize>(
    mut w: SMatrix<f64, N, N>,
    k: usize,
) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>, [f64; N]) {
    let mut v = SMatrix::<f64, N, N>::zeros();
    for i in 0..k {
        v[(i, i)] = 1.0;
    }
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..k {
            for q in p + 1..k {
                let (mut a, mut b, mut g) = (0.0, 0.0, 0.0);
                for i in 0..k {
                    a += w[(i, p)] * w[(i, p)];
                    b += w[(i, q)] * w[(i, q)];
                    g += w[(i, p)] * w[(i, q)];
                }
                if g == 0.0 || libm::fabs(g) <= f64::EPSILON * libm::sqrt(a) * libm::sqrt(b) {
                    continue;
                }
                rotated = true;
                // Rotation that zeroes the (p, q) entry of WᵀW.
                let zeta = (b - a) / (2.0 * g);
                let t = libm::copysign(1.0, zeta) / (libm::fabs(zeta) + libm::hypot(1.0, zeta));
                let c = 1.0 / libm::hypot(1.0, t);
                let s = c * t;
                for i in 0..k {
                    let (wp, wq) = (w[(i, p)], w[(i, q)]);
                    w[(i, p)] = c * wp - s * wq;
                    w[(i, q)] = s * wp + c * wq;
                    let (vp, vq) = (v[(i, p)], v[(i, q)]);
                    v[(i, p)] = c * vp - s * vq;
                    v[(i, q)] = s * vp + c * vq;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut sigma = [0.0f64; N];
    for (c, s) in sigma.iter_mut().enumerate().take(k) {
        let mut n2 = 0.0;
        for i in 0..k {
            n2 += w[(i, c)] * w[(i, c)];
        }
        *s = libm::sqrt(n2);
    }
    (w, v, sigma)
}
