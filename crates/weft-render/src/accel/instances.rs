//! The top level of instancing (Mitsuba's `shapegroup` and `instance`): each group has
//! its own [`Bvh`] over its triangles in group space, built once however many times it
//! is placed; a wide BVH over the world-space boxes of the instances leads a ray to the
//! instances it may hit, where the ray is carried into group space by the inverse of the
//! instance's transform and traced through the group's tree. The parameter `t` of a
//! ray `o + t d` is the same in both spaces (the direction is transformed, not
//! renormalised), so hits in different instances and on the scene's own triangles
//! compare by `t` directly.
//!
//! A hit remembers its instance; [`Instance`] maps what the scene computes from the
//! group's triangle back to the world: the point (with its error bound), normals by the
//! inverse transpose, tangents and dP/du, dP/dv by the transform itself.

use std::cell::Cell;

use glam::{Affine3A, Mat3A, Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::ray::Ray as BvhRay;
use weft_core::Ray;

use super::traverse::{Closures, slots, traverse};
use super::wide::{BoxRay, WideBvh, WideNode};
use super::{Bvh, Leaving, TriHit, build, octant_inv4, positive_zeros};
use crate::math::gamma;
use crate::mesh::MAX_COORDINATE;

/// One group's acceleration structure.
pub(crate) struct GroupAccel {
    /// The tree over the group's triangles, in group space, with scene triangle indices.
    pub(crate) bvh: Bvh,
    /// The scene index of the group's first triangle.
    pub(crate) first_prim: u32,
    /// Number of triangles.
    pub(crate) triangles: usize,
    /// Bounds in group space; `None` for a group without triangles.
    bounds: Option<Aabb>,
}

impl GroupAccel {
    /// The tree over `triangles` (group space), which are scene triangles `first_prim..`.
    pub(crate) fn new(triangles: &[[Vec3; 3]], first_prim: u32) -> GroupAccel {
        let bounds = triangles
            .iter()
            .flatten()
            .fold(None, |b: Option<Aabb>, &p| {
                let p = Vec3A::from(p);
                Some(match b {
                    Some(b) => Aabb::new(b.min.min(p), b.max.max(p)),
                    None => Aabb::new(p, p),
                })
            });
        GroupAccel {
            bvh: Bvh::build(triangles).offset_prims(first_prim),
            first_prim,
            triangles: triangles.len(),
            bounds,
        }
    }
}

/// A placed copy of a group: its transform to the world and back.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Instance {
    /// Which group.
    pub(crate) group: u32,
    to_world: Affine3A,
    to_local: Affine3A,
}

/// `m` with every entry made non-negative (for error bounds).
fn abs(m: Mat3A) -> Mat3A {
    Mat3A::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs())
}

impl Instance {
    /// An instance of `group` placed by `to_world`; `None` unless `to_world` is finite
    /// and invertible with a finite inverse.
    pub(crate) fn new(group: u32, to_world: Affine3A) -> Option<Instance> {
        let det = to_world.matrix3.determinant();
        let finite = to_world.is_finite() && det.is_finite() && det != 0.0;
        let to_local = to_world.inverse();
        if !finite || !to_local.is_finite() {
            return None;
        }
        Some(Instance {
            group,
            to_world,
            to_local,
        })
    }

    /// The ray in group space, with the same parameter `t` and range end `t_max`.
    #[inline]
    fn local_ray(&self, ray: &Ray, t_max: f32) -> Ray {
        Ray {
            o: self.to_local.transform_point3(ray.o),
            d: self.to_local.transform_vector3(ray.d),
            t_max,
        }
    }

    /// A group-space point with its absolute error bound, in the world: the bound grows
    /// by the rounding of the transform (as pbrt-v4 bounds a transformed point: gamma(3)
    /// of the sum of absolute terms), by the transformed input bound, and by the rounding
    /// that carrying a ray spawned here back into group space adds, so that an origin
    /// offset past the world bound is still off the surface there.
    #[inline]
    pub(crate) fn point(&self, p: Vec3, err: Vec3) -> (Vec3, Vec3) {
        let g3 = gamma(3);
        let pw = self.to_world.transform_point3(p);
        let (m, m_local) = (abs(self.to_world.matrix3), abs(self.to_local.matrix3));
        let (pa, ea) = (Vec3A::from(p).abs(), Vec3A::from(err));
        let forward = (1.0 + g3) * (m * ea) + g3 * (m * pa + self.to_world.translation.abs());
        let back = m * (g3 * (m_local * Vec3A::from(pw).abs() + self.to_local.translation.abs()));
        (pw, Vec3::from((1.0 + g3) * (forward + back)))
    }

    /// A group-space normal in the world (by the inverse transpose), unit length.
    #[inline]
    pub(crate) fn normal(&self, n: Vec3) -> Vec3 {
        Vec3::from(self.to_local.matrix3.transpose() * Vec3A::from(n)).normalize_or(n)
    }

    /// A group-space direction (a tangent, dP/du) in the world, not renormalised.
    #[inline]
    pub(crate) fn vector(&self, v: Vec3) -> Vec3 {
        self.to_world.transform_vector3(v)
    }

    /// The world box of the group box `b`: the box of its eight transformed corners.
    fn world_box(&self, b: &Aabb) -> Aabb {
        let mut out = Aabb::empty();
        for k in 0..8 {
            let c = Vec3A::new(
                if k & 1 == 0 { b.min.x } else { b.max.x },
                if k & 2 == 0 { b.min.y } else { b.max.y },
                if k & 4 == 0 { b.min.z } else { b.max.z },
            );
            let w = self.to_world.transform_point3a(c);
            out = Aabb::new(out.min.min(w), out.max.max(w));
        }
        out
    }
}

/// The instances of a scene, their groups and the tree over them.
pub(crate) struct Instances {
    /// The tree over the instances' world boxes; `None` when no instance has triangles.
    top: Option<WideBvh>,
    /// The instance of each leaf slot of `top`.
    leaf: Vec<u32>,
    list: Vec<Instance>,
    groups: Vec<GroupAccel>,
    /// The union of the instances' world boxes.
    bounds: Option<Aabb>,
}

impl Instances {
    /// The top level over `list`, whose groups index `groups`; `Err(i)` when instance
    /// `i` places a triangle beyond [`MAX_COORDINATE`] on some axis.
    pub(crate) fn new(groups: Vec<GroupAccel>, list: Vec<Instance>) -> Result<Instances, usize> {
        let mut boxes = Vec::new();
        let mut members = Vec::new();
        for (i, inst) in list.iter().enumerate() {
            if let Some(b) = &groups[inst.group as usize].bounds {
                let w = inst.world_box(b);
                let far = w.min.abs().max(w.max.abs()).max_element();
                if far.is_nan() || far > MAX_COORDINATE {
                    return Err(i);
                }
                boxes.push(w);
                members.push(i as u32);
            }
        }
        let bounds = boxes.iter().copied().reduce(|a, b| a.union(&b));
        let (top, leaf) = if boxes.is_empty() {
            (None, Vec::new())
        } else {
            let tree = build::build_boxes(&boxes);
            let leaf = tree
                .primitive_indices
                .iter()
                .map(|&k| members[k as usize])
                .collect();
            let top = WideBvh::new(&tree.nodes, |k| boxes[tree.primitive_indices[k] as usize]);
            (Some(top), leaf)
        };
        Ok(Instances {
            top,
            leaf,
            list,
            groups,
            bounds,
        })
    }

    /// Instance `i`.
    #[inline]
    pub(crate) fn get(&self, i: u32) -> &Instance {
        &self.list[i as usize]
    }

    /// The group of instance `i`.
    #[inline]
    pub(crate) fn group_of(&self, i: u32) -> &GroupAccel {
        &self.groups[self.list[i as usize].group as usize]
    }

    /// Number of instances.
    pub(crate) fn len(&self) -> usize {
        self.list.len()
    }

    /// Number of groups (each with one BVH).
    pub(crate) fn group_count(&self) -> usize {
        self.groups.len()
    }

    /// Triangles the instances place in the world (each group's count once per instance).
    pub(crate) fn placed_triangles(&self) -> u64 {
        self.list
            .iter()
            .map(|i| self.groups[i.group as usize].triangles as u64)
            .sum()
    }

    /// The lowest and highest corners of the instances' world boxes.
    pub(crate) fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.bounds.map(|b| (b.min.into(), b.max.into()))
    }

    /// Bytes held by the top-level tree, the instances and the groups' trees.
    pub(crate) fn memory_bytes(&self) -> usize {
        let top = self
            .top
            .as_ref()
            .map_or(0, |b| b.nodes.len() * std::mem::size_of::<WideNode>());
        top + self.leaf.len() * 4
            + self.list.len() * std::mem::size_of::<Instance>()
            + self
                .groups
                .iter()
                .map(|g| g.bvh.memory_bytes())
                .sum::<usize>()
    }

    /// The closest hit in an instance nearer than `best` (a hit on the scene's own
    /// triangles, if any) and `ray.t_max`; `best` if there is none.
    #[inline]
    /// `from` is the surface the ray leaves, skipped in its instance only.
    pub(crate) fn intersect(
        &self,
        ray: &Ray,
        from: Leaving,
        mut best: Option<TriHit>,
    ) -> Option<TriHit> {
        let Some(top) = self.top.as_ref() else {
            return best;
        };
        let t_max = Cell::new(best.map_or(ray.t_max, |h| h.t));
        let r = BvhRay::new(Vec3A::from(ray.o), positive_zeros(ray.d), 0.0, t_max.get());
        let oct = octant_inv4(r.direction);
        let boxes = BoxRay::new(r.origin, r.direction);
        traverse(
            &top.nodes,
            oct,
            &mut Closures(
                |node: &WideNode| node.hitmask(&boxes, t_max.get(), oct),
                |base, mask| {
                    for slot in slots(base, mask) {
                        let i = self.leaf[slot as usize];
                        let inst = &self.list[i as usize];
                        let local = inst.local_ray(ray, t_max.get());
                        let bvh = &self.groups[inst.group as usize].bvh;
                        if let Some(mut h) = bvh.intersect_skipping(&local, from.slot_in(i)) {
                            h.instance = i;
                            t_max.set(h.t);
                            best = Some(h);
                        }
                    }
                    false
                },
            ),
        );
        best
    }

    /// Whether an instance blocks the ray before `ray.t_max`.
    #[inline]
    /// `from` is the surface the ray leaves, skipped in its instance only.
    pub(crate) fn occluded(&self, ray: &Ray, from: Leaving) -> bool {
        let Some(top) = self.top.as_ref() else {
            return false;
        };
        let r = BvhRay::new(Vec3A::from(ray.o), positive_zeros(ray.d), 0.0, ray.t_max);
        let oct = octant_inv4(r.direction);
        let boxes = BoxRay::new(r.origin, r.direction);
        let mut hit = false;
        traverse(
            &top.nodes,
            oct,
            &mut Closures(
                |node: &WideNode| node.hitmask(&boxes, r.tmax, oct),
                |base, mask| {
                    for slot in slots(base, mask) {
                        let i = self.leaf[slot as usize];
                        let inst = &self.list[i as usize];
                        let local = inst.local_ray(ray, ray.t_max);
                        let bvh = &self.groups[inst.group as usize].bvh;
                        if bvh.occluded_skipping(&local, from.slot_in(i)) {
                            hit = true;
                            return true;
                        }
                    }
                    false
                },
            ),
        );
        hit
    }
}
