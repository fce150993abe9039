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

/// A satin drape on a floor under an area light, a sky and a point light: every kind of
/// light and the cloth BSDF in one small scene.
pub fn satin_drape() -> Scene {
    use std::sync::Arc;

    use glam::{Affine3A, Mat3, Vec3};
    use weft_bsdf::{Cloth, Fabric};
    use weft_render::sky_image;
    use weft_render::{Camera, Emission, EnvMap, Light, Material, Mesh, Rgb, SceneBuilder};

    let mut b = SceneBuilder::new();
    let cloth = b.material(Material::cloth(Cloth::new(
        Fabric::preset("polyester-satin-charmeuse").unwrap(),
    )));
    b.object(Mesh::drape(2.0, 0.6, 24), cloth);
    let floor = b.material(Material::diffuse(Rgb::splat(0.3)));
    b.object(
        Mesh::rectangle(6.0, 6.0).transformed(Affine3A::from_translation(-0.01 * Vec3::Z)),
        floor,
    );
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::rectangle(0.5, 0.5).transformed(
            Affine3A::from_translation(Vec3::new(1.0, -1.0, 2.0)) * Affine3A::from_rotation_x(3.0),
        ),
        black,
        Emission {
            radiance: Rgb::splat(20.0),
            two_sided: false,
        },
    );
    b.light(Light::EnvMap(
        EnvMap::new(
            Arc::new(sky_image(32, 16, Vec3::new(0.3, 0.5, 0.8).normalize())),
            Mat3::IDENTITY,
            1.0,
        )
        .unwrap(),
    ));
    b.light(Light::Point {
        position: Vec3::new(-1.0, -1.0, 1.5),
        intensity: Rgb::splat(2.0),
    });
    b.camera(Camera::perspective(
        Vec3::new(0.0, -4.0, 3.0),
        Vec3::ZERO,
        Vec3::Z,
        40.0,
    ));
    b.build().unwrap()
}

/// The bits of an image's means and variances, to compare images exactly.
pub fn image_bits(img: &weft_render::Image) -> Vec<u32> {
    img.pixels
        .iter()
        .chain(img.variance.iter())
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}
