//! z-tests: do two estimates, or an estimate and a known value, agree within their
//! standard errors?

use std::fmt;

use crate::RunningStats;

/// The outcome of comparing an estimate against another estimate or a known value.
///
/// Its [`Display`](fmt::Display) states both values, their errors, z and the verdict,
/// so a test can `assert!(z.agrees, "{z}")`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZTest {
    /// The first estimate.
    pub a: f64,
    /// Standard error of `a`.
    pub se_a: f64,
    /// The second estimate, or the known value.
    pub b: f64,
    /// Standard error of `b` (0 for a known value).
    pub se_b: f64,
    /// `(a - b) / sqrt(se_a^2 + se_b^2)`. If both errors are zero: 0 when `a == b`,
    /// otherwise infinite with the sign of `a - b`. NaN if any input is NaN.
    pub z: f64,
    /// The tolerance in standard errors the comparison used.
    pub k: f64,
    /// Whether `|z| <= k` (false if z is NaN).
    pub agrees: bool,
}

impl ZTest {
    fn new(a: f64, se_a: f64, b: f64, se_b: f64, k: f64) -> Self {
        let se = se_a.hypot(se_b);
        let diff = a - b;
        let z = if se > 0.0 {
            diff / se
        } else if diff == 0.0 {
            0.0
        } else {
            diff.signum() * f64::INFINITY
        };
        Self {
            a,
            se_a,
            b,
            se_b,
            z,
            k,
            agrees: z.abs() <= k,
        }
    }
}

impl fmt::Display for ZTest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = if self.agrees { "agree" } else { "DISAGREE" };
        write!(
            f,
            "{:.6e} +- {:.3e} vs {:.6e} +- {:.3e}: z = {:.3}, {verdict} within {} sigma",
            self.a, self.se_a, self.b, self.se_b, self.z, self.k
        )
    }
}

/// Whether two independent estimates `a` and `b` with standard errors `se_a` and
/// `se_b` agree within `k` standard errors of their difference.
///
/// ```
/// let z = weft_stats::compare_estimates(1.02, 0.01, 1.0, 0.01, 4.0);
/// assert!(z.agrees, "{z}");
/// ```
pub fn compare_estimates(a: f64, se_a: f64, b: f64, se_b: f64, k: f64) -> ZTest {
    ZTest::new(a, se_a, b, se_b, k)
}

/// Whether an `estimate` with standard error `se` agrees with a `known` (exact) value
/// within `k` standard errors.
///
/// ```
/// let z = weft_stats::compare_to_known(0.51, 0.005, 0.5, 4.0);
/// assert!(z.agrees, "{z}");
/// ```
pub fn compare_to_known(estimate: f64, se: f64, known: f64, k: f64) -> ZTest {
    ZTest::new(estimate, se, known, 0.0, k)
}

impl RunningStats {
    /// [`compare_estimates`] of this mean and another accumulator's, with their
    /// standard errors of the mean.
    pub fn compare(&self, other: &RunningStats, k: f64) -> ZTest {
        compare_estimates(
            self.mean(),
            self.std_error(),
            other.mean(),
            other.std_error(),
            k,
        )
    }

    /// [`compare_to_known`] of this mean, with its standard error of the mean.
    pub fn compare_to_known(&self, known: f64, k: f64) -> ZTest {
        compare_to_known(self.mean(), self.std_error(), known, k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_values() {
        let z = compare_estimates(1.0, 0.3, 1.5, 0.4, 2.0);
        assert!((z.z + 1.0).abs() < 1e-15);
        assert!(z.agrees);
        let z = compare_to_known(1.0, 0.1, 1.5, 4.0);
        assert!((z.z + 5.0).abs() < 1e-12);
        assert!(!z.agrees);
        assert!(z.to_string().contains("DISAGREE"));
    }

    #[test]
    fn zero_errors() {
        assert!(compare_to_known(2.0, 0.0, 2.0, 3.0).agrees);
        let z = compare_to_known(2.0, 0.0, 2.5, 3.0);
        assert_eq!(z.z, f64::NEG_INFINITY);
        assert!(!z.agrees);
        assert!(!compare_to_known(f64::NAN, 1.0, 0.0, 3.0).agrees);
    }
}
