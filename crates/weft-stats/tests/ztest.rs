//! z-tests and running statistics on Monte Carlo estimates with closed-form answers,
//! with negative controls. Seeded; 4 sigma (two-sided false-alarm rate ~6e-5 per check).

use std::f64::consts::PI;

use weft_stats::{Pcg32, RunningStats, compare_estimates, compare_to_known};

/// Uniform-hemisphere estimate of the integral of cos^n(theta) over the hemisphere,
/// which is 2 pi / (n + 1).
fn uniform_estimate(n: i32, count: usize, seed: u64) -> RunningStats {
    let mut rng = Pcg32::new(seed);
    (0..count)
        .map(|_| {
            let z = rng.next_f64();
            z.powi(n) * 2.0 * PI
        })
        .collect()
}

/// The same integral by cosine-weighted sampling (pdf z / pi): estimator pi z^(n-1).
fn cosine_estimate(n: i32, count: usize, seed: u64) -> RunningStats {
    let mut rng = Pcg32::new(seed);
    (0..count)
        .map(|_| {
            let z = (1.0 - rng.next_f64()).sqrt();
            PI * z.powi(n - 1)
        })
        .collect()
}

#[test]
fn estimate_matches_closed_form() {
    let s = uniform_estimate(3, 100_000, 1);
    let z = s.compare_to_known(2.0 * PI / 4.0, 4.0);
    println!("{z}");
    assert!(z.agrees, "{z}");
    let z = compare_to_known(s.mean(), s.std_error(), 2.0 * PI / 4.0, 4.0);
    assert!(z.agrees, "{z}");
}

#[test]
fn two_strategies_agree_and_importance_sampling_has_lower_variance() {
    let a = uniform_estimate(2, 100_000, 2);
    let b = cosine_estimate(2, 100_000, 3);
    let z = a.compare(&b, 4.0);
    assert!(z.agrees, "{z}");
    let z = compare_estimates(a.mean(), a.std_error(), b.mean(), b.std_error(), 4.0);
    assert!(z.agrees, "{z}");
    assert!(b.variance() < a.variance());
}

#[test]
fn wrong_known_value_is_rejected() {
    // 2% off: far beyond the ~0.3% standard error of 100 000 samples
    let s = uniform_estimate(3, 100_000, 4);
    let z = s.compare_to_known(1.02 * 2.0 * PI / 4.0, 4.0);
    assert!(!z.agrees, "{z}");
    assert!(z.to_string().contains("DISAGREE"));
}

#[test]
fn biased_estimator_is_rejected() {
    let a = uniform_estimate(2, 100_000, 5);
    let mut rng = Pcg32::new(6);
    // Cosine sampling with a weight 5% too low
    let b: RunningStats = (0..100_000)
        .map(|_| {
            let z = (1.0 - rng.next_f64()).sqrt();
            0.95 * PI * z
        })
        .collect();
    assert!(!a.compare(&b, 4.0).agrees, "{}", a.compare(&b, 4.0));
}
