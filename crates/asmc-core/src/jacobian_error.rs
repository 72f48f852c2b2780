//! Jacobian error injection, eq. (45), for the robustness experiment §7.4:
//! `Jn,e = Jn + je S ∘ |Jn|`, with `S` a fixed 6 × 7 matrix of ±1 and `je`
//! the relative error.
//!
//! The printed `S` is legible only in its first three rows
//! (`[−1 −1 −1 1 1 −1 −1]`, `[−1 1 1 −1 1 1 1]`, `[1 −1 −1 1 −1 −1 1]`);
//! rows 4–6 are our choice, fixed once here ([`JACOBIAN_ERROR_SIGNS`]).
//! Because they are a choice, [`signs`] draws them other ways too (the
//! config key `jacobian_error_signs`): the print's own tokens read two
//! ways, and at random, so that a result can be shown not to hang on
//! them. For arms with other than 7 joints, column `j` uses column
//! `j mod 7` of `S`.
//!
//! **The print's rows 4–6.** The extracted text of eq. (45) holds, after
//! rows 1–3, 20 legible signs in four runs: `1 1 1 −1 1 −1`,
//! `1 1 −1 1 1 −1`, `1 1 1 −1`, `1 1 1 −1` (6 negative) — one short of
//! the 21 that rows 4–6 need, and the runs do not split into rows of 7.
//! Read in order, rows 4 and 5 are the first two runs with one sign
//! missing each, and row 6 takes seven of the last eight; the eighth, a
//! −1, ends row 4 or row 5 and the other row's missing sign is unknown
//! (taken as +1). [`PRINT_READINGS`] are those two readings.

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

/// Rows 4–6 of `S` read from the print two ways (see the module's
/// docs): the leftover −1 ends row 4 (reading 1) or row 5 (reading 2);
/// the other row's unknown 7th sign is +1.
pub const PRINT_READINGS: [[[f64; 7]; 3]; 2] = [
    [
        [1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0],
        [1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0],
        [1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0],
    ],
    [
        [1.0, 1.0, 1.0, -1.0, 1.0, -1.0, 1.0],
        [1.0, 1.0, -1.0, 1.0, 1.0, -1.0, -1.0],
        [1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0],
    ],
];

/// `S` of eq. (45) drawn way `draw` (config key `jacobian_error_signs`):
/// rows 1–3 always as printed; rows 4–6
///
/// - `0`: asmc's fixed rows, [`JACOBIAN_ERROR_SIGNS`] (the default);
/// - `1`, `2`: the print read two ways, [`PRINT_READINGS`];
/// - `3` and above: ±1 at random, the same for the same `draw` on every
///   machine (SplitMix64 seeded with `draw`).
///
/// ```
/// use asmc_core::jacobian_error::{signs, JACOBIAN_ERROR_SIGNS};
/// assert_eq!(signs(0), JACOBIAN_ERROR_SIGNS);
/// assert_eq!(signs(7)[..3], JACOBIAN_ERROR_SIGNS[..3]); // rows 1–3 as printed
/// assert_eq!(signs(7), signs(7));
/// assert_ne!(signs(7)[3..], signs(8)[3..]);
/// ```
pub fn signs(draw: u32) -> [[f64; 7]; 6] {
    let mut s = JACOBIAN_ERROR_SIGNS;
    match draw {
        0 => {}
        1 | 2 => s[3..].copy_from_slice(&PRINT_READINGS[draw as usize - 1]),
        _ => {
            let mut state = u64::from(draw);
            for row in &mut s[3..] {
                for x in row.iter_mut() {
                    *x = if splitmix64(&mut state) >> 63 == 1 {
                        1.0
                    } else {
                        -1.0
                    };
                }
            }
        }
    }
    s
}

/// SplitMix64 (Steele, Lea & Flood 2014): one step.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `Jn + je S ∘ |Jn|`, eq. (45), with asmc's `S` ([`JACOBIAN_ERROR_SIGNS`]);
/// [`with_jacobian_error_signs`] takes another.: every element is scaled by `1 ± je`, so the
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
    with_jacobian_error_signs(jn, je, &JACOBIAN_ERROR_SIGNS)
}

/// `Jn + je S ∘ |Jn|`, eq. (45), with `S` given (for example [`signs`]).
pub fn with_jacobian_error_signs<const N: usize>(
    jn: &SMatrix<f64, 6, N>,
    je: f64,
    s: &[[f64; 7]; 6],
) -> SMatrix<f64, 6, N> {
    SMatrix::from_fn(|i, j| {
        let x = jn[(i, j)];
        x + je * s[i][j % 7] * libm::fabs(x)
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

    #[test]
    fn every_draw_is_signs_with_the_printed_rows() {
        let printed = &JACOBIAN_ERROR_SIGNS[..3];
        let mut seen = std::collections::BTreeSet::new();
        for draw in 0..40 {
            let s = signs(draw);
            assert_eq!(&s[..3], printed, "draw {draw}");
            assert!(s.iter().flatten().all(|x| x.abs() == 1.0), "draw {draw}");
            seen.insert(format!("{:?}", &s[3..]));
        }
        assert_eq!(seen.len(), 40, "every draw gives other rows 4–6");
        // Random draws are balanced: about half of their 21 signs negative.
        let negative = (3..403)
            .flat_map(|d| signs(d)[3..].concat())
            .filter(|x| *x < 0.0)
            .count();
        assert!((3800..4600).contains(&negative), "{negative} of 8400");
    }

    #[test]
    fn the_print_readings_hold_its_20_legible_signs_in_order() {
        // The four runs of the extraction (module docs), in reading order.
        let legible: [f64; 20] = [
            1.0, 1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0, -1.0,
            1.0, 1.0, 1.0, -1.0,
        ];
        for (k, rows) in PRINT_READINGS.iter().enumerate() {
            // Reading 1 drops the unknown 7th sign of row 5, reading 2 that of row 4.
            let unknown = if k == 0 { 13 } else { 6 };
            let mut kept: Vec<f64> = rows.concat();
            let leftover = kept.remove(unknown);
            assert_eq!(leftover, 1.0);
            // Row 6 took seven of the last eight; the eighth (−1) ends row 4 or 5.
            let moved = kept.remove(if k == 0 { 6 } else { 12 });
            kept.push(moved);
            assert_eq!(kept, legible, "reading {}", k + 1);
        }
    }
}
