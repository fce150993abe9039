//! The fixed shares of light selection (`sampler.rs`): by group, and power within one.

use glam::Vec3;

use super::*;
use crate::Rgb;

fn point(i: f32) -> Light {
    Light::Point {
        position: Vec3::ZERO,
        intensity: Rgb::splat(i),
    }
}

fn sky(l: f32) -> Light {
    Light::ConstantEnv {
        radiance: Rgb::splat(l),
    }
}

#[test]
fn power_selection_within_a_group() {
    let s = LightSampler::new(&[point(1.0), point(3.0)], 1.0);
    assert!((s.pmf(0) - 0.25).abs() < 1e-6);
    assert!((s.pmf(1) - 0.75).abs() < 1e-6);
}

#[test]
fn one_environment_gets_half_whatever_its_power() {
    // A point light of power 4 pi and a sky of "power" 4 pi^2 r^2 L, 1000x more with
    // r = 10, L = 3.2: by power the point light would get 1 / 1001.
    for l in [3.2, 0.001] {
        let s = LightSampler::new(&[point(1.0), sky(l), point(3.0)], 10.0);
        assert!((s.pmf(1) - 0.5).abs() < 1e-6, "{}", s.pmf(1));
        assert!((s.pmf(0) - 0.125).abs() < 1e-6);
        assert!((s.pmf(2) - 0.375).abs() < 1e-6);
    }
}

#[test]
fn two_lights_at_infinity_get_two_thirds_by_power() {
    let sun = Light::Directional {
        direction: Vec3::Z,
        irradiance: Rgb::splat(1.0),
    };
    // Directional power pi r^2 E = pi; the sky's 4 pi^2 L = pi with L = 1 / (4 pi).
    let s = LightSampler::new(&[sun, point(1.0), sky(0.25 / std::f32::consts::PI)], 1.0);
    assert!((s.pmf(0) - 1.0 / 3.0).abs() < 1e-6);
    assert!((s.pmf(1) - 1.0 / 3.0).abs() < 1e-6);
    assert!((s.pmf(2) - 1.0 / 3.0).abs() < 1e-6);
}

#[test]
fn a_black_group_gives_its_share_away() {
    let s = LightSampler::new(&[point(0.0), sky(1.0)], 1.0);
    assert_eq!(s.pmf(0), 0.0);
    assert!((s.pmf(1) - 1.0).abs() < 1e-6);
    let s = LightSampler::new(&[point(2.0), sky(0.0)], 1.0);
    assert!((s.pmf(0) - 1.0).abs() < 1e-6);
    let s = LightSampler::new(&[sky(2.0)], 1.0);
    assert!((s.pmf(0) - 1.0).abs() < 1e-6);
}
