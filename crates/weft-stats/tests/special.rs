//! The incomplete gamma function against chi-square table values and against reference
//! values computed with mpmath at 40 digits (an independent implementation).

// Reference values are quoted to the digits mpmath gave, beyond f64 on purpose.
#![allow(clippy::excessive_precision)]

use weft_stats::special::{chi2_cdf, chi2_sf, gamma_p, gamma_q, ln_gamma};

/// (x, dof, cdf, sf), from mpmath `gammainc(k/2, ..., regularized=True)` at 40 digits.
const TABLE: &[(f64, f64, f64, f64)] = &[
    (
        3.841458820694124,
        1.0,
        0.949_999_999_999_999_94,
        0.050_000_000_000_000_057,
    ),
    (
        18.307038053275146,
        10.0,
        0.949_999_999_999_999_99,
        0.050_000_000_000_000_007,
    ),
    (
        6.634896601021214,
        1.0,
        0.989_999_999_999_999_99,
        0.010_000_000_000_000_009,
    ),
    (0.5, 1.0, 0.520_499_877_813_046_54, 0.479_500_122_186_953_46),
    (
        0.01,
        3.0,
        2.651_650_586_556_098_4e-4,
        0.999_734_834_941_344_39,
    ),
    (
        1.0,
        7.0,
        5.171_463_483_484_517_7e-3,
        0.994_828_536_516_515_48,
    ),
    (40.0, 5.0, 0.999_999_850_663_21, 1.493_367_900_050_395_2e-7),
    (120.0, 10.0, 1.0, 5.060_046_065_842_574e-21),
    (
        450.0,
        500.0,
        0.053_059_687_228_058_055,
        0.946_940_312_771_941_95,
    ),
    (
        500.0,
        500.0,
        0.508_410_626_968_990_96,
        0.491_589_373_031_009_04,
    ),
    (
        552.0747,
        500.0,
        0.946_706_363_354_685_4,
        0.053_293_636_645_314_605,
    ),
    (
        576.4928,
        500.0,
        0.989_999_990_405_412_08,
        0.010_000_009_594_587_922,
    ),
    (
        700.0,
        500.0,
        0.999_999_992_271_007_89,
        7.728_992_111_216_763_4e-9,
    ),
    (1890.0, 1890.0, 0.504_325_889_821_733, 0.495_674_110_178_267),
    (
        2000.0,
        1890.0,
        0.961_332_658_726_027_29,
        0.038_667_341_273_972_713,
    ),
    (
        2200.0,
        1890.0,
        0.999_999_210_148_380_48,
        7.898_516_195_225_449e-7,
    ),
];

fn rel_err(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / b.abs() }
}

#[test]
fn chi2_cdf_and_sf_match_reference_values() {
    for &(x, k, cdf, sf) in TABLE {
        let (c, s) = (chi2_cdf(x, k), chi2_sf(x, k));
        assert!(
            rel_err(c, cdf) < 1e-11,
            "cdf(x={x}, k={k}) = {c:e}, want {cdf:e}"
        );
        assert!(
            rel_err(s, sf) < 1e-10,
            "sf(x={x}, k={k}) = {s:e}, want {sf:e}"
        );
    }
}

#[test]
fn textbook_quantiles() {
    // The 95% points of the chi-square table for 1 and 10 degrees of freedom
    assert!((chi2_cdf(3.84, 1.0) - 0.95).abs() < 1e-3);
    assert!((chi2_cdf(18.307, 10.0) - 0.95).abs() < 1e-5);
}

#[test]
fn even_dof_matches_poisson_sum() {
    // For integer a: Q(a, x) = e^-x sum_{j < a} x^j / j!, summed in logs (k = 500, 2000)
    for &(a, x) in &[
        (250usize, 200.0f64),
        (250, 250.0),
        (250, 300.0),
        (1000, 1030.0),
    ] {
        let mut log_term = -x; // j = 0
        let mut terms = vec![log_term];
        for j in 1..a {
            log_term += x.ln() - (j as f64).ln();
            terms.push(log_term);
        }
        let m = terms.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let q = m.exp() * terms.iter().map(|t| (t - m).exp()).sum::<f64>();
        let got = gamma_q(a as f64, x);
        assert!(rel_err(got, q) < 1e-10, "Q({a}, {x}) = {got:e}, want {q:e}");
        assert!((gamma_p(a as f64, x) + got - 1.0).abs() < 1e-12);
    }
}

#[test]
fn ln_gamma_large_and_small_arguments() {
    assert!(rel_err(ln_gamma(1e5), 1_051_287.708_973_656_9) < 1e-14);
    assert!(rel_err(ln_gamma(945.5), 5_530.288_650_923_083_7) < 1e-14);
    assert!(rel_err(ln_gamma(1e-3), 6.907_178_885_383_853_7) < 1e-13);
}

#[test]
fn extreme_arguments_stay_finite() {
    assert_eq!(chi2_cdf(1e-3, 2000.0), 0.0);
    assert_eq!(chi2_sf(1e-3, 2000.0), 1.0);
    assert_eq!(chi2_sf(1e6, 10.0), 0.0);
    assert_eq!(chi2_sf(0.0, 10.0), 1.0);
    assert_eq!(chi2_cdf(f64::INFINITY, 10.0), 1.0);
    let p = chi2_sf(3000.0, 1890.0);
    assert!(p > 0.0 && p < 1e-30, "{p:e}");
}
