//! The harness's p-values are calibrated: over many independent runs of a correct
//! sampler they are uniform on [0, 1], so the significance level means what it says
//! (neither too many false alarms nor a test too lenient to ever fail). Seeded.

use std::f64::consts::{PI, TAU};

use weft_stats::{ChiSquareTest, Pcg32};

/// Kolmogorov-Smirnov distance of `p` (sorted in place) from the uniform distribution.
fn ks_uniform(p: &mut [f64]) -> f64 {
    p.sort_by(f64::total_cmp);
    let n = p.len() as f64;
    p.iter()
        .enumerate()
        .map(|(i, &x)| (x - i as f64 / n).abs().max(((i + 1) as f64 / n - x).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn sphere_p_values_are_uniform() {
    let runs = 200;
    let mut p: Vec<f64> = (0..runs)
        .map(|seed| {
            let test = ChiSquareTest {
                resolution: (9, 17),
                sample_count: 20_000,
                seed,
                ..Default::default()
            };
            // Cosine hemisphere: the lower half pools away, the horizon row is split
            let r = test.run_sphere(
                |rng: &mut Pcg32| {
                    let (u1, u2) = (rng.next_f64(), rng.next_f64());
                    let (r, phi) = (u1.sqrt(), TAU * u2);
                    Some([r * phi.cos(), r * phi.sin(), (1.0 - u1).sqrt()])
                },
                |d| d[2].max(0.0) / PI,
            );
            r.p_value
        })
        .collect();
    let below = p.iter().filter(|&&x| x < 0.1).count();
    let d = ks_uniform(&mut p);
    println!("KS distance {d:.3}, {below} of {runs} below 0.1");
    // KS critical value at 1% for n = 200: 1.628 / sqrt(200) = 0.115
    assert!(
        d < 0.115,
        "KS distance {d:.3} of {runs} p-values from uniform"
    );
    // Binomial(200, 0.1): mean 20, sd 4.2; 1% two-sided band ~ [9, 31]
    assert!(
        (9..=31).contains(&below),
        "{below} of {runs} p-values below 0.1"
    );
}

#[test]
fn square_p_values_are_uniform() {
    let runs = 200;
    let mut p: Vec<f64> = (0..runs)
        .map(|seed| {
            let test = ChiSquareTest {
                resolution: (10, 10),
                sample_count: 20_000,
                seed: 1000 + seed,
                ..Default::default()
            };
            // Density 2u on the square: u = sqrt(xi)
            let r = test.run_square(
                |rng: &mut Pcg32| Some([rng.next_f64().sqrt(), rng.next_f64()]),
                |p| 2.0 * p[0],
            );
            r.p_value
        })
        .collect();
    let below = p.iter().filter(|&&x| x < 0.1).count();
    let d = ks_uniform(&mut p);
    println!("KS distance {d:.3}, {below} of {runs} below 0.1");
    assert!(
        d < 0.115,
        "KS distance {d:.3} of {runs} p-values from uniform"
    );
    assert!(
        (9..=31).contains(&below),
        "{below} of {runs} p-values below 0.1"
    );
}
