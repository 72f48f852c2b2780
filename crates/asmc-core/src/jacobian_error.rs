//! Jacobian error injection, eq. (45), for the robustness experiment §7.4:
//! `Jn,e = Jn + je S ∘ |Jn|`, with `S` a fixed 6 × 7 matrix of ±1 and `je`
//! the relative error.
//!
//! The printed `S` is legible only in its first three rows
//! (`[−1 −1 −1 1 1 −1 −1]`, `[−1 1 1 −1 1 1 1]`, `[1 −1 −1 1 −1 −1 1]`);
//! rows 4–6 are our choice, fixed once here. For arms with other than 7
//! joints, column `j` uses column `j mod 7` of `S`.

use nalgebra::SMatrix;

/// `S` of eq. (45): rows 1–3 as printed, rows 4–6 fixed by asmc.
pub const JACOBIAN_ERROR_SIGNS: [[f64; 7]; 6] = [
    [-1.0, -1.0, -1.0, 1.0, 1.0, -1.0, -1.0],
    [-1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0],
    [1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0, -1.0, -1.0, 1.0, -1.0],
];

/// `Jn + je S ∘ |Jn|`, eq. (45): every element is scaled by `1 ± je`, so the
/// error is `je` relative, element by element (`je = 0.04` is 4 %).
///
/// ```
/// use asmc_core::jacobian_error::with_jacobian_error;
/// use nalgebra::SMatrix;
/// let jn = SMatrix::<f64, 6, 7>::from_element(2.0);
/// let e = with_jacobian_error(&jn, 0.05);
/// assert_eq!(e[(0, 0)], 2.0 * 0.95); // S₁₁ = −1
/// assert_eq!(e[(0, 3)], 2.0 * 1.05); // S₁₄ = +1
/// ```
pub fn with_jacobian_error<const N: usize>(jn: &SMatrix<f64, 6, N>, je: f64) -> SMatrix<f64, 6, N> {
    SMatrix::from_fn(|i, j| {
        let x = jn[(i, j)];
        x + je * JACOBIAN_ERROR_SIGNS[i][j % 7] * libm::fabs(x)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_relative_and_signed_by_s() {
        let jn = SMatrix::<f64, 6, 7>::from_fn(|i, j| (i as f64 - 2.5) * (j as f64 + 1.0));
        let e = with_jacobian_error(&jn, 0.15);
        for i in 0..6 {
            for j in 0..7 {
                let rel = (e[(i, j)] - jn[(i, j)]) / jn[(i, j)].abs();
                assert!((rel - 0.15 * JACOBIAN_ERROR_SIGNS[i][j]).abs() < 1e-12);
            }
        }
        assert_eq!(with_jacobian_error(&jn, 0.0), jn);
    }
}
