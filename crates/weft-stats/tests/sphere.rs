//! The sphere chi-square harness on samplers with known densities: it must pass on
//! correct pdfs and fail on deliberately wrong ones (the negative controls prove that it
//! can fail). All tests are seeded; significance 1%, Sidak-corrected over the suite.

use std::f64::consts::{PI, TAU};

use weft_stats::{ChiSquareTest, Pcg32, Quadrature};

/// Tests in this file that are expected to pass, for the Sidak correction.
const TESTS: u32 = 6;

fn config(seed: u64) -> ChiSquareTest {
    ChiSquareTest {
        seed,
        test_count: TESTS,
        ..Default::default()
    }
}

fn uniform_sphere(rng: &mut Pcg32) -> Option<[f64; 3]> {
    let z = 1.0 - 2.0 * rng.next_f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * rng.next_f64();
    Some([r * phi.cos(), r * phi.sin(), z])
}

fn cosine_hemisphere(rng: &mut Pcg32) -> Option<[f32; 3]> {
    // f32 on purpose: what a renderer's sampler returns
    let (u1, u2) = (rng.next_f32(), rng.next_f32());
    let r = u1.sqrt();
    let phi = std::f32::consts::TAU * u2;
    Some([r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt()])
}

fn cosine_pdf(d: [f64; 3]) -> f64 {
    d[2].max(0.0) / PI
}

/// A lobe `(n + 1) / (2 pi) cos^n(theta')` around the unit axis `axis`, restricted to
/// the upper hemisphere by rejection (so the sampler can fail and its pdf integrates to
/// less than one).
fn lobe_sampler(axis: [f64; 3], n: f64) -> impl FnMut(&mut Pcg32) -> Option<[f64; 3]> {
    let (t, b) = frame(axis);
    move |rng| {
        let cos_t = rng.next_f64().powf(1.0 / (n + 1.0));
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = TAU * rng.next_f64();
        let (x, y) = (sin_t * phi.cos(), sin_t * phi.sin());
        let d: [f64; 3] = std::array::from_fn(|i| x * t[i] + y * b[i] + cos_t * axis[i]);
        (d[2] > 0.0).then_some(d)
    }
}

fn lobe_pdf(axis: [f64; 3], n: f64) -> impl Fn([f64; 3]) -> f64 {
    move |d| {
        if d[2] <= 0.0 {
            return 0.0;
        }
        let c = (d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2]).max(0.0);
        (n + 1.0) / TAU * c.powf(n)
    }
}

/// An orthonormal tangent and bitangent for the unit vector `n`.
fn frame(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let a = if n[0].abs() > 0.9 {
        [0.0, 1.0, 0.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(n, a);
    let l = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
    let t = t.map(|x| x / l);
    (t, cross(n, t))
}

fn tilted_axis(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

#[test]
fn uniform_sphere_passes() {
    let r = config(1).run_sphere(uniform_sphere, |_| 1.0 / (4.0 * PI));
    println!("{r}");
    assert!(r.passed, "{r}");
    assert!((r.pdf_integral - 1.0).abs() < 1e-12, "{r}");
}

#[test]
fn cosine_hemisphere_passes() {
    let r = config(2).run_sphere(cosine_hemisphere, cosine_pdf);
    println!("{r}");
    assert!(r.passed, "{r}");
    assert!((r.pdf_integral - 1.0).abs() < 1e-6, "{r}");
}

#[test]
fn cosine_hemisphere_passes_with_simpson_and_small_grid() {
    let test = ChiSquareTest {
        resolution: (11, 21),
        quadrature: Quadrature::Simpson(8),
        ..config(3)
    };
    let r = test.run_sphere(cosine_hemisphere, cosine_pdf);
    assert!(r.passed, "{r}");
}

#[test]
fn tilted_lobe_with_failures_passes() {
    // A lobe tilted 70 degrees loses part of its mass below the horizon; the sampler
    // returns None there and the pdf integrates to less than one, consistently.
    let axis = tilted_axis(70.0, 30.0);
    let r = config(4).run_sphere(lobe_sampler(axis, 20.0), lobe_pdf(axis, 20.0));
    println!("{r}");
    assert!(r.passed, "{r}");
    assert!(
        r.valid_samples < r.sample_count && r.pdf_integral < 0.99,
        "{r}"
    );
}

#[test]
fn sharp_lobe_passes() {
    let axis = tilted_axis(30.0, 200.0);
    let r = config(5).run_sphere(lobe_sampler(axis, 200.0), lobe_pdf(axis, 200.0));
    assert!(r.passed, "{r}");
}

#[test]
fn seeded_runs_are_deterministic() {
    let test = ChiSquareTest {
        sample_count: 10_000,
        resolution: (5, 9),
        ..config(6)
    };
    let a = test.run_sphere(uniform_sphere, |_| 1.0 / (4.0 * PI));
    let b = test.run_sphere(uniform_sphere, |_| 1.0 / (4.0 * PI));
    assert_eq!(a.observed, b.observed);
    assert_eq!(a.statistic, b.statistic);
}

// Negative controls: each must fail.

#[test]
fn scaled_cosine_pdf_fails() {
    let r = config(7).run_sphere(cosine_hemisphere, |d| 1.1 * cosine_pdf(d));
    assert!(!r.passed, "a pdf scaled by 1.1 passed:\n{r}");
}

#[test]
fn slightly_scaled_cosine_pdf_fails_on_the_statistic() {
    // 0.97 keeps the integral below 1, so only the statistic can catch it
    let r = config(8).run_sphere(cosine_hemisphere, |d| 0.97 * cosine_pdf(d));
    assert!(
        !r.passed && r.failure.is_none(),
        "a pdf scaled by 0.97 passed:\n{r}"
    );
}

#[test]
fn lobe_exponent_off_by_20_percent_fails() {
    let axis = tilted_axis(40.0, 120.0);
    let r = config(9).run_sphere(lobe_sampler(axis, 20.0), lobe_pdf(axis, 24.0));
    println!("{r}");
    assert!(!r.passed, "a lobe exponent 20% off passed:\n{r}");
    // The report names the cells that decided it
    assert!(r.report.contains("FAILED") && r.report.contains("worst unpooled cells"));
    assert!(r.report.contains("theta [") && r.report.contains("phi ["));
    let r = config(10).run_sphere(lobe_sampler(axis, 20.0), lobe_pdf(axis, 16.0));
    assert!(!r.passed, "a lobe exponent 20% off passed:\n{r}");
}

#[test]
fn samples_where_pdf_is_zero_fail_immediately() {
    // Uniform sphere sampling against the upper-hemisphere-only pdf 1 / (2 pi)
    let r = config(11).run_sphere(uniform_sphere, |d| if d[2] > 0.0 { 1.0 / TAU } else { 0.0 });
    assert!(!r.passed);
    assert!(
        r.failure
            .as_deref()
            .unwrap_or("")
            .contains("integrates to zero"),
        "{r}"
    );
}

#[test]
fn unreported_failures_fail() {
    // Sampler fails 2% of the time but its pdf claims all the mass
    let mut calls = 0u64;
    let r = config(12).run_sphere(
        |rng| {
            calls += 1;
            if calls % 50 == 0 {
                None
            } else {
                cosine_hemisphere(rng)
            }
        },
        cosine_pdf,
    );
    assert!(!r.passed, "{r}");
}

#[test]
fn non_unit_samples_fail() {
    let r = config(13).run_sphere(
        |rng| uniform_sphere(rng).map(|d| d.map(|x| 2.0 * x)),
        |_| 1.0 / (4.0 * PI),
    );
    assert!(!r.passed && r.failure.is_some(), "{r}");
}
