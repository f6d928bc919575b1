//! `f64::max` / `f64::min` written as compare-and-select, for the loops over lanes.
//!
//! With rustc 1.95.0, the vectorised `f64::max` reductions of the batched balancing
//! (`balance_soa`), compiled for AVX-512 at 4 or 8 lanes, gave a row maximum of 0 for a
//! row whose largest entry was 1.03 on one adversarial matrix, so that lane was balanced
//! differently from the AVX2 and baseline builds (and its eigenvalues differed in the last
//! bit). Only the optimised build did so, at opt-level 2 and 3, not in a debug build. The
//! same loop written with these selects agrees on every build and lane count
//! (`kernel::eig::batch::tests::agrees_with_scalar_adversarial` in release mode).
//!
//! The values are those of `f64::max` / `f64::min` (IEEE maxNum / minNum): a NaN operand
//! gives the other operand. Only where the operands compare equal with different signs of
//! zero may the result's sign differ, and no caller compares values that can be `-0.0`
//! (absolute values, sums of squares).

/// `a.max(b)` as a select.
#[inline(always)]
pub fn fmax(a: f64, b: f64) -> f64 {
    if a > b || b.is_nan() {
        a
    } else {
        b
    }
}

/// `a.min(b)` as a select.
#[inline(always)]
pub fn fmin(a: f64, b: f64) -> f64 {
    if a < b || b.is_nan() {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_values_as_std() {
        let v = [
            0.0,
            1.0,
            -1.0,
            2.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            1e300,
        ];
        for &a in &v {
            for &b in &v {
                let (x, y) = (fmax(a, b), a.max(b));
                assert!(
                    x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                    "{a} {b}"
                );
                let (x, y) = (fmin(a, b), a.min(b));
                assert!(
                    x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                    "{a} {b}"
                );
            }
        }
    }
}
