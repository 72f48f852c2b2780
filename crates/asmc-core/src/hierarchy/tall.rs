//! A tall block (`m ≥ k`: more active rows than free directions), factored
//! from `B` itself rather than from `Bᵀ` as [`Factor`](super::factor::Factor)
//! does.
//!
//! Below the first level the block `B = A Z` of a paper tick is tall: the
//! six rows of `J` on the two to four directions level 1 leaves free, of
//! rank one less (the self-motion `null(J)` survives for level 3). The
//! pivoted QR `B Π = Q [R₁₁ R₁₂; 0 R₂₂]` reveals the rank `p` with the
//! same proof as `Factor` (`σ_p ≥ σ_min(R₁₁) > τ ≥ ‖R₂₂‖_F ≥ σ_{p+1}`).
//! With the round-off block `R₂₂` dropped, the least-squares solutions of
//! `B x = t` are, in the pivoted coordinates `y = Πᵀ x`,
//!
//! ```text
//! y = y₀ + W c,   y₀ = [R₁₁⁻¹ (Qᵀt)₁; 0],   W = [−R₁₁⁻¹ R₁₂; I],
//! ```
//!
//! so `null(B) = Π span(W)`, and `B† t` is `y₀` minus its projection onto
//! `span(W)`. Gram–Schmidt, run twice, orthonormalises the `k − p` columns
//! of `W` to round-off: `WᵀW = I + (R₁₁⁻¹R₁₂)ᵀ(R₁₁⁻¹R₁₂) ⪰ I`, so
//! `σ_min(W) ≥ 1` and `W` is as well conditioned as `R₁₁⁻¹ R₁₂` is bounded.
//! Every step but the QR is a handful of independent dot products (the
//! paper's level 2 has `k − p = 1`: one normalisation), where a complete
//! orthogonal decomposition would chain a second QR, a triangular solve
//! and its reflections. The reflectors of `Q` are `m` long, the pivoting
//! runs over only `k` columns, and `Qᵀ t` is reflected along in the QR.

use super::Solved;
use super::factor::{factor_qr, upper_inverse};
use super::reflectors::{axpy, dot, unit};

/// `B† t` for a tall `B` with column `c` in `b[c]` (`c < k`, rows `0..m`,
/// the rest zero; `m ≥ k`), with `null(B)` into the first `k − rank`
/// columns of `null`; or `None` if the QR cannot prove the rank (a
/// singular value near `tol`: the caller falls back to the SVD). `b` is
/// overwritten.
pub(crate) fn solve_tall<const M: usize, const L: usize>(
    b: &mut [[f64; M]; L],
    m: usize,
    k: usize,
    t: &[f64; M],
    tol: f64,
    null: &mut [[f64; L]; L],
) -> Option<Solved<L>> {
    let (m, k) = (m.min(M), k.min(L));
    let mut perm: [usize; L] = core::array::from_fn(|j| j);
    let mut s = *t; // Qᵀ t, once the QR has reflected it along
    let p = factor_qr(b, k, m, tol, None, Some(&mut perm), Some(&mut s));
    let mut out = Solved {
        rank: p,
        sigma_min: 0.0,
        solution: [0.0; L],
    };
    if p == 0 {
        // ‖B‖_F ≤ τ: rank 0, everything is null space.
        for (c, col) in null.iter_mut().enumerate().take(k) {
            *col = unit(c);
        }
        return Some(out);
    }
    let mut inv = [[0.0f64; L]; L];
    out.sigma_min = upper_inverse(p, tol, |i, c| b[c][i], &mut inv)?;
    // y₀ = R₁₁⁻¹ (Qᵀt)₁, and the columns of W: e_c − R₁₁⁻¹ (column c of R₁₂).
    let mut y = [0.0f64; L];
    for (col, &sc) in inv.iter().zip(&s).take(p) {
        axpy(sc, col, &mut y);
    }
    let mut w = [[0.0f64; L]; L];
    for (c, wc) in w.iter_mut().enumerate().take(k).skip(p) {
        *wc = unit(c);
        for (col, &r) in inv.iter().zip(&b[c]).take(p) {
            axpy(-r, col, wc);
        }
    }
    // Orthogonalise W (Gram–Schmidt twice) and take y₀'s projection off.
    for c in p..k {
        for _ in 0..2 {
            for e in p..c {
                let (done, rest) = w.split_at_mut(c);
                let h = dot(&done[e], &rest[0]);
                axpy(-h, &done[e], &mut rest[0]);
            }
        }
        let scale = 1.0 / libm::sqrt(dot(&w[c], &w[c]));
        let q: [f64; L] = core::array::from_fn(|i| w[c][i] * scale);
        axpy(-dot(&q, &y), &q, &mut y);
        w[c] = q;
    }
    for (j, &pj) in perm.iter().enumerate().take(k) {
        out.solution[pj] = y[j];
        for (col, wc) in null.iter_mut().zip(&w[p..k]) {
            col[pj] = wc[j];
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::super::factor::tests::with_singular_values;
    use super::*;
    use nalgebra::{Vector4, Vector6};

    /// `B† t` and `null(B)` against the truncated SVD, from full column
    /// rank down to zero, with `B` in 4 of 5 coordinates.
    #[test]
    fn solves_and_spans_the_null_space_like_the_svd() {
        let tol = 1e-9;
        for s in [
            [3.0, 2.0, 1.0, 0.5],
            [3.0, 2.0, 1.0, 0.0],
            [3.0, 2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0, 0.0],
            [0.0; 4],
        ] {
            let b = with_singular_values(s);
            let t = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0].map(f64::sqrt);
            let mut cols: [[f64; 6]; 5] = [[0.0; 6]; 5];
            for (c, col) in cols.iter_mut().enumerate().take(4) {
                col.copy_from_slice(b.column(c).as_slice());
            }
            let mut null = [[0.0; 5]; 5];
            let solved = solve_tall(&mut cols, 6, 4, &t, tol, &mut null).expect("rank proven");
            let svd = b.svd(true, true);
            let pinv = svd.pseudo_inverse(tol).unwrap();
            let expect = pinv * Vector6::from(t);
            let rank = svd.singular_values.iter().filter(|&&x| x > tol).count();
            assert_eq!(solved.rank, rank, "{s:?}");
            assert!(solved.solution[4] == 0.0);
            let y = Vector4::from_column_slice(&solved.solution[..4]);
            assert!((y - expect).norm() < 1e-12, "{s:?}");
            let n = 4 - rank;
            let z = nalgebra::DMatrix::from_fn(4, n, |i, c| null[c][i]);
            let bd = nalgebra::DMatrix::from_column_slice(6, 4, b.as_slice());
            assert!((&bd * &z).norm() < 1e-12, "B Z ≠ 0 for {s:?}");
            assert!((z.transpose() * &z - nalgebra::DMatrix::identity(n, n)).norm() < 1e-12);
        }
    }

    /// A singular value below the tolerance but far above round-off cannot
    /// be dropped by a QR: the caller must fall back to the SVD.
    #[test]
    fn leaves_a_near_tolerance_block_to_the_svd() {
        let b = with_singular_values([3.0, 2.0, 1.0, 1e-11]);
        let mut cols: [[f64; 6]; 4] = core::array::from_fn(|c| {
            let mut col = [0.0; 6];
            col.copy_from_slice(b.column(c).as_slice());
            col
        });
        assert!(solve_tall(&mut cols, 6, 4, &[1.0; 6], 1e-9, &mut [[0.0; 4]; 4]).is_none());
    }
}
