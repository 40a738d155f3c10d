//! Minimum and maximum of two f64 as one comparison and a select, for the per-step
//! loops. `f64::min` and `f64::max` ignore a NaN operand, a rule that wasm's own
//! `f64.min` and `f64.max` do not follow, so in wasm each is a call to a library
//! function; these compile to a compare and a select on every target, and give the
//! same value as `f64::min` and `f64::max` whenever `b` is not NaN (for a NaN `a`
//! they give `b`, as those do).

/// The smaller of `a` and `b` (`b` when they are equal or `a` is NaN).
#[inline(always)]
pub fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The larger of `a` and `b` (`b` when they are equal or `a` is NaN).
#[inline(always)]
pub fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The selects against `f64::min` and `f64::max` on ordered pairs, equal pairs
    /// and a NaN first operand (the only cases the solver passes).
    #[test]
    fn selects_agree_with_the_standard_min_and_max() {
        let xs = [-2.5, -1.0, -0.0, 0.0, 1e-300, 0.5, 3.0, f64::INFINITY];
        for &a in &xs {
            for &b in &xs {
                assert_eq!(min(a, b).to_bits(), a.min(b).to_bits(), "min({a}, {b})");
                assert_eq!(max(a, b).to_bits(), a.max(b).to_bits(), "max({a}, {b})");
            }
            assert_eq!(min(f64::NAN, a).to_bits(), a.to_bits());
            assert_eq!(max(f64::NAN, a).to_bits(), a.to_bits());
        }
    }
}
