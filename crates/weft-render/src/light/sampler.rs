//! Light selection: lights picked with probability proportional to their power.

use super::Light;
use crate::distribution::Distribution1D;

/// Picks lights with probability proportional to power.
#[derive(Clone, Debug)]
pub struct LightSampler {
    dist: Distribution1D,
}

impl LightSampler {
    /// Build from the lights' powers.
    pub fn new(lights: &[Light], scene_radius: f32) -> LightSampler {
        let powers: Vec<f32> = lights.iter().map(|l| l.power(scene_radius)).collect();
        LightSampler {
            dist: Distribution1D::new(&powers),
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

    #[test]
    fn power_selection() {
        let lights = vec![
            Light::Point {
                position: Vec3::ZERO,
                intensity: Rgb::ONE,
            },
            Light::Point {
                position: Vec3::ZERO,
                intensity: Rgb::splat(3.0),
            },
        ];
        let s = LightSampler::new(&lights, 1.0);
        assert!((s.pmf(1) - 0.75).abs() < 1e-5);
    }
}
