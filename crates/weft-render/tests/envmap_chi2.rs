//! Chi-square test of environment-map light sampling against its own pdf (weft-stats
//! harness, family-wise significance 0.01 over the two tests, Sidak-corrected).

use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};
use weft_render::{EnvMap, ImageTexture, Rgb};
use weft_stats::{ChiSquareTest, Pcg32};

#[path = "../src/light/env_test_map.rs"]
mod env_test_map;
use env_test_map::map;

fn check(env: &EnvMap, name: &str) {
    let test = ChiSquareTest {
        resolution: (39, 48),
        sample_count: 400_000,
        test_count: 2,
        seed: 5,
        ..Default::default()
    };
    let result = test.run_sphere(
        |rng: &mut Pcg32| {
            let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
            env.sample(u)
                .map(|(d, _)| [d.x as f64, d.y as f64, d.z as f64])
        },
        |d: [f64; 3]| {
            let w = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32).normalize();
            env.pdf(w) as f64
        },
    );
    assert!(result.passed, "{name}: {result}");
}

#[test]
fn env_map_sampling_matches_its_pdf() {
    let img = Arc::new(map());
    check(
        &EnvMap::new(img.clone(), Mat3::IDENTITY, 1.0).unwrap(),
        "identity",
    );
    // Rotation about z by five texels keeps texel and cell edges aligned; rotations
    // about other axes are covered by the furnace tests.
    let r = Mat3::from_rotation_z(std::f32::consts::TAU * 5.0 / 24.0);
    check(&EnvMap::new(img, r, 2.0).unwrap(), "rotated");
}

#[test]
fn sampled_pdf_equals_pdf_and_radiance_follows_the_map() {
    let env = EnvMap::new(Arc::new(map()), Mat3::from_rotation_x(0.4), 2.0).unwrap();
    let mut rng = Pcg32::new(9);
    for _ in 0..1000 {
        let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
        if let Some((d, pdf)) = env.sample(u) {
            let p = env.pdf(d);
            assert!((p - pdf).abs() <= 2e-3 * pdf.max(1e-3), "{p} vs {pdf}");
            assert!(env.le(d).x > 0.0, "sampled a black texel");
        }
    }
}
