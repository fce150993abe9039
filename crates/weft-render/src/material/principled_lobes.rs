//! The pieces `principled` and `principledthin` share, as Mitsuba 3 defines them (Burley
//! 2012 and 2015): Schlick's weight and approximation, the roughness remapping with
//! anisotropy, Mitsuba's dielectric Fresnel with the refracted cosine, the clearcoat's
//! GTR1 distribution and its GGX masking of roughness 0.25, the macro/micro-surface side
//! test, and the diffuse, retro-reflection, fake-subsurface and sheen terms.
//!
//! Directions follow Mitsuba's names here: `v` is the direction towards the viewer
//! (Mitsuba's `si.wi`, weft's `wo`), `l` the other one (Mitsuba's `wo`, weft's `wi`).

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;

use crate::Rgb;

/// The luminance weights Mitsuba's RGB modes use.
const LUMINANCE: Rgb = Rgb::new(0.212_671, 0.715_160, 0.072_169);

/// The luminance of an RGB colour.
#[inline]
pub(super) fn luminance(c: Rgb) -> f32 {
    c.dot(LUMINANCE)
}

/// `c` divided by its luminance (its hue and saturation), white where it is black.
#[inline]
pub(super) fn tint(c: Rgb) -> Rgb {
    let lum = luminance(c);
    if lum > 0.0 { c / lum } else { Rgb::ONE }
}

/// `a + t (b - a)`, in the order Mitsuba rounds it (`b t + (a - a t)`).
#[inline]
pub(super) fn lerp(a: f32, b: f32, t: f32) -> f32 {
    b * t + (a - a * t)
}

/// [`lerp`] per channel.
#[inline]
pub(super) fn lerp_rgb(a: Rgb, b: Rgb, t: f32) -> Rgb {
    b * t + (a - a * t)
}

/// Schlick's weight `(1 - cos)^5`, with `1 - cos` clamped to [0, 1].
#[inline]
pub(super) fn schlick_weight(cos: f32) -> f32 {
    let m = (1.0 - cos).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// The reflectance at normal incidence of an interface of relative index `eta`.
#[inline]
pub(super) fn schlick_r0(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    r * r
}

/// Schlick's approximation with reflectance `r0` at normal incidence, at micro-surface
/// cosine `cos_i` (negative: from inside) of an interface of index `eta`: the weight of
/// the incident angle when the light goes into the denser medium, of the refracted angle
/// otherwise (0 past the critical angle).
#[inline]
pub(super) fn calc_schlick(r0: Rgb, cos_i: f32, eta: f32) -> Rgb {
    let (eta_it, eta_ti) = if cos_i >= 0.0 {
        (eta, 1.0 / eta)
    } else {
        (1.0 / eta, eta)
    };
    let w = if eta_it > 1.0 {
        schlick_weight(cos_i.abs())
    } else {
        let cos_t2 = 1.0 - (1.0 - cos_i * cos_i) * (eta_ti * eta_ti);
        schlick_weight(cos_t2.max(0.0).sqrt())
    };
    // Mitsuba's lerp(w, 1, r0), rounded as it rounds it.
    r0 + (Rgb::splat(w) - w * r0)
}

/// The GGX roughness `(alpha_u, alpha_v)` of Burley's parameters: `roughness^2`, stretched
/// by `1 / sqrt(1 - 0.9 anisotropic)` along u and squeezed by its inverse along v when
/// `anisotropic` is given; at least 0.001.
#[inline]
pub(super) fn dist_params(anisotropic: f32, roughness: f32, has_anisotropic: bool) -> (f32, f32) {
    let r2 = roughness * roughness;
    if !has_anisotropic {
        let a = r2.max(0.001);
        return (a, a);
    }
    let aspect2 = 1.0 - 0.9 * anisotropic;
    let inv_aspect = 1.0 / aspect2.max(0.0).sqrt();
    (
        (r2 * inv_aspect).max(0.001),
        (r2 * aspect2 * inv_aspect).max(0.001),
    )
}

/// Mitsuba's unpolarised dielectric Fresnel at cosine `cos_i` (negative: from inside) for
/// relative index `eta`: the reflectance, the refracted cosine (signed, on the other side),
/// and the relative indices along the path `eta_it` and its inverse `eta_ti`. The
/// reflectance is 1 past the critical angle and 0 for `eta = 1`.
#[inline]
pub(super) fn fresnel(cos_i: f32, eta: f32) -> (f32, f32, f32, f32) {
    let (eta_it, eta_ti) = if cos_i >= 0.0 {
        (eta, 1.0 / eta)
    } else {
        (1.0 / eta, eta)
    };
    let cos_t2 = 1.0 - (1.0 - cos_i * cos_i) * (eta_ti * eta_ti);
    let ci = cos_i.abs();
    let ct = cos_t2.max(0.0).sqrt();
    let r = if eta == 1.0 {
        0.0
    } else if ci == 0.0 {
        1.0
    } else {
        let a_s = (ci - eta_it * ct) / (ci + eta_it * ct);
        let a_p = (ct - eta_it * ci) / (ct + eta_it * ci);
        0.5 * (a_s * a_s + a_p * a_p)
    };
    (r, if cos_i >= 0.0 { -ct } else { ct }, eta_it, eta_ti)
}

/// The refraction of `v` about the micro-normal `m`, with the signed refracted cosine and
/// the index ratio `eta_ti` of [`fresnel`].
#[inline]
pub(super) fn refract(v: Vec3, m: Vec3, cos_t: f32, eta_ti: f32) -> Vec3 {
    m * (v.dot(m) * eta_ti + cos_t) - v * eta_ti
}

/// Whether micro-normal `m` is compatible with the pair seen from `v` (`cos_v` its
/// cosine): `v` on the normal's front side, and `l` too for a reflection, on its back
/// side for a transmission.
#[inline]
pub(super) fn mac_mic(m: Vec3, v: Vec3, l: Vec3, cos_v: f32, reflection: bool) -> bool {
    let m = if cos_v < 0.0 { -m } else { m };
    v.dot(m) > 0.0
        && if reflection {
            l.dot(m) > 0.0
        } else {
            l.dot(-m) > 0.0
        }
}

/// Burley's GTR1 distribution (the clearcoat's, isotropic), roughness `alpha`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Gtr1 {
    alpha2: f32,
}

impl Gtr1 {
    /// The clearcoat's distribution for `clearcoat_gloss`: alpha from 0.1 (gloss 0) down
    /// to 0.001 (gloss 1).
    #[inline]
    pub(super) fn for_gloss(gloss: f32) -> Gtr1 {
        let a = lerp(0.1, 0.001, gloss);
        Gtr1 { alpha2: a * a }
    }

    /// The density of normals `m` (0 where `D cos` < 1e-20).
    #[inline]
    pub(super) fn d(&self, m: Vec3) -> f32 {
        let a2 = self.alpha2;
        let c = m.z;
        let r = (a2 - 1.0) / (PI * a2.ln() * (1.0 + (a2 - 1.0) * c * c));
        if r * c > 1e-20 { r } else { 0.0 }
    }

    /// The density of [`Gtr1::sample`]'s normals, `D(m) cos theta_m`.
    #[inline]
    pub(super) fn pdf(&self, m: Vec3) -> f32 {
        if m.z < 0.0 { 0.0 } else { m.z * self.d(m) }
    }

    /// A normal of density `D cos`: `u.x` the azimuth, `u.y` the polar angle by the
    /// closed-form inverse `cos^2 = (1 - alpha^(2 (1 - u))) / (1 - alpha^2)`.
    #[inline]
    pub(super) fn sample(&self, u: glam::Vec2) -> Vec3 {
        let (sin_phi, cos_phi) = (2.0 * PI * u.x).sin_cos();
        let a2 = self.alpha2;
        let cos2 = (1.0 - a2.powf(1.0 - u.y)) / (1.0 - a2);
        let sin = (1.0 - cos2).max(0.0).sqrt();
        Vec3::new(cos_phi * sin, sin_phi * sin, cos2.max(0.0).sqrt())
    }
}

/// Smith's GGX masking of `v` by normals `m`, roughness `alpha` (isotropic).
#[inline]
fn smith_ggx1(v: Vec3, m: Vec3, alpha: f32) -> f32 {
    if v.dot(m) * v.z <= 0.0 {
        return 0.0;
    }
    if v.z == 1.0 {
        return 1.0;
    }
    let c2 = v.z * v.z;
    let tan2 = (1.0 - c2) / c2;
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

/// The clearcoat's separable masking-shadowing: GGX of roughness 0.25, as Burley.
#[inline]
pub(super) fn clearcoat_g(v: Vec3, l: Vec3, m: Vec3) -> f32 {
    smith_ggx1(v, m, 0.25) * smith_ggx1(l, m, 0.25)
}

/// Burley's diffuse with retro-reflection, blended towards the Hanrahan-Krueger fake
/// subsurface by `flatness`, without the colour and the weight: `(f_d + f_r) / pi`
/// lerped to `f_ss / pi`, times `|cos_l|`. `cos_d` is the half vector's cosine with `l`.
#[inline]
pub(super) fn diffuse(cos_v: f32, cos_l: f32, cos_d: f32, roughness: f32, flatness: f32) -> f32 {
    let (fo, fi) = (schlick_weight(cos_l.abs()), schlick_weight(cos_v.abs()));
    let f_diff = (1.0 - 0.5 * fi) * (1.0 - 0.5 * fo);
    let rr = 2.0 * roughness * cos_d * cos_d;
    let f_retro = rr * (fo + fi + fo * fi * (rr - 1.0));
    let f = if flatness != 0.0 {
        let fss90 = rr / 2.0;
        let fss = lerp(1.0, fss90, fo) * lerp(1.0, fss90, fi);
        let f_ss = 1.25 * (fss * (1.0 / (cos_l.abs() + cos_v.abs()) - 0.5) + 0.5);
        lerp(f_diff + f_retro, f_ss, flatness)
    } else {
        f_diff + f_retro
    };
    cos_l.abs() * FRAC_1_PI * f
}

/// The sheen lobe's value without its weight: Schlick's weight of `cos_d`, tinted
/// towards the base colour's hue by `sheen_tint`, times `|cos_l|`.
#[inline]
pub(super) fn sheen(base_color: Rgb, sheen_tint: f32, cos_d: f32, cos_l: f32) -> Rgb {
    let c = if sheen_tint != 0.0 {
        lerp_rgb(Rgb::ONE, tint(base_color), sheen_tint)
    } else {
        Rgb::ONE
    };
    c * (schlick_weight(cos_d.abs()) * cos_l.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand values: Schlick's weight, r0 of glass, Fresnel at normal incidence and past
    /// the critical angle, the remapped roughness.
    #[test]
    fn hand_values() {
        assert_eq!(schlick_weight(1.0), 0.0);
        assert_eq!(schlick_weight(0.0), 1.0);
        assert!((schlick_weight(0.5) - 1.0 / 32.0).abs() < 1e-7);
        assert!((schlick_r0(1.5) - 0.04).abs() < 1e-7);
        let (r, ct, eta_it, _) = fresnel(1.0, 1.5);
        assert!((r - 0.04).abs() < 1e-6 && (ct + 1.0).abs() < 1e-6 && eta_it == 1.5);
        // From inside at 60 degrees (sin 0.87 > 1 / 1.5): total internal reflection.
        assert_eq!(fresnel(-0.5, 1.5).0, 1.0);
        assert_eq!(fresnel(0.3, 1.0).0, 0.0);
        assert_eq!(dist_params(0.0, 0.5, false), (0.25, 0.25));
        let (au, av) = dist_params(1.0, 0.5, true);
        assert!(
            (au - 0.25 / 0.1f32.sqrt()).abs() < 1e-6 && (av - 0.25 * 0.1f32.sqrt()).abs() < 1e-6
        );
        // Schlick at normal incidence is r0, at grazing 1.
        let r0 = Rgb::new(0.1, 0.5, 0.9);
        assert!((calc_schlick(r0, 1.0, 1.5) - r0).abs().max_element() < 1e-7);
        assert!((calc_schlick(r0, 0.0, 1.5) - Rgb::ONE).abs().max_element() < 1e-7);
    }

    /// GTR1's `D cos` integrates to 1 (midpoint rule in cos theta).
    #[test]
    fn gtr1_is_normalised() {
        for gloss in [0.0, 0.5, 0.9] {
            let d = Gtr1::for_gloss(gloss);
            let n = 200_000;
            let sum: f64 = (0..n)
                .map(|i| {
                    let z = (i as f32 + 0.5) / n as f32;
                    let m = Vec3::new((1.0 - z * z).sqrt(), 0.0, z);
                    f64::from(d.pdf(m)) * 2.0 * std::f64::consts::PI / n as f64
                })
                .sum();
            assert!((sum - 1.0).abs() < 2e-3, "gloss {gloss}: {sum}");
        }
    }
}
