//! Orthonormal shading frames.

use glam::{Vec3, Vec3A};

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
        Frame::from_normal_tangent_lanes(n.into(), t.into())
    }

    /// [`Frame::from_normal_tangent`] of a normal and a tangent hint held in SIMD lanes.
    /// `Vec3A` makes the same IEEE operations per component as `Vec3`, in the same order
    /// (dot products sum x, y, then z; the cross product's terms are the same products),
    /// so the frame is the same bit for bit, in about half the instructions.
    #[inline]
    pub fn from_normal_tangent_lanes(n: Vec3A, t: Vec3A) -> Frame {
        let tx = t - n * n.dot(t);
        let len2 = tx.length_squared();
        if len2 > 1e-12 && len2.is_finite() {
            let x = tx / len2.sqrt();
            Frame {
                x: x.into(),
                y: n.cross(x).into(),
                z: n.into(),
            }
        } else {
            Frame::from_normal(n.into())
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

    /// Local to world (in `Vec3A` lanes: per component the same products, summed x, y,
    /// then z, as in `Vec3`, so the same bits).
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        let [x, y, z] = [self.x, self.y, self.z].map(Vec3A::from);
        (x * v.x + y * v.y + z * v.z).into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// The frame of [`Frame::from_normal_tangent`] as it was written in `Vec3`, the
    /// reference the lanes are held to.
    fn from_normal_tangent_scalar(n: Vec3, t: Vec3) -> Frame {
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

    /// `to_world` in lanes has the bits of the sum written in `Vec3`, for frames of
    /// random normals and tangents and random local directions.
    #[test]
    fn to_world_in_lanes_is_the_scalar_sum_bit_for_bit() {
        let mut rng = crate::Pcg32::new(12);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        for _ in 0..20_000 {
            let f = Frame::from_normal_tangent(v().normalize_or(Vec3::Z), v());
            let d = v() * 3.0;
            let want = f.x * d.x + f.y * d.y + f.z * d.z;
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            assert_eq!(bits(f.to_world(d)), bits(want), "{d}");
        }
    }

    /// The frame made in lanes has the bits of the one made component by component:
    /// random unit normals with random, parallel, tiny, zero, huge and NaN tangent hints.
    #[test]
    fn the_frame_in_lanes_is_the_scalar_frame_bit_for_bit() {
        let bits = |f: Frame| [f.x, f.y, f.z].map(|v| v.to_array().map(f32::to_bits));
        let mut rng = crate::Pcg32::new(11);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        for i in 0..20_000 {
            let n = v().normalize_or(Vec3::Z);
            let t = match i % 8 {
                0 => n * 3.0,
                1 => v() * 1e-7,
                2 => Vec3::ZERO,
                3 => v() * 1e30,
                4 => Vec3::new(f32::NAN, 0.0, 1.0),
                _ => v(),
            };
            let want = from_normal_tangent_scalar(n, t);
            assert_eq!(
                bits(Frame::from_normal_tangent(n, t)),
                bits(want),
                "{n} {t}"
            );
        }
    }
}
