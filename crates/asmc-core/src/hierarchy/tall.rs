//! A tall block (`m ≥ k`: more active rows than free directions), factored
//! from `B` itself rather than from `Bᵀ` as [`Factor`](super::factor::Factor)
//! does.
//!
//! Below the first level the block `B = A Z` of a paper tick is tall: the
//! six rows of `J` on the two to four directions level 1 leaves free, of
//! rank one less (the self-motion `null(J)` survives for level 3). The
//! pivoted QR `B Π = Q [R₁₁ R₁₂; 0 R₂₂]` reveals the rank `p` with the
//! same proof as `Factor` (`σ_p ≥ σ_min(R₁₁) > τ ≥ ‖R₂₂‖_F ≥ σ_{p+1}`), and
//! with the round-off block `R₂₂` dropped, the QR `[R₁₁ R₁₂]ᵀ = Y [T; 0]`
//! gives
//!
//! ```text
//! B† = Π Y [T⁻ᵀ; 0] Q₁ᵀ,    null(B) = span{ Π Y e_c : c ≥ p }
//! ```
//!
//! (`B† = Π R₁₁⁻¹ Q₁ᵀ` at full column rank). Its reflectors are only `k`
//! long and its pivoting runs over `k` columns, where factoring `Bᵀ` pivots
//! over all `m` rows and needs an `m`-long second QR; and it yields the
//! solution and the null space directly, with no basis of the directions
//! used.

use super::Solved;
use super::factor::{factor_qr, upper_inverse};
use super::reflectors::{Reflectors, axpy};

/// `B† t` and `null(B)` for a tall `B` with column `c` in `b[c]` (`c < k`,
/// rows `0..m`, the rest zero; `m ≥ k`), or `None` if the QR cannot prove
/// the rank (a singular value near `tol`: the caller falls back to the
/// SVD). `b` is overwritten.
pub(crate) fn solve_tall<const M: usize, const L: usize>(
    b: &mut [[f64; M]; L],
    m: usize,
    k: usize,
    t: &[f64; M],
    tol: f64,
) -> Option<Solved<L>> {
    let (m, k) = (m.min(M), k.min(L));
    let mut perm: [usize; L] = core::array::from_fn(|j| j);
    let mut q = Reflectors::<M, M>::new();
    let p = factor_qr(b, k, m, true, tol, &mut q, &mut perm);
    let mut out = Solved {
        rank: p,
        sigma_min: 0.0,
        solution: [0.0; L],
        null: [[0.0; L]; L],
    };
    // x: the solution in the pivoted coordinates, then Π x.
    let mut x = [0.0f64; L];
    if p == 0 {
        // ‖B‖_F ≤ τ: rank 0, everything is null space.
        for (c, col) in out.null.iter_mut().enumerate().take(k) {
            col[c] = 1.0;
        }
        return Some(out);
    }
    let mut s = *t;
    q.apply_qt(&mut s); // Q₁ᵀ t in s[..p]
    let mut inv = [[0.0f64; L]; L];
    out.sigma_min = upper_inverse(p, tol, |i, c| b[c][i], &mut inv)?;
    if p == k {
        for (col, &sc) in inv.iter().zip(&s).take(p) {
            axpy(sc, col, &mut x);
        }
    } else {
        // [R₁₁ R₁₂]ᵀ (k × p): column i is row i of R. It has full
        // column rank, so T is invertible (σ_min(T) ≥ σ_min(R₁₁) > τ).
        let mut l = [[0.0f64; L]; L];
        for (i, col) in l.iter_mut().enumerate().take(p) {
            for (c, lc) in col.iter_mut().enumerate().take(k).skip(i) {
                *lc = b[c][i];
            }
        }
        let mut y = Reflectors::<L, L>::new();
        factor_qr(&mut l, p, k, false, tol, &mut y, &mut [0; L]);
        // Tᵀ w = Q₁ᵀ t by forward substitution (T[j][i] = l[i][j]).
        for i in 0..p {
            let mut acc = s[i];
            for j in 0..i {
                acc -= l[i][j] * x[j];
            }
            x[i] = acc / l[i][i];
        }
        y.apply_q(&mut x);
        for (c, col) in out.null.iter_mut().enumerate().take(k - p) {
            let mut e = [0.0f64; L];
            e[p + c] = 1.0;
            y.apply_q(&mut e);
            for (j, &pj) in perm.iter().enumerate().take(k) {
                col[pj] = e[j];
            }
        }
    }
    for (j, &pj) in perm.iter().enumerate().take(k) {
        out.solution[pj] = x[j];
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
            let solved = solve_tall(&mut cols, 6, 4, &t, tol).expect("rank proven");
            let svd = b.svd(true, true);
            let pinv = svd.pseudo_inverse(tol).unwrap();
            let expect = pinv * Vector6::from(t);
            let rank = svd.singular_values.iter().filter(|&&x| x > tol).count();
            assert_eq!(solved.rank, rank, "{s:?}");
            assert!(solved.solution[4] == 0.0);
            let y = Vector4::from_column_slice(&solved.solution[..4]);
            assert!((y - expect).norm() < 1e-12, "{s:?}");
            let n = 4 - rank;
            let z = nalgebra::DMatrix::from_fn(4, n, |i, c| solved.null[c][i]);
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
        assert!(solve_tall(&mut cols, 6, 4, &[1.0; 6], 1e-9).is_none());
    }
}
