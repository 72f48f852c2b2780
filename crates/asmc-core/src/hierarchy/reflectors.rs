//! Householder reflectors and the small vector kernels under them: one
//! level's orthogonal factor `Q = H₀ H₁ ⋯ H_{k−1}` in
//! [`Factor`](super::factor::Factor).
//!
//! `Hⱼ = I − βⱼ vⱼ vⱼᵀ` with `vⱼ` zero above row `j`: the first `k` columns
//! of `Q` are the directions a level uses, the others its null space
//! (formed with [`Reflectors::columns`]); `4 L` flops per reflection.
//!
//! Vectors are whole `[f64; L]` arrays (zero-padded): fixed-length loops that
//! the compiler unrolls and vectorises, with no bounds to check.

/// `Σ aᵢ bᵢ` with two partial sums, over even and odd `i`: a shorter
/// dependency chain than one running sum, in the pairs that SSE2 loads and
/// stores (so a vector just written by [`axpy`] is read back without a
/// store-forwarding stall). The order of additions is fixed, so results
/// are reproducible.
#[inline(always)]
pub(crate) fn dot<const L: usize>(a: &[f64; L], b: &[f64; L]) -> f64 {
    // −0.0 is the identity of +, so the first products need no add.
    let mut acc = [-0.0f64; 2];
    for i in 0..L {
        acc[i % 2] += a[i] * b[i];
    }
    acc[0] + acc[1]
}

/// `y ← y + α x`.
#[inline(always)]
pub(crate) fn axpy<const L: usize>(alpha: f64, x: &[f64; L], y: &mut [f64; L]) {
    for i in 0..L {
        y[i] += alpha * x[i];
    }
}

/// `x ← (I − β v vᵀ) x`.
#[inline(always)]
pub(crate) fn reflect<const L: usize>(v: &[f64; L], beta: f64, x: &mut [f64; L]) {
    axpy(-beta * dot(v, x), v, x);
}

/// The reflector `H = I − β v vᵀ` that maps rows `j..L` of `x` onto
/// `α eⱼ` (rows above `j` untouched): returns `(v, β, α)` with `v` zero
/// above row `j`. A column already zero below `j` gives `β = 0` (`H = I`)
/// and `α = xⱼ`.
#[inline(always)]
pub(crate) fn householder<const L: usize>(x: &[f64; L], j: usize) -> ([f64; L], f64, f64) {
    householder_of_tail(&tail(x, j), x[j], j)
}

/// Rows `j + 1..L` of `x`, the others zero: the part of `x` that its
/// reflector `v` shares, so dot products with it need no `α`.
#[inline(always)]
pub(crate) fn tail<const L: usize>(x: &[f64; L], j: usize) -> [f64; L] {
    core::array::from_fn(|i| if i > j { x[i] } else { 0.0 })
}

/// [`householder`] of the vector with `tail` below row `j` and `xj` in it.
#[inline(always)]
pub(crate) fn householder_of_tail<const L: usize>(
    tail: &[f64; L],
    xj: f64,
    j: usize,
) -> ([f64; L], f64, f64) {
    let below = dot(tail, tail);
    if below == 0.0 {
        return ([0.0; L], 0.0, xj);
    }
    let norm = libm::sqrt(xj * xj + below);
    // α = −sign(xⱼ) ‖x‖ (no cancellation in vⱼ = xⱼ − α), without a branch
    // on the sign, which is random from tick to tick.
    let alpha = -norm.copysign(xj);
    let vj = xj - alpha;
    // Built in one pass, not zero-filled and then patched: the patch, a
    // scalar store of `v[j]`, stalled the reads of `v` in pairs that follow
    // (store-to-load forwarding fails; the solve was 4 % slower).
    let v = core::array::from_fn(|i| if i == j { vj } else { tail[i] });
    let beta = 2.0 / (vj * vj + below);
    (v, beta, alpha)
}

/// `e_c`, copied whole from a table, so that reading it back in pairs is
/// forwarded from the copy's stores (a scalar store of the 1 would stall
/// those reads until it reaches the cache); zero for `c ≥ L`.
#[inline(always)]
pub(crate) fn unit<const L: usize>(c: usize) -> [f64; L] {
    let table: &[[f64; L]; L] = &const { identity() };
    if c < L { table[c] } else { [0.0; L] }
}

/// The columns of `I`.
const fn identity<const L: usize>() -> [[f64; L]; L] {
    let mut e = [[0.0; L]; L];
    let mut c = 0;
    while c < L {
        e[c][c] = 1.0;
        c += 1;
    }
    e
}

/// Up to `K` reflectors on vectors of length `L`, first to last.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Reflectors<const L: usize, const K: usize> {
    v: [[f64; L]; K],
    beta: [f64; K],
    len: usize,
}

impl<const L: usize, const K: usize> Reflectors<L, K> {
    /// No reflector: `Q = I`.
    pub(crate) const fn new() -> Self {
        Self {
            v: [[0.0; L]; K],
            beta: [0.0; K],
            len: 0,
        }
    }

    /// Drop every reflector.
    pub(crate) fn clear(&mut self) {
        self.len = 0;
    }

    /// Append `I − β v vᵀ` (ignored when `K` are held already).
    pub(crate) fn push(&mut self, v: &[f64; L], beta: f64) {
        if self.len < K {
            self.v[self.len] = *v;
            self.beta[self.len] = beta;
            self.len += 1;
        }
    }

    /// `x ← Qᵀ x`.
    #[inline(always)]
    pub(crate) fn apply_qt(&self, x: &mut [f64; L]) {
        for j in 0..self.len {
            reflect(&self.v[j], self.beta[j], x);
        }
    }

    /// The first `count` columns of `Q`, formed reflector by reflector
    /// (backward accumulation: the columns are independent, so their work
    /// overlaps; `Hⱼ e_c = e_c` for `j > c`, so `Hⱼ` acts on columns `≥ j`).
    pub(crate) fn columns(&self, count: usize) -> [[f64; L]; L] {
        let count = count.min(L);
        let mut q = [[0.0f64; L]; L];
        for (c, col) in q.iter_mut().enumerate().take(count) {
            col[c] = 1.0;
        }
        for j in (0..self.len.min(count)).rev() {
            for col in q.iter_mut().take(count).skip(j) {
                reflect(&self.v[j], self.beta[j], col);
            }
        }
        q
    }

    /// `x ← Q x`, and columns `len..free` of `Q` (the null space of a
    /// level whose directions are the first `len`) into the first
    /// `free − len` columns of `q` (overwritten whole). Backward
    /// accumulation: every reflector acts on each of these vectors
    /// (`Hⱼ e_c ≠ e_c` only for `c ≥ j`, and all `c ≥ len > j`), which are
    /// independent, so their work overlaps.
    pub(crate) fn apply_q_and_null(&self, x: &mut [f64; L], free: usize, q: &mut [[f64; L]; L]) {
        let (k, free) = (self.len, free.min(L));
        let Some(last) = k.checked_sub(1) else {
            for (c, col) in q.iter_mut().enumerate().take(free) {
                *col = unit(c);
            }
            return;
        };
        // The first reflection of e_c needs no dot product: vᵀe_c = v_c.
        let (v, beta) = (&self.v[last], self.beta[last]);
        reflect(v, beta, x);
        for (c, col) in q.iter_mut().enumerate().take(free.saturating_sub(k)) {
            *col = unit(k + c);
            axpy(-beta * v[k + c], v, col);
        }
        for j in (0..last).rev() {
            reflect(&self.v[j], self.beta[j], x);
            for col in q.iter_mut().take(free.saturating_sub(k)) {
                reflect(&self.v[j], self.beta[j], col);
            }
        }
    }

    /// `x ← Q x`.
    pub(crate) fn apply_q(&self, x: &mut [f64; L]) {
        self.apply_q_first(self.len, x);
    }

    /// `x ← H₀ ⋯ H_{count−1} x`.
    #[inline(always)]
    fn apply_q_first(&self, count: usize, x: &mut [f64; L]) {
        for j in (0..count.min(self.len)).rev() {
            reflect(&self.v[j], self.beta[j], x);
        }
    }

    /// Column `c` of `Q` (`Hⱼ e_c = e_c` for `j > c`, so only the first
    /// `c + 1` reflectors act).
    #[cfg(test)]
    pub(crate) fn column(&self, c: usize) -> [f64; L] {
        let mut e = [0.0; L];
        if c < L {
            e[c] = 1.0;
        }
        self.apply_q_first(c + 1, &mut e);
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_householder_reflector_zeroes_below_its_row() {
        let x = [3.0, 1.0, -2.0, 2.0];
        let (v, beta, alpha) = householder(&x, 1);
        let mut y = x;
        reflect(&v, beta, &mut y);
        assert_eq!(y[0], 3.0);
        assert!((y[1] - alpha).abs() < 1e-15 && (alpha.abs() - 3.0).abs() < 1e-15);
        assert!(y[2].abs() < 1e-15 && y[3].abs() < 1e-15);
        // Already triangular: the identity.
        let (v, beta, alpha) = householder(&[1.0, 2.0, 0.0, 0.0], 1);
        assert_eq!((v, beta, alpha), ([0.0; 4], 0.0, 2.0));
    }

    #[test]
    fn q_is_orthogonal_and_qt_undoes_it() {
        let mut q = Reflectors::<4, 4>::new();
        for (j, x) in [[1.0, 2.0, 3.0, 4.0], [0.0, -1.0, 0.5, 2.0]]
            .iter()
            .enumerate()
        {
            let (v, b, _) = householder(x, j);
            q.push(&v, b);
        }
        let cols: [[f64; 4]; 4] = core::array::from_fn(|c| q.column(c));
        for a in 0..4 {
            for b in 0..4 {
                let expect = if a == b { 1.0 } else { 0.0 };
                assert!((dot(&cols[a], &cols[b]) - expect).abs() < 1e-15);
            }
        }
        let mut x = [0.3, -1.0, 2.0, 0.7];
        let x0 = x;
        q.apply_q(&mut x);
        q.apply_qt(&mut x);
        assert!(x.iter().zip(&x0).all(|(a, b)| (a - b).abs() < 1e-15));
    }

    /// `apply_q_and_null` (with its shortcut for the first reflection)
    /// agrees with `Q x` and the columns of `Q` formed one by one, also
    /// with no reflector at all.
    #[test]
    fn q_and_null_columns_match_q() {
        let mut q = Reflectors::<5, 5>::new();
        let x0 = [0.3, -1.0, 2.0, 0.7, -0.4];
        let mut out = [[9.0; 5]; 5];
        let mut x = x0;
        q.apply_q_and_null(&mut x, 4, &mut out);
        assert_eq!(x, x0);
        for (c, col) in out.iter().enumerate().take(4) {
            assert_eq!(*col, unit::<5>(c));
        }
        assert_eq!(out[4], [9.0; 5], "columns beyond free − rank untouched");
        for (j, v) in [[1.0, 2.0, 3.0, 4.0, 5.0], [0.0, -1.0, 0.5, 2.0, 1.0]]
            .iter()
            .enumerate()
        {
            let (v, b, _) = householder(v, j);
            q.push(&v, b);
        }
        let mut x = x0;
        q.apply_q_and_null(&mut x, 5, &mut out);
        let mut expect = x0;
        q.apply_q(&mut expect);
        assert!(x.iter().zip(&expect).all(|(a, b)| (a - b).abs() < 1e-15));
        for (c, got) in out.iter().enumerate().take(3) {
            let col = q.column(c + 2);
            assert!(got.iter().zip(&col).all(|(a, b)| (a - b).abs() < 1e-15));
        }
    }
}
