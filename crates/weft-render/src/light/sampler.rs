//! Light selection: environment (and directional) lights as one group, lights in the
//! scene as another, each group picked with a fixed share of the probability and lights
//! within a group in proportion to their power.
//!
//! Power alone starves a small bright light beside an environment: the environment's
//! "power" is its radiance over a disc the size of the scene, so a key light of a few
//! square metres got an eighth of the light samples in the default scene while it gave
//! about half the light. As in pbrt-v4's light BVH, the lights at infinity (n of them)
//! together get n / (n + 1) of the probability when the scene also has finite lights, and
//! the finite lights the rest; a group whose power is zero gives its share to the other.
//! The probabilities do not depend on the shading point, so a path's MIS weight for a light
//! it found needs only [`LightSampler::pmf`].

use super::Light;
use crate::distribution::Distribution1D;

/// Picks lights: a fixed share per group (at infinity, finite), power within a group.
#[derive(Clone, Debug)]
pub struct LightSampler {
    dist: Distribution1D,
}

impl LightSampler {
    /// Build from the lights; `scene_radius` bounds the scene for the power of lights at
    /// infinity (which only compares them with each other).
    pub fn new(lights: &[Light], scene_radius: f32) -> LightSampler {
        let powers: Vec<f32> = lights.iter().map(|l| l.power(scene_radius)).collect();
        let at_infinity = |l: &Light| l.is_environment() || matches!(l, Light::Directional { .. });
        let mut total = [0.0f64; 2];
        let mut count = [0usize; 2];
        for (l, &p) in lights.iter().zip(&powers) {
            let g = usize::from(at_infinity(l));
            total[g] += f64::from(p);
            count[g] += usize::from(p > 0.0);
        }
        // The share of each group, then power within it.
        let share_infinite = match (count[0], count[1]) {
            (_, 0) => 0.0,
            (0, _) => 1.0,
            (_, n) => n as f64 / (n as f64 + 1.0),
        };
        let share = [1.0 - share_infinite, share_infinite];
        let weights: Vec<f32> = lights
            .iter()
            .zip(&powers)
            .map(|(l, &p)| {
                let g = usize::from(at_infinity(l));
                if total[g] > 0.0 {
                    (share[g] * f64::from(p) / total[g]) as f32
                } else {
                    0.0
                }
            })
            .collect();
        LightSampler {
            dist: Distribution1D::new(&weights),
        }
    }

    /// Pick a light; returns (index, probability, remapped u).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        self.dist.sample_discrete(u)
    }

    /// Probability of picking light `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f32 {
        self.dist.discrete_pdf(i)
    }
}

#[cfg(test)]
mod tests {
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
}
