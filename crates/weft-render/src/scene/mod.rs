//! Scenes: objects (a mesh, a material and optional emission), lights and a camera.
//! Build one with [`SceneBuilder`] and compile it into a [`Scene`] for rendering.

use glam::{Affine3A, Vec2, Vec3, Vec3A};
use weft_core::{Frame, Ray};

use crate::Rgb;
use crate::accel::{Bvh, GroupAccel, Instance, Instances, Leaving, NO_INSTANCE, TriHit};
use crate::camera::Camera;
use crate::interaction::Interaction;
use crate::light::{AreaLight, Emission, Light, LightSampler};
use crate::material::Material;
use crate::math::gamma;
use crate::mesh::{Mesh, MeshError};

#[cfg(test)]
use geometry::vertex_tangents;
use geometry::{Geometry, TriInfo, Vertex, check_object, uv_derivatives};

mod geometry;

/// The most see-through surfaces one ray crosses (a shadow ray, or a path between two
/// bounces); at the next one, the ray is taken as blocked there (so that a ray grazing
/// along a stack of masks cannot run for ever).
pub(crate) const MAX_CROSSINGS: u32 = 1024;

/// The most instances a scene may place (each costs about 200 bytes of memory, its
/// group's triangles none).
pub const MAX_INSTANCES: usize = 1 << 20;

/// Index of a group of objects for instancing (see [`SceneBuilder::group`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GroupId(pub u32);

/// Index of a material in a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaterialId(pub u32);

/// Why a scene cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A mesh is malformed.
    #[error("object {object}: {source}")]
    Mesh {
        /// Which object.
        object: usize,
        /// The problem.
        source: MeshError,
    },
    /// An object names a material that was never added.
    #[error("object {object} uses material {material}, but the scene has {count} materials")]
    UnknownMaterial {
        /// Which object.
        object: usize,
        /// The material index.
        material: u32,
        /// Number of materials.
        count: usize,
    },
    /// The scene has more triangles than indices can address.
    #[error("the scene has too many triangles ({0})")]
    TooLarge(usize),
    /// An object of a group is malformed or names an unknown material.
    #[error("group {group}, {source}")]
    GroupObject {
        /// Which group.
        group: usize,
        /// The problem, with the object's index in the group.
        source: Box<SceneError>,
    },
    /// An instance names a group that was never added.
    #[error("instance {instance} places group {group}, but the scene has {count} groups")]
    UnknownGroup {
        /// Which instance.
        instance: usize,
        /// The group index.
        group: u32,
        /// Number of groups.
        count: usize,
    },
    /// An instance's transform is not finite or not invertible.
    #[error("instance {instance}: its transform is not invertible (or not finite)")]
    SingularTransform {
        /// Which instance.
        instance: usize,
    },
    /// An instance places triangles beyond [`crate::MAX_COORDINATE`].
    #[error(
        "instance {instance} places triangles beyond weft's limit of {:e} on some axis",
        crate::MAX_COORDINATE
    )]
    InstanceTooFar {
        /// Which instance.
        instance: usize,
    },
    /// More instances than [`MAX_INSTANCES`].
    #[error("the scene places {0} instances; at most {MAX_INSTANCES} are supported")]
    TooManyInstances(usize),
}

struct PendingObject {
    mesh: Mesh,
    material: MaterialId,
    emission: Option<Emission>,
}

/// Collects the parts of a scene.
pub struct SceneBuilder {
    objects: Vec<PendingObject>,
    /// The objects of each group, in group space.
    groups: Vec<Vec<(Mesh, MaterialId)>>,
    /// Each instance's group and transform.
    instances: Vec<(GroupId, Affine3A)>,
    materials: Vec<Material>,
    lights: Vec<Light>,
    camera: Camera,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        SceneBuilder::new()
    }
}

impl SceneBuilder {
    /// An empty scene with a default camera looking down -y at the origin.
    pub fn new() -> SceneBuilder {
        SceneBuilder {
            objects: Vec::new(),
            groups: Vec::new(),
            instances: Vec::new(),
            materials: Vec::new(),
            lights: Vec::new(),
            camera: Camera::perspective(Vec3::new(0.0, -5.0, 0.0), Vec3::ZERO, Vec3::Z, 40.0),
        }
    }

    /// Add a material; returns its id.
    pub fn material(&mut self, m: Material) -> MaterialId {
        self.materials.push(m);
        MaterialId(self.materials.len() as u32 - 1)
    }

    /// Add an object (a world-space mesh; use [`Mesh::transformed`] to place it).
    pub fn object(&mut self, mesh: Mesh, material: MaterialId) -> &mut SceneBuilder {
        self.objects.push(PendingObject {
            mesh,
            material,
            emission: None,
        });
        self
    }

    /// Add an emissive object: it is also an area light.
    pub fn emitter(
        &mut self,
        mesh: Mesh,
        material: MaterialId,
        emission: Emission,
    ) -> &mut SceneBuilder {
        self.objects.push(PendingObject {
            mesh,
            material,
            emission: Some(emission),
        });
        self
    }

    /// A new, empty group of objects for instancing (Mitsuba's `shapegroup`): not
    /// rendered itself, only where [`SceneBuilder::instance`] places it.
    pub fn group(&mut self) -> GroupId {
        self.groups.push(Vec::new());
        GroupId(self.groups.len() as u32 - 1)
    }

    /// Add an object to a group (its mesh in group space; emitters cannot be grouped,
    /// as in Mitsuba). Its triangles are numbered from 0 within the group, in the order
    /// its objects are added: that is the triangle index face-attribute textures see.
    /// A group id that was never returned by [`SceneBuilder::group`] is ignored.
    pub fn group_object(
        &mut self,
        group: GroupId,
        mesh: Mesh,
        material: MaterialId,
    ) -> &mut SceneBuilder {
        if let Some(g) = self.groups.get_mut(group.0 as usize) {
            g.push((mesh, material));
        }
        self
    }

    /// Place a group in the world under `to_world` (Mitsuba's `instance`). The group's
    /// triangles are stored and built into a BVH once, whatever the number of its
    /// instances.
    pub fn instance(&mut self, group: GroupId, to_world: Affine3A) -> &mut SceneBuilder {
        self.instances.push((group, to_world));
        self
    }

    /// Add a light that is not an object (point, spot, directional, environment).
    pub fn light(&mut self, light: Light) -> &mut SceneBuilder {
        self.lights.push(light);
        self
    }

    /// Set the camera.
    pub fn camera(&mut self, camera: Camera) -> &mut SceneBuilder {
        self.camera = camera;
        self
    }

    /// Validate, build the BVH and the light sampler.
    pub fn build(self) -> Result<Scene, SceneError> {
        let mut geo = Geometry::default();
        let mut objects = Vec::new();
        let mut lights = Vec::new();
        let meshes = self
            .objects
            .iter()
            .map(|o| &o.mesh)
            .chain(self.groups.iter().flatten().map(|(m, _)| m));
        let (vertices, triangles) = meshes.fold((0, 0), |(v, t), m| {
            (v + m.positions.len(), t + m.indices.len())
        });
        geo.reserve(vertices, triangles);

        for (oi, obj) in self.objects.into_iter().enumerate() {
            check_object(&obj.mesh, obj.material, &self.materials, oi)?;
            let m = &obj.mesh;
            let first_prim = geo.tris.len() as u32;
            let light = obj.emission.map(|e| {
                let tris = m.triangle_corners();
                lights.push(Light::Area(AreaLight::new(tris, first_prim, e)));
                lights.len() as u32 - 1
            });
            let (smooth, has_uv) = geo.add(obj.mesh, oi as u32);
            objects.push(ObjectInfo {
                material: obj.material.0,
                light,
                smooth,
                has_uv,
                uv_derivatives: self.materials[obj.material.0 as usize].needs_uv_derivatives(),
            });
        }
        // The scene's own triangles and vertices come first; groups' follow.
        let (own_tris, own_vertices) = (geo.tris.len(), geo.positions.len());
        let group_count = self.groups.len();
        let mut group_ranges = Vec::with_capacity(group_count);
        for (gi, group) in self.groups.into_iter().enumerate() {
            let first = geo.tris.len();
            for (k, (mesh, material)) in group.into_iter().enumerate() {
                check_object(&mesh, material, &self.materials, k).map_err(|e| {
                    SceneError::GroupObject {
                        group: gi,
                        source: Box::new(e),
                    }
                })?;
                let (smooth, has_uv) = geo.add(mesh, objects.len() as u32);
                objects.push(ObjectInfo {
                    material: material.0,
                    light: None,
                    smooth,
                    has_uv,
                    uv_derivatives: self.materials[material.0 as usize].needs_uv_derivatives(),
                });
            }
            group_ranges.push(first..geo.tris.len());
        }
        if geo.tris.len() >= u32::MAX as usize / 2 {
            return Err(SceneError::TooLarge(geo.tris.len()));
        }
        if self.instances.len() > MAX_INSTANCES {
            return Err(SceneError::TooManyInstances(self.instances.len()));
        }
        lights.extend(self.lights);

        let accel_start = std::time::Instant::now();
        // Built from the scene's own vertex and triangle records: no copy of the mesh.
        let bvh = Bvh::build_with(own_tris, |i| geo.corners(i));
        let instances = if self.instances.is_empty() {
            None
        } else {
            let mut list = Vec::with_capacity(self.instances.len());
            for (k, &(g, to_world)) in self.instances.iter().enumerate() {
                if g.0 as usize >= group_count {
                    return Err(SceneError::UnknownGroup {
                        instance: k,
                        group: g.0,
                        count: group_count,
                    });
                }
                list.push(
                    Instance::new(g.0, to_world)
                        .ok_or(SceneError::SingularTransform { instance: k })?,
                );
            }
            let groups = group_ranges
                .iter()
                .map(|r| {
                    let corners: Vec<[Vec3; 3]> = r.clone().map(|i| geo.corners(i)).collect();
                    GroupAccel::new(&corners, r.start as u32)
                })
                .collect();
            let placed = Instances::new(groups, list)
                .map_err(|instance| SceneError::InstanceTooFar { instance })?;
            Some(placed)
        };
        let accel_build_time = accel_start.elapsed();

        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for &p in &geo.positions[..own_vertices] {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let placed = instances.as_ref().and_then(Instances::bounds);
        if let Some((a, b)) = placed {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let (center, radius) = if own_vertices == 0 && placed.is_none() {
            (Vec3::ZERO, 1.0)
        } else {
            ((lo + hi) / 2.0, ((hi - lo).length() / 2.0).max(1e-3))
        };
        let light_sampler = LightSampler::new(&lights, radius);
        let infinite_lights = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| l.is_environment())
            .map(|(i, _)| i as u32)
            .collect();
        let Geometry {
            positions,
            vertices,
            tris,
        } = geo;
        // The trees' triangle records hold the positions now, and hits read their
        // corners there (`Scene::corners`).
        drop(positions);
        let pass_through = self.materials.iter().any(Material::has_pass_through);
        Ok(Scene {
            pass_through,
            bvh,
            accel_build_time,
            instances,
            vertices,
            tris,
            objects,
            materials: self.materials,
            lights,
            light_sampler,
            infinite_lights,
            camera: self.camera,
            center,
            radius,
        })
    }
}

/// What the renderer knows about each object.
#[derive(Clone, Copy, Debug)]
pub struct ObjectInfo {
    /// Material index.
    pub material: u32,
    /// Light index when emissive.
    pub light: Option<u32>,
    /// Whether it has vertex normals.
    pub smooth: bool,
    /// Whether it has uvs.
    pub has_uv: bool,
    /// Whether hits on it compute dp/du and dp/dv (its material has a bump map).
    pub uv_derivatives: bool,
}

/// A compiled scene, ready to render.
pub struct Scene {
    /// Acceleration structure over the scene's own triangles (not its instances').
    pub bvh: Bvh,
    /// Time spent building every tree: the scene's own BVH, each group's and the tree
    /// over the instances (`bvh.build_time` is the first alone).
    pub accel_build_time: std::time::Duration,
    /// The instances and their groups' trees (`None` without instances).
    instances: Option<Instances>,
    /// The vertices' shading attributes.
    vertices: Vec<Vertex>,
    tris: Vec<TriInfo>,
    /// Objects.
    pub objects: Vec<ObjectInfo>,
    /// Materials.
    pub materials: Vec<Material>,
    /// All lights (area lights first, in object order).
    pub lights: Vec<Light>,
    /// Power-proportional light selection.
    pub(crate) light_sampler: LightSampler,
    /// Indices of the lights a ray can escape to (environment lights).
    pub(crate) infinite_lights: Vec<u32>,
    /// Camera.
    pub camera: Camera,
    /// Centre of the scene bounds.
    pub center: Vec3,
    /// Radius of the scene bounds.
    pub radius: f32,
    /// Whether some material lets rays through (a mask), so that shadow rays must look
    /// at what they hit.
    pass_through: bool,
}

impl Scene {
    /// Number of triangles stored: the scene's own and each group's once (a group's
    /// instances add none).
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Whether a path's first vertex takes one light sample per group of lights (finite
    /// lights, lights at infinity) rather than one among all: when the lights are picked
    /// at each point and both groups have lights with power. Such a scene's images differ
    /// from those of a weft that took one sample there (the scene hash says so).
    pub fn splits_light_groups(&self) -> bool {
        self.light_sampler.splits_groups()
    }

    /// Number of instances.
    pub fn instance_count(&self) -> usize {
        self.instances.as_ref().map_or(0, Instances::len)
    }

    /// Number of BVHs: the scene's own, and one per group when the scene has instances.
    pub fn bvh_count(&self) -> usize {
        1 + self.instances.as_ref().map_or(0, Instances::group_count)
    }

    /// Triangles the instances place in the world (a group's triangles once per
    /// instance), which are not stored again.
    pub fn instanced_triangle_count(&self) -> u64 {
        self.instances
            .as_ref()
            .map_or(0, Instances::placed_triangles)
    }

    /// Bytes held by the acceleration structures: the scene's BVH, the instances and
    /// their top-level tree, and the groups' BVHs.
    pub fn accel_memory_bytes(&self) -> usize {
        self.bvh.memory_bytes() + self.instances.as_ref().map_or(0, Instances::memory_bytes)
    }

    /// Closest hit of a ray that leaves the surface `from` (whose triangle test is
    /// skipped: exact, see [`Leaving`]).
    #[inline]
    pub(crate) fn intersect(&self, ray: &Ray, from: Leaving) -> Option<TriHit> {
        let hit = self.bvh.intersect_skipping(ray, from.own_slot());
        match &self.instances {
            None => hit,
            Some(inst) => inst.intersect(ray, from, hit),
        }
    }

    /// Whether the segment of a ray that leaves the surface `from` is blocked.
    #[inline]
    pub(crate) fn occluded(&self, ray: &Ray, from: Leaving) -> bool {
        self.bvh.occluded_skipping(ray, from.own_slot())
            || self
                .instances
                .as_ref()
                .is_some_and(|i| i.occluded(ray, from))
    }

    /// The instance a hit is in and its group, if any.
    #[inline]
    fn instance_of(&self, hit: &TriHit) -> Option<(&Instance, &GroupAccel)> {
        if hit.instance == NO_INSTANCE {
            return None;
        }
        let inst = self.instances.as_ref()?;
        Some((inst.get(hit.instance), inst.group_of(hit.instance)))
    }

    /// The corners of a hit's triangle (in its group's space for a hit in an instance,
    /// `placed`), from the leaf-ordered triangle records of the tree that found the hit:
    /// the triangle test has just read them, so they are in cache, where the vertex
    /// positions would be a cache miss after the triangle's record. The same values: the
    /// records are built from them.
    #[inline(always)]
    fn corners(&self, hit: &TriHit, placed: Option<(&Instance, &GroupAccel)>) -> [Vec3; 3] {
        placed
            .map_or(&self.bvh, |(_, group)| &group.bvh)
            .slot_corners(hit.slot)
    }

    /// The fraction of light that gets through along a shadow ray's segment: 0 when an
    /// opaque surface blocks it, 1 when nothing does, and the product of the surfaces'
    /// [`Material::pass_through`] probabilities (`1 - opacity` of each mask) when only
    /// see-through surfaces lie on it. The expected value of letting the ray through each
    /// surface with that probability, without its noise. The ray leaves `from`.
    #[inline]
    pub(crate) fn shadow_transmittance(&self, ray: &Ray, mut from: Leaving) -> f32 {
        if !self.pass_through {
            return if self.occluded(ray, from) { 0.0 } else { 1.0 };
        }
        let mut ray = *ray;
        let mut tr = 1.0f32;
        for _ in 0..MAX_CROSSINGS {
            let Some(hit) = self.intersect(&ray, from) else {
                return tr;
            };
            let it = self.interaction(&hit);
            let (pass, _) = self.material(&it).pass_through(|| it.texture_context());
            tr *= pass;
            if tr <= 0.0 {
                return 0.0;
            }
            (ray, from) = it.continue_ray(&ray, Leaving::hit(&hit));
        }
        // More see-through surfaces than any real scene stacks: counted as blocked.
        0.0
    }

    /// Surface data at a hit.
    // Always inlined: out of line, the 120-byte interaction went through memory at every hit.
    #[inline(always)]
    pub(crate) fn interaction(&self, hit: &TriHit) -> Interaction {
        let tri = &self.tris[hit.prim as usize];
        let [v0, v1, v2] = tri.v.map(|i| &self.vertices[i as usize]);
        let [b0, b1, b2] = hit.b;
        let placed = self.instance_of(hit);
        let [p0, p1, p2] = self.corners(hit, placed);
        // Weighted sums of the corners three lanes at a time (`Vec3A`: the same IEEE
        // operations per component as `Vec3`'s, in the same order, so the same bits).
        let lerp = |a: Vec3, b: Vec3, c: Vec3| {
            let (a, b, c) = (
                Vec3A::from(a) * b0,
                Vec3A::from(b) * b1,
                Vec3A::from(c) * b2,
            );
            (a + b + c, (a, b, c))
        };
        let (sum, (w0, w1, w2)) = lerp(p0, p1, p2);
        let mut p = Vec3::from(sum);
        let mut p_error = Vec3::from(gamma(7) * (w0.abs() + w1.abs() + w2.abs()));
        let mut ng = tri.ng;
        let object = tri.object;
        let info = &self.objects[object as usize];
        // The shading normal and the tangent stay in lanes for the frame (`Vec3A`'s
        // `normalize_or` is `Vec3`'s, lane by lane: the same bits).
        let mut ns = if info.smooth {
            lerp(v0.n, v1.n, v2.n).0.normalize_or(ng.into())
        } else {
            ng.into()
        };
        let uv = if info.has_uv {
            v0.uv * b0 + v1.uv * b1 + v2.uv * b2
        } else {
            Vec2::new(b1, b2)
        };
        let mut t = lerp(v0.t, v1.t, v2.t).0;
        let mut dp_duv = if info.uv_derivatives {
            let uvs = if info.has_uv {
                [v0.uv, v1.uv, v2.uv]
            } else {
                [Vec2::ZERO, Vec2::X, Vec2::Y]
            };
            uv_derivatives([p0, p1, p2], uvs, ng)
        } else {
            [Vec3::ZERO; 2]
        };
        let mut prim = hit.prim;
        if let Some((inst, group)) = placed {
            // Computed in group space: to the world; triangles numbered within the group.
            (p, p_error) = inst.point(p, p_error);
            ng = inst.normal(ng);
            ns = inst.normal(ns.into()).into();
            t = inst.vector(t.into()).into();
            dp_duv = dp_duv.map(|v| inst.vector(v));
            prim -= group.first_prim;
        }
        Interaction {
            p,
            p_error,
            ng,
            frame: Frame::from_normal_tangent_lanes(ns, t),
            uv,
            dp_duv,
            object,
            prim,
            bary: Vec2::new(b1, b2),
        }
    }

    /// The hit triangle's position derivatives dP/du and dP/dv (world), from its vertex
    /// positions and texture coordinates (barycentric ones without a uv map), for ray
    /// differentials; zero for a triangle degenerate in uv.
    pub(crate) fn position_derivatives(&self, hit: &TriHit) -> (Vec3, Vec3) {
        let tri = &self.tris[hit.prim as usize];
        let [v0, v1, v2] = tri.v.map(|i| &self.vertices[i as usize]);
        let (uv0, uv1, uv2) = if self.objects[tri.object as usize].has_uv {
            (v0.uv, v1.uv, v2.uv)
        } else {
            (Vec2::ZERO, Vec2::X, Vec2::Y)
        };
        let (d02, d12) = (uv0 - uv2, uv1 - uv2);
        let placed = self.instance_of(hit);
        let [p0, p1, p2] = self.corners(hit, placed);
        let (dp02, dp12) = (p0 - p2, p1 - p2);
        let det = d02.x * d12.y - d02.y * d12.x;
        if det.is_nan() || det.abs() <= 1e-12 {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let inv = 1.0 / det;
        let dpdu = (dp02 * d12.y - dp12 * d02.y) * inv;
        let dpdv = (dp12 * d02.x - dp02 * d12.x) * inv;
        match placed {
            None => (dpdu, dpdv),
            Some((inst, _)) => (inst.vector(dpdu), inst.vector(dpdv)),
        }
    }

    /// Emitted radiance leaving an interaction towards `wo`, with the index of its light,
    /// if its object emits.
    #[inline]
    pub(crate) fn emitted(&self, it: &Interaction, wo: Vec3) -> Option<(u32, Rgb)> {
        let li = self.objects[it.object as usize].light?;
        Some((li, self.lights[li as usize].emitted(it.ng, wo)))
    }

    /// The material of the object an interaction is on.
    #[inline]
    pub(crate) fn material(&self, it: &Interaction) -> &Material {
        &self.materials[self.objects[it.object as usize].material as usize]
    }
}

#[cfg(test)]
mod tests;
