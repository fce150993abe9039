//! One light sample per group (`sampler.rs`, [`LightSampler::sample_li_in`]): which scenes
//! split, each group's density integrates to one over its own lights and is the density
//! of its samples, and the probabilities of the picks derived by hand.

use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};
use weft_core::sample_uniform_sphere;

use super::selection_tests::square;
use super::{EnvMap, Light, LightSampler, LightTarget, ShadingPoint};
use crate::Rgb;
use crate::texture::ImageTexture;

/// A 12 x 6 sky, brighter towards the zenith, with one bright texel (a sun).
fn env() -> Light {
    let (width, height) = (12, 6);
    let pixels = (0..width * height)
        .map(|k| {
            let (x, y) = (k % width, k / width);
            let sun = if (x, y) == (3, 1) { 40.0 } else { 0.0 };
            Rgb::new(0.2, 0.3, 0.5) * (1.0 + (height - y) as f32) + Rgb::splat(sun)
        })
        .collect();
    let map = ImageTexture {
        width,
        height,
        pixels,
    };
    Light::EnvMap(EnvMap::new(Arc::new(map), Mat3::from_rotation_x(0.4), 2.0).unwrap())
}

/// The density of group `light`'s sampling for direction `w` from `at`, for the square
/// (light 0, at height `h`) where a ray hits it, and the environment (light 1).
fn density(
    sampler: &LightSampler,
    lights: &[Light],
    at: &ShadingPoint,
    light: usize,
    w: Vec3,
    h: f32,
) -> f32 {
    if light == 1 {
        return sampler.pdf_li_in(lights, at, 1, w, &LightTarget::Infinite);
    }
    if w.z <= 0.0 {
        return 0.0;
    }
    let q = at.p + w * ((h - at.p.z) / w.z);
    if q.x.abs() >= 1.0 || q.y.abs() >= 1.0 {
        return 0.0;
    }
    let target = LightTarget::Point {
        p: q,
        p_error: Vec3::ZERO,
        n: -Vec3::Z,
    };
    sampler.pdf_li_in(lights, at, 0, w, &target)
}

#[test]
fn a_scene_splits_when_both_groups_have_lights_selected_at_each_point() {
    let sky = Light::ConstantEnv {
        radiance: Rgb::splat(0.1),
    };
    let sun = Light::Directional {
        direction: Vec3::Z,
        irradiance: Rgb::splat(2.0),
    };
    let split = |lights: &[Light]| LightSampler::new(lights, 1.0).splits_groups();
    assert!(split(&[square(1.0, 5.0), env()]));
    assert!(split(&[square(1.0, 5.0), sky.clone(), square(2.0, 1.0)]));
    assert!(!split(&[square(1.0, 5.0)]));
    assert!(!split(&[env()]));
    assert!(!split(&[square(1.0, 5.0), square(2.0, 1.0)]));
    assert!(!split(&[sky.clone(), sun]));
    // A black light at infinity leaves one group with power.
    let black = Light::ConstantEnv {
        radiance: Rgb::ZERO,
    };
    assert!(!split(&[square(1.0, 5.0), black]));
}

#[test]
fn each_group_density_integrates_to_one_and_is_the_density_of_its_samples() {
    let h = 1.5;
    let lights = [square(h, 3.0), env()];
    let sampler = LightSampler::new(&lights, 1.0);
    assert!(sampler.splits_groups());
    let mut s = crate::rng::SampleStream::new(5, 0, 0, 0);
    for n in [
        Vec3::ZERO,
        Vec3::new(0.2, 0.1, 0.9).normalize(),
        Vec3::new(0.0, 0.9, -0.3).normalize(),
    ] {
        let at = ShadingPoint::new(Vec3::new(0.2, -0.3, 0.0), n);
        for g in 0..2 {
            // Monte Carlo over the sphere, uniform directions.
            let count = 400_000;
            let sum: f64 = (0..count)
                .map(|_| {
                    let w = sample_uniform_sphere(s.next_2d());
                    f64::from(density(&sampler, &lights, &at, g, w, h)) * 4.0 * std::f64::consts::PI
                })
                .sum();
            let mean = sum / count as f64;
            assert!((mean - 1.0).abs() < 0.02, "group {g}, n = {n}: {mean}");
            let mut at = at;
            for _ in 0..2000 {
                let Some((i, pmf, ls)) =
                    sampler.sample_li_in(&lights, &mut at, g, s.next_1d(), s.next_2d())
                else {
                    continue;
                };
                assert_eq!(i, g, "a light of the other group");
                // `at` keeps the groups' sums now: the density has the same bits as at a
                // point that does not.
                let kept = density(&sampler, &lights, &at, i, ls.wi, h);
                let fresh = density(
                    &sampler,
                    &lights,
                    &ShadingPoint::new(at.p, at.n),
                    i,
                    ls.wi,
                    h,
                );
                assert_eq!(kept.to_bits(), fresh.to_bits());
                let got = pmf * ls.pdf;
                assert!(
                    (got - kept).abs() <= 1e-3 * kept,
                    "group {g}: {got} vs {kept}"
                );
            }
        }
    }
}

#[test]
fn a_group_of_one_light_picks_it_with_probability_one() {
    // A point light and a directional light, one per group: within its group each is
    // picked with probability 1, lit or not (the point's weights and the fixed shares
    // both give it everything), where one pick among both gave 3/4 * 1/7 + 1/8 and
    // 3/4 * 6/7 + 1/8 (`selection_tests.rs`).
    let lights = [
        Light::Point {
            position: Vec3::new(0.0, 0.0, 2.0),
            intensity: Rgb::splat(4.0),
        },
        Light::Directional {
            direction: Vec3::new(0.6, 0.0, 0.8),
            irradiance: Rgb::splat(3.0),
        },
    ];
    let sampler = LightSampler::new(&lights, 1.0);
    assert!(sampler.splits_groups());
    for n in [
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(0.0, 1.0, -0.01).normalize(),
    ] {
        let mut at = ShadingPoint::new(Vec3::ZERO, n);
        for g in 0..2 {
            for k in 0..100 {
                let u = (k as f32 + 0.5) / 100.0;
                let (i, pmf, _) = sampler
                    .sample_li_in(&lights, &mut at, g, u, Vec2::splat(0.5))
                    .unwrap();
                assert_eq!((i, pmf), (g, 1.0), "n = {n}");
            }
        }
    }
}

#[test]
fn the_lights_at_infinity_take_more_samples_when_they_hold_an_environment_map() {
    let sky = Light::ConstantEnv {
        radiance: Rgb::splat(0.1),
    };
    // (light, BSDF) samples of the lights at infinity at a diffuse and a glossy vertex,
    // and each light's light samples at the glossy one.
    let counts = |lights: &[Light]| {
        let s = LightSampler::new(lights, 1.0);
        let (d, g) = (s.sky_samples(false), s.sky_samples(true));
        let per_light: Vec<u32> = (0..lights.len())
            .map(|i| s.samples_of_light(i, g))
            .collect();
        ([(d.light, d.bsdf), (g.light, g.bsdf)], per_light)
    };
    assert_eq!(
        counts(&[square(1.0, 5.0), env()]),
        ([(2, 1), (4, 2)], vec![1, 4])
    );
    assert_eq!(
        counts(&[env(), sky.clone(), square(1.0, 5.0)]),
        ([(2, 1), (4, 2)], vec![4, 4, 1])
    );
    // A constant sky, or no split: one sample of each.
    assert_eq!(
        counts(&[square(1.0, 5.0), sky]),
        ([(1, 1), (1, 1)], vec![1, 1])
    );
    assert_eq!(counts(&[env()]), ([(1, 1), (1, 1)], vec![1]));
}
