//! Shared helpers for the statistical render tests.
#![allow(dead_code)]

use weft_render::{Filter, RenderSettings, Scene, Strategy, render};

/// Render and return (mean, standard error of the mean) per channel.
pub fn render_mean(scene: &Scene, settings: &RenderSettings) -> ([f64; 3], [f64; 3]) {
    let (img, stats) = render(scene, settings, &|_, _| {}).expect("render");
    assert_eq!(stats.dropped, 0, "non-finite samples were dropped");
    (img.mean(), img.mean_standard_error())
}

/// Settings for small analytic renders: box filter (unit weights, so the variance
/// estimate is exact), deep paths.
pub fn settings(strategy: Strategy, spp: u32) -> RenderSettings {
    RenderSettings {
        resolution: (16, 16),
        spp,
        seed: 7,
        max_depth: 1000,
        rr_depth: 4,
        strategy,
        filter: Filter::Box { radius: 0.5 },
        threads: None,
        ..Default::default()
    }
}

/// Assert each channel of `mean` is within `k` standard errors of `expected` (significance
/// about 6e-5 per channel for k = 4). Zero-variance estimates must match to 1e-4 relative.
pub fn assert_close(name: &str, mean: [f64; 3], se: [f64; 3], expected: [f64; 3], k: f64) {
    for c in 0..3 {
        let tol = (k * se[c]).max(1e-4 * expected[c].abs()).max(1e-7);
        let err = (mean[c] - expected[c]).abs();
        assert!(
            err <= tol,
            "{name}: channel {c}: mean {:.6} expected {:.6} (|error| {:.3e}, {k} standard errors = {:.3e})",
            mean[c],
            expected[c],
            err,
            k * se[c]
        );
    }
    eprintln!(
        "{name}: mean {:.5?} expected {:.5?} se {:.2e}",
        mean,
        expected,
        se[0].max(se[1]).max(se[2])
    );
}
