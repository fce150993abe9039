//! `thindielectric`: a thin dielectric sheet (a window pane), Mitsuba 3's model: both
//! faces reflect and the light that goes through leaves in its own direction, so there is
//! no refraction. The reflectance `R` sums the infinite series of bounces inside the
//! sheet, `R = r + t^2 r / (1 - r^2) = 2 r / (1 + r)` with `r` the single-interface
//! Fresnel reflectance at |cos theta_o|; the sheet transmits `1 - R` (no absorption).
//!
//! Parameters: `eta`, the sheet's index over the outside's (> 0); `specular_reflectance`
//! and `specular_transmittance`, textured factors. Both lobes are delta lobes, chosen with
//! probabilities `R` and `1 - R`.

use glam::{Vec2, Vec3};
use weft_core::fr_dielectric;

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel, mirror};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// A thin dielectric material.
#[derive(Clone, Debug)]
pub struct ThinDielectricMaterial {
    /// Index of the sheet over the outside (> 0).
    pub eta: f32,
    /// Factor on the reflected lobe.
    pub specular_reflectance: RgbTexture,
    /// Factor on the transmitted lobe.
    pub specular_transmittance: RgbTexture,
}

impl MaterialModel for ThinDielectricMaterial {
    type Bxdf<'a> = ThinDielectricBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> ThinDielectricBxdf {
        ThinDielectricBxdf {
            eta: self.eta,
            reflectance: self.specular_reflectance.eval(ctx),
            transmittance: self.specular_transmittance.eval(ctx),
        }
    }
}

/// A thin dielectric at one hit.
#[derive(Clone, Copy, Debug)]
pub struct ThinDielectricBxdf {
    /// Index of the sheet over the outside.
    pub eta: f32,
    /// Factor on reflection.
    pub reflectance: Rgb,
    /// Factor on transmission.
    pub transmittance: Rgb,
}

impl ThinDielectricBxdf {
    /// The sheet's total reflectance seen at incidence cosine `cos_o`.
    #[inline]
    pub fn reflectance_at(&self, cos_o: f32) -> f32 {
        let r = fr_dielectric(self.eta, cos_o.abs());
        2.0 * r / (1.0 + r)
    }
}

impl Bxdf<'_> for ThinDielectricBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags::SPECULAR_TRANSMISSION
    }

    #[inline]
    fn eval(&self, _wi: Vec3, _wo: Vec3) -> Rgb {
        Rgb::ZERO
    }

    #[inline]
    fn pdf(&self, _wi: Vec3, _wo: Vec3, _: &()) -> f32 {
        0.0
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, _u: Vec2, _: &()) -> Option<BsdfSample> {
        let r = self.reflectance_at(wo.z);
        Some(if u_lobe < r {
            BsdfSample {
                wi: mirror(wo),
                weight: self.reflectance,
                pdf: r,
                specular: true,
            }
        } else {
            BsdfSample {
                wi: -wo,
                weight: self.transmittance,
                pdf: 1.0 - r,
                specular: true,
            }
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.transmittance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::checks;

    fn sheet(eta: f32) -> ThinDielectricBxdf {
        ThinDielectricBxdf {
            eta,
            reflectance: Rgb::ONE,
            transmittance: Rgb::ONE,
        }
    }

    /// At normal incidence r = ((eta - 1) / (eta + 1))^2 = 0.04 for eta 1.5, so
    /// R = 0.08 / 1.04; the sheet passes light straight through.
    #[test]
    fn hand_values() {
        let b = sheet(1.5);
        assert!((b.reflectance_at(1.0) - 0.08 / 1.04).abs() < 1e-6);
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(wo, 0.99, Vec2::ZERO, &()).unwrap();
        assert_eq!(s.wi, -wo);
        let s = b.sample(wo, 0.0, Vec2::ZERO, &()).unwrap();
        assert_eq!(s.wi, mirror(wo));
    }

    /// A lossless sheet returns all light: every sample weighs 1, from either side, and the
    /// share of reflected samples is R.
    #[test]
    fn a_lossless_sheet_conserves_energy() {
        for eta in [1.5, 1.33, 2.4] {
            let b = sheet(eta);
            for wo in checks::outgoing() {
                checks::consistency(b.into(), wo);
                let (a, se) = checks::albedo(b.into(), wo, 20_000);
                assert!((a - 1.0).abs() < 1e-6 && se < 1e-6, "{a}");
                let mut rng = weft_stats::Pcg32::new(3);
                let n = 20_000;
                let refl = (0..n)
                    .filter(|_| {
                        let s = b.sample(wo, rng.next_f32(), Vec2::ZERO, &()).unwrap();
                        s.wi.z * wo.z > 0.0
                    })
                    .count();
                let r = b.reflectance_at(wo.z) as f64;
                let sd = (r * (1.0 - r) / n as f64).sqrt();
                assert!(
                    (refl as f64 / n as f64 - r).abs() < 4.0 * sd + 1e-9,
                    "{refl} vs {r}"
                );
            }
        }
    }
}
