//! Point lights whose intensity is a texture over their field of view, Mitsuba 3's
//! textured `spot` and `projector`. Both sit at the origin of a frame whose local +z is
//! the axis; a lit point's local position gives the texture coordinates.
//!
//! - **Spot** (`spot` with `texture`): intensity times the texture at
//!   `uv = 1/2 + (x, y) / (2 z tan(cutoff))` times Mitsuba's falloff: 1 within
//!   `beam_width` of the axis, falling linearly in angle to 0 at `cutoff_angle`, nothing
//!   beyond. Radiance arriving at distance d: that over d^2.
//! - **Projector**: the texture (irradiance) is spread over the image plane at z = 1 of a
//!   pinhole camera with horizontal field of view `fov` and the texture's aspect; `uv` is
//!   that camera's film position (x from the image's left, y from its top). Arriving
//!   radiance: `pi scale E(uv) / (z^2 cos)`, cos the angle from the axis, so a plane at
//!   z = 1 facing the projector receives `pi scale E` (Mitsuba's normalisation).

use std::f32::consts::PI;

use glam::{Mat3, Vec2, Vec3};

use crate::Rgb;
use crate::math::luminance;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// A point light with a textured field of view.
#[derive(Clone, Debug)]
pub struct ProjectiveLight {
    /// Position.
    pub position: Vec3,
    /// World to the light's frame (its rows: the frame's axes, unit length); local +z is
    /// the axis, +x is Mitsuba's camera left and +y up.
    pub to_local: Mat3,
    /// The texture over the field of view, looked up at weft uv (v up the image).
    pub texture: RgbTexture,
    /// How the field of view is laid out and normalised.
    pub kind: ProjectiveKind,
}

/// The two textured lights.
#[derive(Clone, Copy, Debug)]
pub enum ProjectiveKind {
    /// Mitsuba's spot with a texture.
    Spot {
        /// Intensity (W/sr) on the axis, times the texture.
        intensity: Rgb,
        /// Cone half-angle, radians.
        cutoff: f32,
        /// Half-angle of the full-intensity beam, radians (<= `cutoff`).
        beam: f32,
    },
    /// Mitsuba's projector.
    Projector {
        /// Factor on the irradiance.
        scale: f32,
        /// tan of half the horizontal field of view.
        tan_half_fov: f32,
        /// The texture's width over its height.
        aspect: f32,
    },
}

impl ProjectiveLight {
    /// The Mitsuba uv (x right, y down the image) and the local position of world point
    /// `p` as the light sees it, `None` outside its field of view.
    #[inline]
    fn uv(&self, p: Vec3) -> Option<(Vec2, Vec3)> {
        let l = self.to_local * (p - self.position);
        if l.z <= 0.0 {
            return None;
        }
        let (sx, sy) = (l.x / l.z, l.y / l.z);
        let uv = match self.kind {
            ProjectiveKind::Spot { cutoff, .. } => {
                let t = cutoff.tan();
                Vec2::new(0.5 + 0.5 * sx / t, 0.5 + 0.5 * sy / t)
            }
            // Camera +x is the image's left and +y its top: u grows to the right (-x), v
            // down (-y).
            ProjectiveKind::Projector {
                tan_half_fov,
                aspect,
                ..
            } => Vec2::new(
                0.5 - 0.5 * sx / tan_half_fov,
                0.5 - 0.5 * sy * aspect / tan_half_fov,
            ),
        };
        Some((uv, l))
    }

    /// The texture at Mitsuba uv `uv`.
    #[inline]
    fn texture_at(&self, uv: Vec2) -> Rgb {
        self.texture
            .eval(&TextureContext::at_uv(Vec2::new(uv.x, 1.0 - uv.y)))
    }

    /// Radiance arriving at `p` from the light (before visibility), `None` where none.
    #[inline]
    pub fn li(&self, p: Vec3) -> Option<Rgb> {
        let (uv, l) = self.uv(p)?;
        let dist2 = l.length_squared();
        match self.kind {
            ProjectiveKind::Spot {
                intensity,
                cutoff,
                beam,
            } => {
                let cos = l.z / dist2.sqrt();
                let angle = cos.clamp(-1.0, 1.0).acos();
                if angle >= cutoff {
                    return None;
                }
                let falloff = if angle <= beam {
                    1.0
                } else {
                    (cutoff - angle) / (cutoff - beam)
                };
                Some(intensity * self.texture_at(uv) * (falloff / dist2))
            }
            ProjectiveKind::Projector { scale, .. } => {
                if !(0.0..=1.0).contains(&uv.x) || !(0.0..=1.0).contains(&uv.y) {
                    return None;
                }
                let cos = l.z / dist2.sqrt();
                Some(self.texture_at(uv) * (PI * scale / (l.z * l.z * cos)))
            }
        }
    }

    /// A power estimate for light selection (luminance, W), from the texture at the
    /// centre of the field.
    pub fn power(&self) -> f32 {
        let centre = luminance(self.texture_at(Vec2::splat(0.5)));
        match self.kind {
            ProjectiveKind::Spot {
                intensity, cutoff, ..
            } => 2.0 * PI * (1.0 - cutoff.cos()) * luminance(intensity) * centre,
            // The irradiance pi scale E over the image at z = 1, of area 4 t^2 / aspect.
            ProjectiveKind::Projector {
                scale,
                tan_half_fov,
                aspect,
            } => PI * scale * centre * 4.0 * tan_half_fov * tan_half_fov / aspect,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A light at the origin looking down +z (local = world) with a constant texture.
    fn light(kind: ProjectiveKind) -> ProjectiveLight {
        ProjectiveLight {
            position: Vec3::ZERO,
            to_local: Mat3::IDENTITY,
            texture: RgbTexture::Constant(Rgb::new(1.0, 2.0, 3.0)),
            kind,
        }
    }

    /// By hand: a projector of 90 degrees (tan 1) and aspect 2 lights the plane z = 2
    /// inside |x| < 2, |y| < 1, with pi scale E / (z^2 cos) there.
    #[test]
    fn projector_lights_its_frame_with_mitsubas_normalisation() {
        let l = light(ProjectiveKind::Projector {
            scale: 0.5,
            tan_half_fov: 1.0,
            aspect: 2.0,
        });
        let p = Vec3::new(1.0, 0.5, 2.0);
        let cos = 2.0 / p.length();
        let want = Rgb::new(1.0, 2.0, 3.0) * (PI * 0.5 / (4.0 * cos));
        let got = l.li(p).unwrap();
        assert!((got - want).abs().max_element() < 1e-5, "{got} {want}");
        // Film position: x = 1 is left of the axis (u = 0.25), y = 0.5 above (v = 0.25).
        assert!((l.uv(p).unwrap().0 - Vec2::new(0.25, 0.25)).length() < 1e-6);
        for out in [Vec3::new(2.1, 0.0, 2.0), Vec3::new(0.0, 1.1, 2.0), -p] {
            assert!(l.li(out).is_none(), "{out}");
        }
    }

    /// By hand: a spot of cutoff 30 and beam 10 degrees: full at 5 degrees, half at 20,
    /// nothing at 31; over d^2.
    #[test]
    fn spot_falls_off_linearly_in_angle() {
        let l = light(ProjectiveKind::Spot {
            intensity: Rgb::splat(2.0),
            cutoff: 30f32.to_radians(),
            beam: 10f32.to_radians(),
        });
        let at = |deg: f32, d: f32| {
            let a = deg.to_radians();
            l.li(Vec3::new(a.sin(), 0.0, a.cos()) * d)
        };
        let t = Rgb::new(2.0, 4.0, 6.0);
        assert!((at(5.0, 2.0).unwrap() - t / 4.0).abs().max_element() < 1e-5);
        assert!((at(20.0, 1.0).unwrap() - t * 0.5).abs().max_element() < 1e-4);
        assert!(at(31.0, 1.0).is_none());
        // The uv at the cone's edge along +x is (1, 0.5).
        let a = 30f32.to_radians();
        let (uv, _) = l.uv(Vec3::new(a.sin(), 0.0, a.cos())).unwrap();
        assert!((uv - Vec2::new(1.0, 0.5)).length() < 1e-5, "{uv}");
    }
}
