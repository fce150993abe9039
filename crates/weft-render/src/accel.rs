//! Ray-scene intersection: a compressed wide BVH (CWBVH, from the `obvhs` crate) over all
//! triangles of the scene, with our own watertight ray-triangle test.
//!
//! Why obvhs: it is the maintained Rust BVH crate with a fast builder (PLOC with
//! reinsertion), an 8-wide compressed node layout (80 bytes per node) and SIMD CPU
//! traversal, and it works on glam types, which we use everywhere. Its traversal takes a
//! closure for the primitive test, so the triangle test (watertight, with pbrt-v4's
//! conservative error bounds) stays ours.

use std::time::{Duration, Instant};

// `UVec2` is named (unqualified) by obvhs's `traverse!` macro.
use glam::{UVec2, Vec3, Vec3A};
use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::cwbvh::{Traversal, node::CwBvhNode};
use obvhs::{Boundable, BvhBuildParams, aabb::Aabb, ray::Ray as BvhRay, triangle::Triangle};

use weft_core::Ray;

use crate::math::gamma;

mod median;

/// A triangle in world space, stored in BVH leaf order for cache-friendly traversal: 36
/// bytes of plain arrays, so that the watertight test's axis permutation is three
/// indexed loads per vertex (a runtime index into a SIMD vector is a branch per lane).
#[derive(Clone, Copy, Debug)]
struct TriRecord {
    p: [[f32; 3]; 3],
}

/// The closest hit along a ray.
#[derive(Clone, Copy, Debug)]
pub struct TriHit {
    /// Global triangle index.
    pub prim: u32,
    /// Parametric distance.
    pub t: f32,
    /// Barycentric coordinates of the hit (b0 + b1 + b2 = 1).
    pub b: [f32; 3],
}

/// The result of a watertight test: distance and barycentrics.
#[derive(Clone, Copy, Debug)]
pub struct TriangleIntersection {
    /// Parametric distance.
    pub t: f32,
    /// Barycentrics.
    pub b: [f32; 3],
}

/// Per-ray constants of the watertight test: the axis permutation that makes |d.z|
/// largest and the shear that maps the ray onto +z (computed once per ray).
#[derive(Clone, Copy, Debug)]
pub struct RayShear {
    /// The origin, permuted: `(o[kx], o[ky], o[kz])`.
    o: [f32; 3],
    k: [usize; 3],
    s: Vec3A,
}

impl RayShear {
    /// The constants for a ray; `None` for a zero direction.
    #[inline]
    pub fn new(o: Vec3A, d: Vec3A) -> Option<RayShear> {
        let ad = d.abs();
        let kz = if ad.x > ad.y {
            if ad.x > ad.z { 0 } else { 2 }
        } else if ad.y > ad.z {
            1
        } else {
            2
        };
        let kx = if kz == 2 { 0 } else { kz + 1 };
        let ky = if kx == 2 { 0 } else { kx + 1 };
        let dz = d[kz];
        if dz == 0.0 {
            return None;
        }
        Some(RayShear {
            o: [o[kx], o[ky], o[kz]],
            k: [kx, ky, kz],
            s: Vec3A::new(-d[kx] / dz, -d[ky] / dz, 1.0 / dz),
        })
    }
}

/// The watertight test of one ray against one triangle, for tests.
#[cfg(test)]
fn intersect_triangle(
    o: Vec3A,
    d: Vec3A,
    t_max: f32,
    p0: Vec3A,
    p1: Vec3A,
    p2: Vec3A,
) -> Option<TriangleIntersection> {
    intersect_sheared(
        &RayShear::new(o, d)?,
        t_max,
        &[p0.into(), p1.into(), p2.into()],
    )
}

/// Watertight ray-triangle intersection (Woop, Benthin and Wald 2013, as in pbrt-v4) of
/// a ray's precomputed shear against a triangle given as arrays: rays through a shared
/// edge or vertex hit at least one of the triangles; `t` is accepted only when it is
/// provably positive under the error bounds.
#[inline(always)]
fn intersect_sheared(r: &RayShear, t_max: f32, p: &[[f32; 3]; 3]) -> Option<TriangleIntersection> {
    // Permute, translate to the ray origin, then shear so the ray runs along +z (the
    // same operations as translating first: each component is one subtraction).
    let [kx, ky, kz] = r.k;
    let [ox, oy, oz] = r.o;
    let perm = |v: &[f32; 3]| Vec3A::new(v[kx] - ox, v[ky] - oy, v[kz] - oz);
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
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }

    // Scaled distance, compared against the range without dividing.
    a.z *= sz;
    b.z *= sz;
    c.z *= sz;
    let t_scaled = e0 * a.z + e1 * b.z + e2 * c.z;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if t.partial_cmp(&t_max) != Some(std::cmp::Ordering::Less) {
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
        return None;
    }
    Some(TriangleIntersection {
        t,
        b: [e0 * inv_det, e1 * inv_det, e2 * inv_det],
    })
}

/// The direction with -0.0 components turned into +0.0. obvhs's traversal takes the
/// ray octant from the sign of each component but inverts -0.0 to -1/eps, so an
/// axis-aligned direction with a negative zero (`-Vec3::Z` is (-0, -0, -1)) misses
/// boxes it passes through; `x + 0.0` maps -0.0 to +0.0 and leaves all else alone.
#[inline]
fn positive_zeros(d: Vec3) -> Vec3A {
    Vec3A::from(d) + Vec3A::ZERO
}

/// Bounding volume hierarchy over the scene's triangles.
pub struct Bvh {
    bvh: Option<WideBvh>,
    tris: Vec<TriRecord>,
    /// The global triangle index of each of `tris` (read only for the closest hit).
    prims: Vec<u32>,
    /// Wall-clock time the build took (triangle setup included).
    pub build_time: Duration,
}

impl Bvh {
    /// Build over world-space triangles; `tris[i]` is global triangle `i`.
    pub fn build(triangles: &[[Vec3; 3]]) -> Bvh {
        let start = Instant::now();
        if triangles.is_empty() {
            return Bvh {
                bvh: None,
                tris: Vec::new(),
                prims: Vec::new(),
                build_time: start.elapsed(),
            };
        }
        let obvhs_tris: Vec<Triangle> = triangles
            .iter()
            .map(|t| Triangle {
                v0: t[0].into(),
                v1: t[1].into(),
                v2: t[2].into(),
            })
            .collect();
        let params = BvhBuildParams::medium_build();
        let boxes: Vec<Aabb> = obvhs_tris.iter().map(Boundable::aabb).collect();
        let degenerate = median::largest_shared_centroid(&boxes) > median::MAX_SHARED_CENTROID
            || median::overlap(&boxes) > median::MAX_OVERLAP;
        let bvh = if degenerate {
            // PLOC is quadratic here (see `median`); obvhs's conversion to the wide layout
            // as in `build_cwbvh_from_tris`, without its reinsertion pass, which brings
            // little on a median-split tree of coincident boxes.
            let bvh2 = median::build(&boxes);
            bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false)
        } else {
            let mut core = Duration::default();
            obvhs::cwbvh::builder::build_cwbvh_from_tris(&obvhs_tris, params, &mut core)
        };
        // Store triangles in leaf order so a leaf's triangles are adjacent in memory.
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| {
                let t = &obvhs_tris[i as usize];
                TriRecord {
                    p: [t.v0.into(), t.v1.into(), t.v2.into()],
                }
            })
            .collect();
        Bvh {
            prims: bvh.primitive_indices.clone(),
            bvh: Some(WideBvh {
                nodes: bvh.nodes.iter().map(WideNode::new).collect(),
            }),
            tris,
            build_time: start.elapsed(),
        }
    }

    /// Bytes held by the BVH nodes and the reordered triangles.
    pub fn memory_bytes(&self) -> usize {
        let nodes = self
            .bvh
            .as_ref()
            .map_or(0, |b| b.nodes.len() * std::mem::size_of::<WideNode>());
        nodes + self.tris.len() * (std::mem::size_of::<TriRecord>() + 4)
    }

    /// The closest hit with `t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<TriHit> {
        let bvh = self.bvh.as_ref()?;
        let o = Vec3A::from(ray.o);
        let d = positive_zeros(ray.d);
        let r = BvhRay::new(o, d, 0.0, ray.t_max);
        let shear = RayShear::new(o, d)?;
        let mut best: Option<(usize, TriangleIntersection)> = None;
        // obvhs's closest-hit traversal (`CwBvh::ray_traverse`) over our node layout: the
        // same nodes and triangles in the same order, so the same hit.
        let mut t_max = r.tmax;
        let mut state = bvh.traversal(r.direction);
        let mut node;
        obvhs::traverse!(bvh, node, state, node.hitmask(&r, t_max, state.oct_inv4), {
            let id = state.primitive_id as usize;
            if let Some(h) = intersect_sheared(&shear, t_max, &self.tris[id].p) {
                best = Some((id, h));
                t_max = h.t;
            }
        });
        best.map(|(id, h)| TriHit {
            prim: self.prims[id],
            t: h.t,
            b: h.b,
        })
    }

    /// Whether anything blocks the ray before `ray.t_max`.
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let o = Vec3A::from(ray.o);
        let d = positive_zeros(ray.d);
        let r = BvhRay::new(o, d, 0.0, ray.t_max);
        let Some(shear) = RayShear::new(o, d) else {
            return false;
        };
        // Any hit ends the traversal (obvhs's `CwBvh::ray_traverse_miss`).
        let mut state = bvh.traversal(r.direction);
        let mut node;
        let mut hit = false;
        'traversal: {
            obvhs::traverse!(
                bvh,
                node,
                state,
                node.hitmask(&r, r.tmax, state.oct_inv4),
                {
                    let id = state.primitive_id as usize;
                    if intersect_sheared(&shear, r.tmax, &self.tris[id].p).is_some() {
                        hit = true;
                        break 'traversal;
                    }
                }
            );
        }
        hit
    }
}

/// obvhs's compressed wide BVH with each node's child planes dequantised ahead of time
/// (obvhs's node test converts its 48 bytes to floats one at a time on every visit).
/// Traversed with obvhs's `traverse!` macro, which reads `nodes` and each node's
/// `child_base_idx`, `primitive_base_idx` and `imask`.
struct WideBvh {
    nodes: Vec<WideNode>,
}

impl WideBvh {
    /// obvhs's `CwBvh::new_traversal` (the BVH is not empty).
    #[inline(always)]
    fn traversal(&self, direction: Vec3A) -> Traversal {
        let mut state = Traversal::default();
        state.reinit(direction);
        state
    }
}

/// A `CwBvhNode` with its quantised child planes as floats (exact: they are bytes).
#[derive(Clone, Copy, Debug)]
struct WideNode {
    /// Child planes: min x, max x, min y, max y, min z, max z, child slot order.
    q: [[f32; 8]; 6],
    /// The node's origin and its quantisation step per axis (`CwBvhNode::compute_extent`).
    p: Vec3A,
    extent: Vec3A,
    /// `CwBvhNode::child_meta` as one little-endian word.
    meta8: u64,
    child_base_idx: u32,
    primitive_base_idx: u32,
    imask: u8,
}

/// obvhs's `EPSILON`: the least entry distance of its ray-box test.
const BOX_T_MIN: f32 = 0.0001;

impl WideNode {
    fn new(n: &CwBvhNode) -> WideNode {
        let f = |q: &[u8; 8]| q.map(f32::from);
        WideNode {
            q: [
                f(&n.child_min_x),
                f(&n.child_max_x),
                f(&n.child_min_y),
                f(&n.child_max_y),
                f(&n.child_min_z),
                f(&n.child_max_z),
            ],
            p: n.p.into(),
            extent: n.compute_extent(),
            meta8: u64::from_le_bytes(n.child_meta),
            child_base_idx: n.child_base_idx,
            primitive_base_idx: n.primitive_base_idx,
            imask: n.imask,
        }
    }

    /// The hit mask of the children for a ray with range end `t_max`: the arithmetic of
    /// obvhs's `CwBvhNode::intersect_ray_simd` (the same operations in the same order,
    /// with its `maxps`/`minps` selects), so the same children are hit.
    #[inline(always)]
    fn hitmask(&self, ray: &BvhRay, t_max: f32, oct_inv4: u32) -> u32 {
        let adj_dir = self.extent * ray.inv_direction;
        let adj_org = (self.p - ray.origin) * ray.inv_direction;
        let d = ray.direction;
        let pick = |neg: bool, axis: usize| {
            let (lo, hi) = (&self.q[2 * axis], &self.q[2 * axis + 1]);
            if neg { (hi, lo) } else { (lo, hi) }
        };
        let (x0, x1) = pick(d.x < 0.0, 0);
        let (y0, y1) = pick(d.y < 0.0, 1);
        let (z0, z1) = pick(d.z < 0.0, 2);
        // `_mm_max_ps(a, b)` and `_mm_min_ps(a, b)`: b unless a is strictly larger (smaller).
        let max = |a: f32, b: f32| if a > b { a } else { b };
        let min = |a: f32, b: f32| if a < b { a } else { b };
        let mut hit = [false; 8];
        for l in 0..8 {
            let tx0 = x0[l] * adj_dir.x + adj_org.x;
            let tx1 = x1[l] * adj_dir.x + adj_org.x;
            let ty0 = y0[l] * adj_dir.y + adj_org.y;
            let ty1 = y1[l] * adj_dir.y + adj_org.y;
            let tz0 = z0[l] * adj_dir.z + adj_org.z;
            let tz1 = z1[l] * adj_dir.z + adj_org.z;
            let t0 = max(max(tx0, max(ty0, tz0)), BOX_T_MIN);
            let t1 = min(min(tx1, min(ty1, tz1)), t_max);
            hit[l] = t0 <= t1;
        }
        let mut lanes = 0u32;
        for (l, &h) in hit.iter().enumerate() {
            lanes |= u32::from(h) << l;
        }
        // obvhs's `CwBvhNode::get_child_and_index_bits`.
        let meta8 = self.meta8;
        let mut oct_inv8 = u64::from(oct_inv4);
        oct_inv8 |= oct_inv8 << 32;
        let is_inner8 = (meta8 & (meta8 << 1)) & 0x1010_1010_1010_1010;
        let inner_mask8 = (is_inner8 >> 4) * 0xff;
        let bit_index8 = (meta8 ^ (oct_inv8 & inner_mask8)) & 0x1f1f_1f1f_1f1f_1f1f;
        let child_bits8 = (meta8 >> 5) & 0x0707_0707_0707_0707;
        let mut mask = 0u32;
        while lanes != 0 {
            let l = lanes.trailing_zeros();
            lanes &= lanes - 1;
            let child_bits = (child_bits8 >> (8 * l)) as u32 & 0xff;
            let bit_index = (bit_index8 >> (8 * l)) as u32 & 0xff;
            mask |= child_bits << bit_index;
        }
        mask
    }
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
    fn axis_aligned_rays_with_negative_zeros_hit() {
        // A grid of triangles hit straight down by -Z = (-0, -0, -1): regression test
        // for a traversal miss with negative-zero direction components.
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 12);
        let tris: Vec<[Vec3; 3]> = m
            .indices
            .iter()
            .map(|t| t.map(|i| m.positions[i as usize]))
            .collect();
        let bvh = Bvh::build(&tris);
        for i in 0..50 {
            for j in 0..50 {
                let o = Vec3::new(-0.95 + 0.038 * i as f32, -0.95 + 0.038 * j as f32, 5.0);
                assert!(
                    bvh.intersect(&Ray::new(o, -Vec3::Z)).is_some(),
                    "miss at {o}"
                );
                assert!(bvh.occluded(&Ray::new(o, -Vec3::Z)), "unoccluded at {o}");
            }
        }
    }

    #[test]
    fn bvh_finds_closest_and_handles_empty() {
        let tris = vec![
            [
                Vec3::new(-1.0, -1.0, 2.0),
                Vec3::new(1.0, -1.0, 2.0),
                Vec3::new(0.0, 1.0, 2.0),
            ],
            [
                Vec3::new(-1.0, -1.0, 1.0),
                Vec3::new(1.0, -1.0, 1.0),
                Vec3::new(0.0, 1.0, 1.0),
            ],
        ];
        let bvh = Bvh::build(&tris);
        let h = bvh.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).unwrap();
        assert_eq!(h.prim, 1);
        assert!((h.t - 1.0).abs() < 1e-6);
        assert!(bvh.occluded(&Ray {
            o: Vec3::ZERO,
            d: Vec3::Z,
            t_max: 1.5
        }));
        assert!(!bvh.occluded(&Ray {
            o: Vec3::ZERO,
            d: Vec3::Z,
            t_max: 0.5
        }));
        let empty = Bvh::build(&[]);
        assert!(empty.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).is_none());
        assert!(!empty.occluded(&Ray::new(Vec3::ZERO, Vec3::Z)));
    }
}

#[cfg(test)]
mod coincident_tests {
    use super::*;

    /// Triangles whose boxes all have their centroid at the origin, each at its own
    /// depth: triangle `i` spans x in [-1, 1] and y in [-1, 1] and lies in the plane
    /// z = -z_i y with z_i = 1 + i/n, so a ray down the z axis at y = -0.5 meets it at
    /// z = 0.5 z_i (nearest: the last) and at y = 0.5 at z = -0.5 z_i (nearest: the first).
    fn slanted(n: usize) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|i| {
                let z = 1.0 + i as f32 / n as f32;
                [
                    Vec3::new(-1.0, -1.0, z),
                    Vec3::new(1.0, -1.0, z),
                    Vec3::new(0.0, 1.0, -z),
                ]
            })
            .collect()
    }

    #[test]
    fn coincident_centroids_build_and_hit_the_nearest() {
        let n = 200_000;
        let tris = slanted(n);
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| Aabb::from_points(&t.map(Vec3A::from)))
            .collect();
        assert_eq!(median::largest_shared_centroid(&boxes), n);
        let bvh = Bvh::build(&tris);
        let down = -Vec3::Z;
        let h = bvh
            .intersect(&Ray::new(Vec3::new(0.0, -0.5, 10.0), down))
            .unwrap();
        let z_last = 1.0 + (n - 1) as f32 / n as f32;
        assert_eq!(h.prim, n as u32 - 1);
        assert!((h.t - (10.0 - 0.5 * z_last)).abs() < 1e-4, "t = {}", h.t);
        let h = bvh
            .intersect(&Ray::new(Vec3::new(0.0, 0.5, 10.0), down))
            .unwrap();
        assert_eq!(h.prim, 0);
        assert!((h.t - 10.5).abs() < 1e-4, "t = {}", h.t);
        // Outside every triangle (x = 0.9 at y = 0.5 is past the edges), and occlusion.
        assert!(
            bvh.intersect(&Ray::new(Vec3::new(0.9, 0.5, 10.0), down))
                .is_none()
        );
        assert!(bvh.occluded(&Ray::new(Vec3::new(0.0, 0.0, 10.0), down)));
        assert!(!bvh.occluded(&Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::Z)));
    }

    #[test]
    fn copies_of_one_triangle_build_and_hit() {
        let t = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let bvh = Bvh::build(&vec![t; 200_000]);
        let h = bvh
            .intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z))
            .unwrap();
        assert!(h.prim < 200_000 && (h.t - 1.0).abs() < 1e-6);
        assert!((h.b[1] - 0.25).abs() < 1e-6 && (h.b[2] - 0.25).abs() < 1e-6);
        assert!(
            bvh.intersect(&Ray::new(Vec3::new(0.8, 0.8, 1.0), -Vec3::Z))
                .is_none()
        );
    }

    #[test]
    fn a_fan_of_65533_triangles_builds_and_hits_the_right_one() {
        // A regular 65,535-gon fanned from corner 0 (as the OBJ reader does): every box
        // holds corner 0. Near the middle of the outer edge k..k+1 only fan triangle k-1
        // is hit.
        let n = 65_535;
        let corner = |k: usize| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            Vec3::new(a.cos() as f32, a.sin() as f32, 0.0)
        };
        let tris: Vec<[Vec3; 3]> = (1..n - 1)
            .map(|k| [corner(0), corner(k), corner(k + 1)])
            .collect();
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| Aabb::from_points(&t.map(Vec3A::from)))
            .collect();
        let overlap = median::overlap(&boxes);
        assert!(overlap > median::MAX_OVERLAP, "overlap {overlap}");
        let bvh = Bvh::build(&tris);
        // (Edges near corner 0 are skipped: those slivers are collinear in f32.)
        for k in [1000, 20_000, 32_767, 50_000, 64_000] {
            let mid = 0.5 * (corner(k) + corner(k + 1));
            let p = mid + 1e-3 * (corner(0) - mid);
            let h = bvh
                .intersect(&Ray::new(p + Vec3::Z, -Vec3::Z))
                .unwrap_or_else(|| panic!("miss near edge {k}"));
            assert_eq!(h.prim as usize, k - 1, "near edge {k}");
            assert!((h.t - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn ordinary_meshes_stay_below_the_fallback_limits() {
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 200);
        let boxes: Vec<Aabb> = m
            .indices
            .iter()
            .map(|t| Aabb::from_points(&t.map(|i| Vec3A::from(m.positions[i as usize]))))
            .collect();
        let (shared, overlap) = (
            median::largest_shared_centroid(&boxes),
            median::overlap(&boxes),
        );
        println!("drape: largest shared centroid {shared}, overlap {overlap}");
        assert!(shared <= median::MAX_SHARED_CENTROID);
        assert!(overlap < median::MAX_OVERLAP / 100.0);
    }
}
