//! The GGX (Trowbridge-Reitz) isotropic microfacet distribution: normal density `d`,
//! Smith masking `lambda`, `g1`, `g`, and visible-normal sampling (Heitz 2018), in the
//! local frame with the macro-surface normal +z. `alpha` is the GGX roughness (> 0).

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use weft_core::sample_disk_concentric;

/// Density of microfacet normals `wm`.
#[inline]
pub fn d(wm: Vec3, alpha: f32) -> f32 {
    let cos2 = wm.z * wm.z;
    if cos2 <= 0.0 {
        return 0.0;
    }
    let tan2 = (1.0 - cos2) / cos2;
    let a2 = alpha * alpha;
    let e = 1.0 + tan2 / a2;
    1.0 / (PI * a2 * cos2 * cos2 * e * e)
}

/// Smith's auxiliary function for direction `w`.
#[inline]
pub fn lambda(w: Vec3, alpha: f32) -> f32 {
    let cos2 = w.z * w.z;
    if cos2 <= 0.0 {
        return f32::INFINITY;
    }
    let tan2 = (1.0 - cos2).max(0.0) / cos2;
    ((1.0 + alpha * alpha * tan2).sqrt() - 1.0) / 2.0
}

/// Masking of direction `w`.
#[inline]
pub fn g1(w: Vec3, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda(w, alpha))
}

/// Height-correlated masking-shadowing of the pair.
#[inline]
pub fn g(wo: Vec3, wi: Vec3, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda(wo, alpha) + lambda(wi, alpha))
}

/// Density of visible normals seen from `wo` (z > 0).
#[inline]
pub fn pdf_visible(wo: Vec3, wm: Vec3, alpha: f32) -> f32 {
    g1(wo, alpha) / wo.z * d(wm, alpha) * wo.dot(wm).abs()
}

/// Sample a visible normal (Heitz 2018), `wo.z > 0`.
#[inline]
pub fn sample_visible(wo: Vec3, u: Vec2, alpha: f32) -> Vec3 {
    let wh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
    let t1 = if wh.z < 0.99999 {
        Vec3::Z.cross(wh).normalize()
    } else {
        Vec3::X
    };
    let t2 = wh.cross(t1);
    let mut p = sample_disk_concentric(u);
    let h = (1.0 - p.x * p.x).max(0.0).sqrt();
    let s = (1.0 + wh.z) / 2.0;
    p.y = h + s * (p.y - h);
    let pz = (1.0 - p.length_squared()).max(0.0).sqrt();
    let nh = p.x * t1 + p.y * t2 + pz * wh;
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(1e-6)).normalize()
}

/// Reflect `w` about `n` (both pointing away from the surface).
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    -w + 2.0 * w.dot(n) * n
}
