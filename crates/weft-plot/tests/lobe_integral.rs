//! The lobe image over wi for a fixed wo integrates to the directional albedo of
//! `weft_bsdf::directional_albedo`, an independent integration on a (cos theta, phi) grid.

use weft_bsdf::{Fabric, PRESET_KEYS, directional_albedo};
use weft_plot::{Fixed, LobeImage, Projection, direction_from_angles};

/// The bound, per channel, for the 256-cell equal-area image:
///
/// |I_256 - rho| <= |I_128 - I_256| + 4 rho.error + 1e-4 rho
///
/// The image's midpoint rule errs at the cells the horizon cuts (first order in the cell
/// size) and inside (second order); for any rule whose error at least halves when the
/// cells are halved, |I_256 - I| <= |I_128 - I_256|, so that difference bounds the image's
/// error. `rho.error` is the albedo's own estimate (its full minus its half-resolution
/// value), taken four times over since it estimates rather than bounds; 1e-4 relative
/// covers f32 rounding in the evaluation. Measured: the 256-cell image is within 1e-3
/// (relative) of the albedo for every preset and direction here, the 128-cell image
/// within 1.2e-2 (velvet seen along the normal, whose albedo is 0.0036).
#[test]
fn lobe_integral_over_wi_equals_the_directional_albedo() {
    let mut worst: f64 = 0.0;
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap();
        for (theta, phi) in [(0.0, 0.0), (45.0, 30.0), (75.0, 60.0)] {
            let wo = direction_from_angles(theta, phi).unwrap();
            let rho = directional_albedo(&fabric, wo, (256, 512));
            let image = |res| {
                LobeImage::compute(&fabric, Fixed::Wo(wo), Projection::EqualArea, res)
                    .unwrap()
                    .integral()
            };
            let (coarse, fine) = (image(128), image(256));
            for c in 0..3 {
                let want = f64::from(rho.value[c]);
                let bound =
                    (coarse[c] - fine[c]).abs() + 4.0 * f64::from(rho.error[c]) + 1e-4 * want;
                let err = (fine[c] - want).abs();
                assert!(
                    err <= bound,
                    "{key} wo at theta {theta}, phi {phi}, channel {c}: image {} vs albedo {want} \
                     (error {err:.3e} > bound {bound:.3e}; 128-cell image {})",
                    fine[c],
                    coarse[c]
                );
                if want > 0.0 {
                    worst = worst.max(err / want);
                }
            }
        }
    }
    // The measured figure of the doc comment, so a regression in accuracy shows.
    assert!(worst < 2e-3, "worst relative error {worst:.3e}");
}

/// The polar projection integrates to the same albedo: its cells are not of equal solid
/// angle, so this checks the per-cell density sin(theta) (pi/2) / r.
#[test]
fn polar_projection_integrates_to_the_albedo_too() {
    let fabric = Fabric::preset("silk-shot").unwrap();
    let wo = direction_from_angles(30.0, 10.0).unwrap();
    let rho = directional_albedo(&fabric, wo, (256, 512));
    let i = LobeImage::compute(&fabric, Fixed::Wo(wo), Projection::Polar, 256)
        .unwrap()
        .integral();
    for c in 0..3 {
        let want = f64::from(rho.value[c]);
        assert!(
            (i[c] - want).abs() < 5e-3 * want,
            "channel {c}: {} vs {want}",
            i[c]
        );
    }
}
