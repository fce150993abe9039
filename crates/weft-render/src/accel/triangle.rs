//! The watertight ray-triangle test (Woop, Benthin and Wald 2013, with pbrt-v4's
//! conservative error bounds) and the triangle records it reads.

use glam::Vec3A;

use super::stats::{self, Outcome};
use crate::math::gamma;

/// A triangle in world space, stored in BVH leaf order for cache-friendly traversal: 36
/// bytes of plain arrays, so that the watertight test's axis permutation is three
/// indexed loads per vertex (a runtime index into a SIMD vector is a branch per lane).
#[derive(Clone, Copy, Debug)]
pub(super) struct TriRecord {
    /// The three vertices.
    pub(super) p: [[f32; 3]; 3],
}

/// The result of a watertight test: distance and barycentrics.
#[derive(Clone, Copy, Debug)]
pub struct TriangleIntersection {
    /// Parametric distance.
    pub t: f32,
    /// Barycentrics.
    pub b: [f32; 3],
}

/// The axis along which a direction is largest in magnitude (the ties as pbrt-v4's
/// `MaxComponentIndex(Abs(d))`): the ray's z axis in the watertight test, which fixes the
/// permutation `(kx, ky, kz)` with `kx = kz + 1`, `ky = kx + 1` (mod 3).
#[inline(always)]
pub(super) fn dominant_axis(d: Vec3A) -> usize {
    let ad = d.abs();
    if ad.x > ad.y {
        if ad.x > ad.z { 0 } else { 2 }
    } else if ad.y > ad.z {
        1
    } else {
        2
    }
}

/// Per-ray constants of the watertight test for the axis permutation `(KX, KY, KZ)`
/// (from [`dominant_axis`]): the permuted origin and the shear that maps the ray onto +z.
/// The permutation is a type parameter, so that a query is compiled once per
/// permutation and every index into a vertex or the ray is a constant (no branch per
/// triangle, no runtime index into a SIMD vector).
#[derive(Clone, Copy, Debug)]
pub(super) struct RayShear<const KX: usize, const KY: usize, const KZ: usize> {
    /// The origin, permuted: `(o[kx], o[ky], o[kz])`.
    o: [f32; 3],
    s: Vec3A,
}

impl<const KX: usize, const KY: usize, const KZ: usize> RayShear<KX, KY, KZ> {
    /// The constants for a ray; `None` for a direction with no `KZ` component (a zero
    /// direction, when `KZ` is its dominant axis).
    #[inline(always)]
    pub(super) fn new(o: Vec3A, d: Vec3A) -> Option<Self> {
        let dz = d[KZ];
        if dz == 0.0 {
            return None;
        }
        Some(RayShear {
            o: [o[KX], o[KY], o[KZ]],
            s: Vec3A::new(-d[KX] / dz, -d[KY] / dz, 1.0 / dz),
        })
    }

    /// Watertight ray-triangle intersection (Woop, Benthin and Wald 2013, as in pbrt-v4)
    /// against a triangle given as arrays: rays through a shared edge or vertex hit at
    /// least one of the triangles; `t` is accepted only when it is provably positive under
    /// the error bounds.
    #[inline(always)]
    pub(super) fn intersect(&self, t_max: f32, p: &[[f32; 3]; 3]) -> Option<TriangleIntersection> {
        sheared::<KX, KY, KZ>(self, t_max, p)
    }
}

/// The watertight test of one ray against one triangle (the permutation chosen here):
/// for tests and brute-force checks.
#[cfg(test)]
pub(super) fn intersect_triangle(
    o: Vec3A,
    d: Vec3A,
    t_max: f32,
    p0: Vec3A,
    p1: Vec3A,
    p2: Vec3A,
) -> Option<TriangleIntersection> {
    let p = [p0.into(), p1.into(), p2.into()];
    match dominant_axis(d) {
        0 => RayShear::<1, 2, 0>::new(o, d)?.intersect(t_max, &p),
        1 => RayShear::<2, 0, 1>::new(o, d)?.intersect(t_max, &p),
        _ => RayShear::<0, 1, 2>::new(o, d)?.intersect(t_max, &p),
    }
}

/// [`RayShear::intersect`]: permute, translate to the ray origin, then shear so the ray
/// runs along +z (the same operations as translating first: each component is one
/// subtraction).
#[inline(always)]
fn sheared<const KX: usize, const KY: usize, const KZ: usize>(
    r: &RayShear<KX, KY, KZ>,
    t_max: f32,
    p: &[[f32; 3]; 3],
) -> Option<TriangleIntersection> {
    let [ox, oy, oz] = r.o;
    let perm = |v: &[f32; 3]| Vec3A::new(v[KX] - ox, v[KY] - oy, v[KZ] - oz);
    let mut a = perm(&p[0]);
    let mut b = perm(&p[1]);
    let mut c = perm(&p[2]);
    let (sx, sy, sz) = (r.s.x, r.s.y, r.s.z);
    a.x += sx * a.z;
    a.y += sy * a.z;
    b.x += sx * b.z;
    b.y += sy * b.z;
    c.x += sx * c.z;
    c.y += sy * c.z;

    // Edge functions; products of f32 are exact in f64, so the sign is right even where
    // the f32 result would round to zero.
    let edge = |p: Vec3A, q: Vec3A| (p.x as f64 * q.y as f64 - p.y as f64 * q.x as f64) as f32;
    let e0 = edge(b, c);
    let e1 = edge(c, a);
    let e2 = edge(a, b);
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        stats::outcome(Outcome::Missed);
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        stats::outcome(Outcome::Behind);
        return None;
    }

    // Scaled distance, compared against the range without dividing.
    a.z *= sz;
    b.z *= sz;
    c.z *= sz;
    let t_scaled = e0 * a.z + e1 * b.z + e2 * c.z;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        stats::outcome(if t_scaled >= 0.0 {
            Outcome::Behind
        } else {
            Outcome::Beyond
        });
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        stats::outcome(if t_scaled <= 0.0 {
            Outcome::Behind
        } else {
            Outcome::Beyond
        });
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if t.partial_cmp(&t_max) != Some(std::cmp::Ordering::Less) {
        stats::outcome(Outcome::Beyond);
        return None;
    }

    // Conservative bound on the error of t: reject hits that might be at t <= 0.
    let max_zt = a.z.abs().max(b.z.abs()).max(c.z.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = a.x.abs().max(b.x.abs()).max(c.x.abs());
    let max_yt = a.y.abs().max(b.y.abs()).max(c.y.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if t <= delta_t {
        stats::outcome(Outcome::Behind);
        return None;
    }
    stats::outcome(Outcome::Hit);
    Some(TriangleIntersection {
        t,
        b: [e0 * inv_det, e1 * inv_det, e2 * inv_det],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_inside_misses_outside() {
        let (p0, p1, p2) = (
            Vec3A::new(0.0, 0.0, 0.0),
            Vec3A::new(1.0, 0.0, 0.0),
            Vec3A::new(0.0, 1.0, 0.0),
        );
        let h = intersect_triangle(
            Vec3A::new(0.25, 0.25, 1.0),
            -Vec3A::Z,
            f32::INFINITY,
            p0,
            p1,
            p2,
        )
        .unwrap();
        assert!((h.t - 1.0).abs() < 1e-6);
        assert!((h.b[1] - 0.25).abs() < 1e-6 && (h.b[2] - 0.25).abs() < 1e-6);
        assert!(
            intersect_triangle(
                Vec3A::new(0.8, 0.8, 1.0),
                -Vec3A::Z,
                f32::INFINITY,
                p0,
                p1,
                p2
            )
            .is_none()
        );
        // Behind the origin, or beyond t_max.
        assert!(
            intersect_triangle(
                Vec3A::new(0.25, 0.25, 1.0),
                Vec3A::Z,
                f32::INFINITY,
                p0,
                p1,
                p2
            )
            .is_none()
        );
        assert!(
            intersect_triangle(Vec3A::new(0.25, 0.25, 1.0), -Vec3A::Z, 0.5, p0, p1, p2).is_none()
        );
    }

    #[test]
    fn shared_edge_is_watertight() {
        // Two triangles sharing the diagonal of the unit square; rays exactly through the
        // diagonal must hit at least one of them.
        let q = [
            Vec3A::new(0.0, 0.0, 0.0),
            Vec3A::new(1.0, 0.0, 0.0),
            Vec3A::new(1.0, 1.0, 0.0),
            Vec3A::new(0.0, 1.0, 0.0),
        ];
        for i in 1..200 {
            let s = i as f32 / 200.0;
            let d = Vec3A::new(0.013, -0.007, -1.0);
            let o = Vec3A::new(s, s, 0.0) - d;
            let a = intersect_triangle(o, d, f32::INFINITY, q[0], q[1], q[2]);
            let b = intersect_triangle(o, d, f32::INFINITY, q[0], q[2], q[3]);
            assert!(a.is_some() || b.is_some(), "gap at s = {s}");
        }
    }

    #[test]
    fn each_axis_permutation_hits() {
        // A ray mostly along each axis (each of the three permutations) through a triangle
        // across that axis at distance 2, at barycentrics (0.5, 0.25, 0.25).
        for axis in 0..3 {
            let e = |i: usize| Vec3A::from_array(std::array::from_fn(|k| f32::from(k == i)));
            let (n, u, v) = (e(axis), e((axis + 1) % 3), e((axis + 2) % 3));
            let (p0, p1, p2) = (n * 2.0, n * 2.0 + u, n * 2.0 + v);
            let o = Vec3A::ZERO + u * 0.25 + v * 0.25;
            let d = n + u * 0.01;
            let h = intersect_triangle(o, d, f32::INFINITY, p0, p1, p2).unwrap();
            assert!((h.t - 2.0).abs() < 1e-6, "axis {axis}: t {}", h.t);
            let want = [0.5 - 0.02, 0.25 + 0.02, 0.25];
            for k in 0..3 {
                assert!((h.b[k] - want[k]).abs() < 1e-5, "axis {axis}: b {:?}", h.b);
            }
            assert!(intersect_triangle(o, -d, f32::INFINITY, p0, p1, p2).is_none());
        }
    }
}
