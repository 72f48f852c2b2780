//! Finiteness checks on every tick's inputs and results, without a branch
//! per element.

/// Whether every element is finite: `x − x` is 0 for a finite `x` and NaN
/// otherwise, and a NaN survives the sum.
#[allow(clippy::eq_op)] // x − x: 0 or NaN, on purpose
#[inline(always)] // unrolled for the fixed lengths it is called with
pub(crate) fn all_finite(x: &[f64]) -> bool {
    let mut acc = [0.0f64; 2];
    for (k, &v) in x.iter().enumerate() {
        acc[k % 2] += v - v;
    }
    acc[0] + acc[1] == 0.0
}

/// The index of the first NaN or infinite element, if any.
#[inline(always)]
pub(crate) fn first_non_finite(x: &[f64]) -> Option<usize> {
    if all_finite(x) { None } else { position(x) }
}

#[cold]
fn position(x: &[f64]) -> Option<usize> {
    x.iter().position(|v| !v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_first_bad_element() {
        assert_eq!(first_non_finite(&[1.0, -2.0, 0.0]), None);
        assert_eq!(first_non_finite(&[]), None);
        assert_eq!(first_non_finite(&[1.0, f64::INFINITY, f64::NAN]), Some(1));
        assert_eq!(first_non_finite(&[f64::NEG_INFINITY]), Some(0));
        assert!(!all_finite(&[0.0, 0.0, 0.0, f64::NAN]));
        assert!(all_finite(&[f64::MAX, -f64::MAX, f64::MIN_POSITIVE]));
    }
}
