//! A triangle sampled by the solid angle it subtends at a point: Arvo's (1995) uniform
//! sampling of a spherical triangle and its inverse, the solid angle itself (Van
//! Oosterom and Strackee 1983), and the bilinear warp of the unit square by the
//! receiver's cosine at the triangle's vertices that pbrt-v4 puts in front of it.
//!
//! The sample square (u0, u1) maps to the spherical triangle (a, b, c) of the unit
//! directions to the vertices: u0 is the fraction of the area cut off by the arc from b
//! to a point c' on the arc a-c, u1 the position along the arc from b to c' (1 - cos of
//! the angle from b, scaled). So (0, 0) and (1, 0) map to b, (0, 1) to a and (1, 1) to
//! c: the warp's corners are the cosines towards vertices 1, 1, 0 and 2.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

/// The largest f32 below 1.
pub(super) const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// The angle between unit vectors, accurate near 0 and pi (unlike acos of the dot).
#[inline]
fn angle_between(v: Vec3, w: Vec3) -> f32 {
    if v.dot(w) < 0.0 {
        PI - 2.0 * ((v + w).length() / 2.0).min(1.0).asin()
    } else {
        2.0 * ((w - v).length() / 2.0).min(1.0).asin()
    }
}

/// `v` less its part along unit `w`.
#[inline]
fn gram_schmidt(v: Vec3, w: Vec3) -> Vec3 {
    v - v.dot(w) * w
}

/// The solid angle triangle `t` subtends at `p`, and whether `p` is on the side its
/// winding's normal points to. The triple product comes from the edges, not from unit
/// directions, so it keeps its precision for a far triangle.
#[inline]
pub(super) fn solid_angle(t: &[Vec3; 3], p: Vec3) -> (f32, bool) {
    let (a, b, c) = (t[0] - p, t[1] - p, t[2] - p);
    let triple = a.dot((t[1] - t[0]).cross(t[2] - t[0]));
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    let omega = 2.0 * triple.abs().atan2(den);
    let omega = if omega.is_finite() { omega } else { 0.0 };
    (omega, triple < 0.0)
}

/// The spherical triangle of `t` seen from `p`: unit directions to the vertices, the
/// normals of the planes through pairs of them, the angle at `a` and the area.
struct Spherical {
    a: Vec3,
    b: Vec3,
    c: Vec3,
    n_ab: Vec3,
    alpha: f32,
    area: f32,
}

impl Spherical {
    #[inline]
    fn new(t: &[Vec3; 3], p: Vec3) -> Option<Spherical> {
        let a = (t[0] - p).normalize_or_zero();
        let b = (t[1] - p).normalize_or_zero();
        let c = (t[2] - p).normalize_or_zero();
        let n_ab = a.cross(b).normalize_or_zero();
        let n_bc = b.cross(c).normalize_or_zero();
        let n_ca = c.cross(a).normalize_or_zero();
        if n_ab == Vec3::ZERO || n_bc == Vec3::ZERO || n_ca == Vec3::ZERO {
            return None;
        }
        let alpha = angle_between(n_ab, -n_ca);
        let beta = angle_between(n_bc, -n_ab);
        let gamma = angle_between(n_ca, -n_bc);
        let area = alpha + beta + gamma - PI;
        (area > 0.0).then_some(Spherical {
            a,
            b,
            c,
            n_ab,
            alpha,
            area,
        })
    }
}

/// The barycentrics of the point of `t` in the direction `Arvo(u)` from `p`, uniform in
/// solid angle over the triangle; None when the triangle is degenerate seen from `p`.
#[inline]
pub(super) fn sample(t: &[Vec3; 3], p: Vec3, u: Vec2) -> Option<[f32; 3]> {
    let Spherical {
        a,
        b,
        c,
        alpha,
        area,
        ..
    } = Spherical::new(t, p)?;
    // The sub-triangle (a, b, c') of area u0 * area: solve for cos of the arc a-c'.
    let (s, co) = (u.x * area - alpha).sin_cos();
    let (sin_alpha, cos_alpha) = alpha.sin_cos();
    let k1 = co - cos_alpha;
    let k2 = s + sin_alpha * a.dot(b);
    let q = ((k2 * co - k1 * s) * cos_alpha - k2) / ((k2 * s + k1 * co) * sin_alpha);
    if q.is_nan() {
        return None;
    }
    let q = q.clamp(-1.0, 1.0);
    let cp = q * a + (1.0 - q * q).max(0.0).sqrt() * gram_schmidt(c, a).normalize_or_zero();
    // Along the arc from b to c', uniform in area.
    let z = 1.0 - u.y * (1.0 - cp.dot(b));
    let w = z * b + (1.0 - z * z).max(0.0).sqrt() * gram_schmidt(cp, b).normalize_or_zero();
    // Where the ray p + s w meets the triangle's plane.
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let s1 = w.cross(e2);
    let div = s1.dot(e1);
    if div == 0.0 || !div.is_finite() {
        return None;
    }
    let d = p - t[0];
    let mut b1 = (d.dot(s1) / div).clamp(0.0, 1.0);
    let mut b2 = (w.dot(d.cross(e1)) / div).clamp(0.0, 1.0);
    if b1 + b2 > 1.0 {
        let sum = b1 + b2;
        b1 /= sum;
        b2 /= sum;
    }
    Some([1.0 - b1 - b2, b1, b2])
}

/// The sample square's point that [`sample`] maps to unit direction `w` from `p`
/// (clamped to the square; the centre for a degenerate triangle).
#[inline]
pub(super) fn invert(t: &[Vec3; 3], p: Vec3, w: Vec3) -> Vec2 {
    let Some(Spherical {
        a,
        b,
        c,
        n_ab,
        alpha,
        area,
    }) = Spherical::new(t, p)
    else {
        return Vec2::splat(0.5);
    };
    // c': where the great circle through b and w meets the arc a-c.
    let mut cp = b.cross(w).cross(c.cross(a)).normalize_or_zero();
    if cp.dot(a + c) < 0.0 {
        cp = -cp;
    }
    // The area of (a, b, c'); none where c' is a to within 1e-6 rad (pbrt-v4 cuts at
    // 0.1 degree, which for a small triangle is a good part of its arc a-c).
    let n_acp = a.cross(cp);
    let u0 = if n_acp.length_squared() < 1e-12 {
        0.0
    } else {
        let n_cpb = cp.cross(b).normalize_or_zero();
        if n_cpb == Vec3::ZERO {
            return Vec2::splat(0.5);
        }
        let n_acp = n_acp.normalize();
        let sub = alpha + angle_between(n_ab, n_cpb) + angle_between(n_acp, -n_cpb) - PI;
        sub / area
    };
    let u1 = (1.0 - w.dot(b)) / (1.0 - cp.dot(b));
    let u1 = if u1.is_finite() { u1 } else { 0.0 };
    Vec2::new(u0.clamp(0.0, 1.0), u1.clamp(0.0, 1.0))
}

/// The weights of the bilinear warp for a receiver with unit normal `n` at `p`: the
/// cosine towards each corner's vertex (1, 1, 0, 2), at least 0.01 so that no part of
/// the triangle goes unsampled (below the horizon the BSDF may still reflect a little
/// through its shading normal).
#[inline]
pub(super) fn warp_weights(t: &[Vec3; 3], p: Vec3, n: Vec3) -> [f32; 4] {
    let cos = |v: Vec3| n.dot((v - p).normalize_or_zero()).max(0.01);
    let (c0, c1, c2) = (cos(t[0]), cos(t[1]), cos(t[2]));
    [c1, c1, c0, c2]
}

#[inline]
fn lerp(t: f32, a: f32, b: f32) -> f32 {
    (1.0 - t) * a + t * b
}

/// A sample of the density proportional to `lerp(x, a, b)` on [0, 1].
#[inline]
fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    if u == 0.0 && a == 0.0 {
        return 0.0;
    }
    let x = u * (a + b) / (a + lerp(u, a * a, b * b).sqrt());
    x.min(ONE_MINUS_EPSILON)
}

/// A sample of the density on the unit square proportional to the bilinear
/// interpolation of `w` at the corners (0, 0), (1, 0), (0, 1), (1, 1): y by its
/// marginal, then x given y.
#[inline]
pub(super) fn sample_bilinear(u: Vec2, w: [f32; 4]) -> Vec2 {
    let y = sample_linear(u.y, w[0] + w[1], w[2] + w[3]);
    let x = sample_linear(u.x, lerp(y, w[0], w[2]), lerp(y, w[1], w[3]));
    Vec2::new(x, y)
}

/// The density of [`sample_bilinear`] at `p`.
#[inline]
pub(super) fn bilinear_pdf(p: Vec2, w: [f32; 4]) -> f32 {
    if !(0.0..=1.0).contains(&p.x) || !(0.0..=1.0).contains(&p.y) {
        return 0.0;
    }
    let sum = w[0] + w[1] + w[2] + w[3];
    if sum == 0.0 {
        return 1.0;
    }
    4.0 * ((1.0 - p.x) * (1.0 - p.y) * w[0]
        + p.x * (1.0 - p.y) * w[1]
        + (1.0 - p.x) * p.y * w[2]
        + p.x * p.y * w[3])
        / sum
}
