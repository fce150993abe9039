//! Special functions for p-values: the log-gamma function and the regularised incomplete
//! gamma functions, in f64.
//!
//! The incomplete gamma functions follow the classic split (Numerical Recipes, section
//! 6.2): the power series for `P(a, x)` when `x < a + 1`, and the continued fraction for
//! `Q(a, x)` (evaluated with the modified Lentz method) otherwise, so that whichever of
//! `P` and `Q` is small is computed directly and never as `1 - (something near 1)`.

/// Relative accuracy at which the series and the continued fraction stop.
const EPS: f64 = 1e-16;
/// Smallest representable magnitude used to avoid division by zero in Lentz's method.
const TINY: f64 = 1e-300;
/// Iteration cap. Both expansions need O(sqrt(a)) terms near `x = a`, so this covers
/// chi-square degrees of freedom far beyond any histogram.
const MAX_ITER: usize = 100_000;

/// Lanczos approximation coefficients for g = 7, n = 9 (relative error ~1e-15).
const LANCZOS_G: f64 = 7.0;
const LANCZOS: [f64; 9] = [
    0.999_999_999_999_809_9,
    676.520_368_121_885_1,
    -1_259.139_216_722_402_8,
    771.323_428_777_653_1,
    -176.615_029_162_140_6,
    12.507_343_278_686_905,
    -0.138_571_095_265_720_12,
    9.984_369_578_019_572e-6,
    1.505_632_735_149_311_6e-7,
];

/// The natural logarithm of the gamma function, `ln Γ(x)`, for `x > 0`.
///
/// Returns NaN for `x <= 0` or NaN input, and infinity for infinite `x`.
pub fn ln_gamma(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x.is_infinite() {
        return f64::INFINITY;
    }
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 - x) = π / sin(πx); keeps the Lanczos sum accurate
        let s = (std::f64::consts::PI * x).sin();
        return std::f64::consts::PI.ln() - s.ln() - ln_gamma(1.0 - x);
    }
    let z = x - 1.0;
    let mut sum = LANCZOS[0];
    for (i, &c) in LANCZOS.iter().enumerate().skip(1) {
        sum += c / (z + i as f64);
    }
    let t = z + LANCZOS_G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (z + 0.5) * t.ln() - t + sum.ln()
}

/// `ln(x^a e^-x / Γ(a))`, the common prefactor of both expansions.
fn ln_prefactor(a: f64, x: f64) -> f64 {
    a * x.ln() - x - ln_gamma(a)
}

/// Series for `P(a, x)`; converges quickly for `x < a + 1`.
fn gamma_p_series(a: f64, x: f64) -> f64 {
    let mut ap = a;
    let mut term = 1.0 / a;
    let mut sum = term;
    for _ in 0..MAX_ITER {
        ap += 1.0;
        term *= x / ap;
        sum += term;
        if term.abs() < sum.abs() * EPS {
            break;
        }
    }
    (sum.ln() + ln_prefactor(a, x)).exp()
}

/// Continued fraction for `Q(a, x)` (modified Lentz); converges quickly for `x >= a + 1`.
fn gamma_q_continued_fraction(a: f64, x: f64) -> f64 {
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..=MAX_ITER {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < TINY {
            d = TINY;
        }
        c = b + an / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < EPS {
            break;
        }
    }
    (h.ln() + ln_prefactor(a, x)).exp()
}

/// The regularised lower incomplete gamma function `P(a, x) = γ(a, x) / Γ(a)`,
/// for `a > 0`, `x >= 0`. Returns NaN outside that domain.
///
/// `P(k/2, x/2)` is the chi-square cumulative distribution function with `k` degrees of
/// freedom (see [`chi2_cdf`]).
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if a.is_nan() || x.is_nan() || a <= 0.0 || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return 0.0;
    }
    if x.is_infinite() {
        return 1.0;
    }
    if x < a + 1.0 {
        gamma_p_series(a, x).min(1.0)
    } else {
        (1.0 - gamma_q_continued_fraction(a, x)).max(0.0)
    }
}

/// The regularised upper incomplete gamma function `Q(a, x) = 1 - P(a, x)`,
/// for `a > 0`, `x >= 0`, accurate in relative terms when it is small (far tails).
/// Returns NaN outside that domain.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if a.is_nan() || x.is_nan() || a <= 0.0 || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return 1.0;
    }
    if x.is_infinite() {
        return 0.0;
    }
    if x < a + 1.0 {
        (1.0 - gamma_p_series(a, x)).max(0.0)
    } else {
        gamma_q_continued_fraction(a, x).min(1.0)
    }
}

/// The chi-square cumulative distribution function: probability that a chi-square
/// variable with `dof` degrees of freedom is at most `x`. `dof` must be positive.
pub fn chi2_cdf(x: f64, dof: f64) -> f64 {
    if x <= 0.0 {
        return if x.is_nan() { f64::NAN } else { 0.0 };
    }
    gamma_p(0.5 * dof, 0.5 * x)
}

/// The chi-square survival function (the p-value of a statistic `x`): probability that a
/// chi-square variable with `dof` degrees of freedom exceeds `x`. `dof` must be positive.
pub fn chi2_sf(x: f64, dof: f64) -> f64 {
    if x <= 0.0 {
        return if x.is_nan() { f64::NAN } else { 1.0 };
    }
    gamma_q(0.5 * dof, 0.5 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn ln_gamma_matches_factorials_and_half_integers() {
        let mut fact = 1.0f64;
        for n in 1..30 {
            // Γ(n) = (n-1)!
            assert!(close(ln_gamma(n as f64), fact.ln(), 1e-13) || fact == 1.0);
            fact *= n as f64;
        }
        assert!(ln_gamma(1.0).abs() < 1e-14);
        assert!(ln_gamma(2.0).abs() < 1e-14);
        // Γ(1/2) = sqrt(π)
        assert!(close(ln_gamma(0.5), 0.5 * std::f64::consts::PI.ln(), 1e-14));
        // Γ(0.1) = 9.513507698668731836...
        assert!(close(ln_gamma(0.1), 9.513_507_698_668_732_f64.ln(), 1e-14));
        assert!(ln_gamma(0.0).is_nan());
        assert!(ln_gamma(-1.0).is_nan());
    }

    #[test]
    fn incomplete_gamma_identities() {
        // P(1, x) = 1 - e^-x
        for x in [0.01f64, 0.5, 1.0, 2.0, 10.0, 50.0] {
            assert!(close(gamma_p(1.0, x), 1.0 - (-x).exp(), 1e-14), "x={x}");
            assert!(close(gamma_q(1.0, x), (-x).exp(), 1e-13), "x={x}");
        }
        for &(a, x) in &[
            (0.5, 0.3),
            (3.0, 2.0),
            (3.0, 7.0),
            (250.0, 240.0),
            (250.0, 270.0),
        ] {
            assert!((gamma_p(a, x) + gamma_q(a, x) - 1.0).abs() < 1e-13);
        }
        assert_eq!(gamma_p(2.0, 0.0), 0.0);
        assert_eq!(gamma_q(2.0, 0.0), 1.0);
        assert!(gamma_p(0.0, 1.0).is_nan());
        assert!(gamma_q(1.0, -1.0).is_nan());
    }
}
