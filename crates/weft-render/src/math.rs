//! Small numeric helpers: shading frames, warps from the unit square, MIS weights,
//! floating-point error bounds and robust ray offsetting (pbrt-v4, section 6.8).

use glam::{Vec2, Vec3};

/// The pbrt-v4 error-bound factor `gamma(n) = n eps / (1 - n eps)`, with `eps` half an ulp of 1.
#[inline]
pub fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5 * n as f32;
    e / (1.0 - e)
}

/// The next representable f32 above `v` (infinity stays infinity).
#[inline]
pub fn next_float_up(v: f32) -> f32 {
    if v.is_infinite() && v > 0.0 {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    f32::from_bits(bits)
}

/// The next representable f32 below `v`.
#[inline]
pub fn next_float_down(v: f32) -> f32 {
    if v.is_infinite() && v < 0.0 {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
    f32::from_bits(bits)
}

/// Offset a ray origin `p` with absolute error bound `p_error` along the geometric normal
/// `n` to the side of `w`, far enough that the new ray cannot re-hit the surface it leaves
/// (pbrt-v4 `OffsetRayOrigin`): the offset scales with the error bound, not a fixed epsilon.
#[inline]
pub fn offset_ray_origin(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(p_error);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    // Round away from p so the offset is not lost to rounding.
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_float_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_float_down(po[i]);
        }
    }
    po
}

/// An orthonormal frame; `z` is the normal. Converts between world and local coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// First tangent (the thread set 1 direction `u` for cloth).
    pub x: Vec3,
    /// Second tangent, `z x x`.
    pub y: Vec3,
    /// Normal.
    pub z: Vec3,
}

impl Frame {
    /// A frame from a unit normal and a tangent hint; the hint is made orthogonal to `n`
    /// (Gram-Schmidt). Falls back to an arbitrary tangent when the hint is parallel to `n`.
    #[inline]
    pub fn from_normal_tangent(n: Vec3, t: Vec3) -> Frame {
        let tx = t - n * n.dot(t);
        let len2 = tx.length_squared();
        if len2 > 1e-12 && len2.is_finite() {
            let x = tx / len2.sqrt();
            Frame {
                x,
                y: n.cross(x),
                z: n,
            }
        } else {
            Frame::from_normal(n)
        }
    }

    /// A frame around a unit normal with an arbitrary but deterministic tangent
    /// (Duff et al. 2017).
    #[inline]
    pub fn from_normal(n: Vec3) -> Frame {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let x = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let y = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { x, y, z: n }
    }

    /// World to local.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    /// Local to world.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

/// Concentric map of the unit square to the unit disk (Shirley and Chiu).
#[inline]
pub fn sample_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, std::f32::consts::FRAC_PI_4 * (o.y / o.x))
    } else {
        (
            o.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (o.x / o.y),
        )
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

/// Cosine-weighted direction on the upper (z > 0) hemisphere; pdf `z / pi`.
#[inline]
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_disk_concentric(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// Uniform direction on the unit sphere; pdf `1 / (4 pi)`.
#[inline]
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform barycentrics on a triangle (Heitz 2019 low-distortion map); returns (b0, b1).
#[inline]
pub fn sample_uniform_triangle(u: Vec2) -> (f32, f32) {
    let (b0, b1);
    if u.x < u.y {
        b0 = u.x / 2.0;
        b1 = u.y - b0;
    } else {
        b1 = u.y / 2.0;
        b0 = u.x - b1;
    }
    (b0, b1)
}

/// The power heuristic with exponent 2 for two strategies with one sample each.
#[inline]
pub fn power_heuristic(pdf_f: f32, pdf_g: f32) -> f32 {
    let f = pdf_f * pdf_f;
    let g = pdf_g * pdf_g;
    if f.is_infinite() {
        return 1.0;
    }
    if f + g == 0.0 {
        return 0.0;
    }
    f / (f + g)
}

/// Rec. 709 luminance of a linear RGB colour.
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Reflect `w` about `n` (both pointing away from the surface).
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    -w + 2.0 * w.dot(n) * n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float_moves_one_ulp() {
        assert!(next_float_up(1.0) > 1.0);
        assert!(next_float_down(1.0) < 1.0);
        assert!(next_float_up(0.0) > 0.0);
        assert!(next_float_down(0.0) < 0.0);
        assert!(next_float_up(-1.0) > -1.0);
    }

    #[test]
    fn frames_are_orthonormal() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
        ] {
            let f = Frame::from_normal(n);
            assert!((f.x.dot(f.y)).abs() < 1e-5 && (f.x.dot(f.z)).abs() < 1e-5);
            assert!((f.x.cross(f.y) - f.z).length() < 1e-5);
            let v = Vec3::new(0.1, 0.7, -0.2);
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-5);
        }
        let f = Frame::from_normal_tangent(Vec3::Z, Vec3::new(1.0, 0.0, 0.5));
        assert!((f.x - Vec3::X).length() < 1e-6 && (f.y - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn offset_leaves_the_error_box() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        let e = Vec3::splat(1e-6);
        let po = offset_ray_origin(p, e, Vec3::Z, Vec3::Z);
        assert!(po.z - p.z >= 1e-6);
        let po = offset_ray_origin(p, e, Vec3::Z, -Vec3::Z);
        assert!(p.z - po.z >= 1e-6);
    }
}
