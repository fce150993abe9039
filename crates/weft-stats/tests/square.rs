//! The unit-square chi-square harness (used for environment-map sampling) on densities
//! with known samplers: passes on the right pdf, fails on wrong ones. Seeded;
//! significance 1%, Sidak-corrected over the passing tests of this file.

use weft_stats::{ChiSquareTest, Pcg32};

const TESTS: u32 = 3;

fn config(seed: u64) -> ChiSquareTest {
    ChiSquareTest {
        seed,
        resolution: (24, 16),
        test_count: TESTS,
        ..Default::default()
    }
}

/// Inverse CDF of the linear density `(1 - s) + s * 2x` on [0, 1] (slope parameter
/// `s` in [-1, 1]), which integrates to one.
fn sample_linear(s: f64, xi: f64) -> f64 {
    if s.abs() < 1e-9 {
        return xi;
    }
    // CDF: (1 - s) x + s x^2 = xi
    let a = s;
    let b = 1.0 - s;
    (-b + (b * b + 4.0 * a * xi).sqrt()) / (2.0 * a)
}

fn linear_pdf(s: f64, x: f64) -> f64 {
    (1.0 - s) + s * 2.0 * x
}

/// A separable linear density: slope 0.8 in u, -0.5 in v.
fn separable_sampler(rng: &mut Pcg32) -> Option<(f32, f32)> {
    let u = sample_linear(0.8, rng.next_f64());
    let v = sample_linear(-0.5, rng.next_f64());
    Some((u as f32, v as f32))
}

fn separable_pdf(p: [f64; 2]) -> f64 {
    linear_pdf(0.8, p[0]) * linear_pdf(-0.5, p[1])
}

#[test]
fn separable_linear_density_passes() {
    let r = config(1).run_square(separable_sampler, separable_pdf);
    println!("{r}");
    assert!(r.passed, "{r}");
    assert!((r.pdf_integral - 1.0).abs() < 1e-12, "{r}");
}

#[test]
fn piecewise_constant_image_density_passes() {
    // A 48 x 32 "image" with random luminance, sampled by marginal then conditional
    // inverse CDF, as an environment light does; the histogram divides the image.
    let (w, h) = (48usize, 32usize);
    let mut rng = Pcg32::new(99);
    let lum: Vec<f64> = (0..w * h).map(|_| 0.05 + rng.next_f64().powi(3)).collect();
    let total: f64 = lum.iter().sum();
    let density: Vec<f64> = lum.iter().map(|l| l / total * (w * h) as f64).collect();
    let rows: Vec<f64> = (0..h)
        .map(|j| lum[j * w..(j + 1) * w].iter().sum())
        .collect();
    let pick = |weights: &[f64], xi: f64| -> (usize, f64) {
        let sum: f64 = weights.iter().sum();
        let mut target = xi * sum;
        for (i, &wt) in weights.iter().enumerate() {
            if target < wt || i + 1 == weights.len() {
                return (i, (target / wt).clamp(0.0, 1.0 - 1e-12));
            }
            target -= wt;
        }
        unreachable!()
    };
    let r = config(2).run_square(
        |rng| {
            let (j, fv) = pick(&rows, rng.next_f64());
            let (i, fu) = pick(&lum[j * w..(j + 1) * w], rng.next_f64());
            Some([(i as f64 + fu) / w as f64, (j as f64 + fv) / h as f64])
        },
        |p| {
            let i = ((p[0] * w as f64) as usize).min(w - 1);
            let j = ((p[1] * h as f64) as usize).min(h - 1);
            density[j * w + i]
        },
    );
    assert!(r.passed, "{r}");
}

#[test]
fn uniform_with_rejection_failures_passes() {
    // Uniform over the square, rejecting the disk of radius 0.3 around the centre; the
    // pdf is 1 outside the disk, so it integrates to 1 - 0.09 pi.
    let inside = |u: f64, v: f64| (u - 0.5).powi(2) + (v - 0.5).powi(2) < 0.09;
    let test = ChiSquareTest {
        quadrature: weft_stats::Quadrature::GaussLegendre(16),
        ..config(3)
    };
    let r = test.run_square(
        |rng| {
            let (u, v) = (rng.next_f64(), rng.next_f64());
            (!inside(u, v)).then_some([u, v])
        },
        |p| if inside(p[0], p[1]) { 0.0 } else { 1.0 },
    );
    println!("{r}");
    assert!(r.passed, "{r}");
}

// Negative controls

#[test]
fn wrong_slope_fails() {
    let r = config(4).run_square(separable_sampler, |p| {
        linear_pdf(0.7, p[0]) * linear_pdf(-0.5, p[1])
    });
    println!("{r}");
    assert!(!r.passed, "a slope of 0.7 instead of 0.8 passed:\n{r}");
}

#[test]
fn scaled_pdf_fails() {
    let r = config(5).run_square(separable_sampler, |p| 1.1 * separable_pdf(p));
    assert!(!r.passed, "{r}");
}

#[test]
fn points_outside_the_square_fail() {
    let r = config(6).run_square(|rng| Some([rng.next_f64() * 1.01, rng.next_f64()]), |_| 1.0);
    assert!(!r.passed && r.failure.is_some(), "{r}");
}
