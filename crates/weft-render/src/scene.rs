//! Scenes: objects (a mesh, a material and optional emission), lights and a camera.
//! Build one with [`SceneBuilder`] and compile it into a [`Scene`] for rendering.

use glam::{Vec2, Vec3};
use weft_core::{Frame, Ray};

use crate::Rgb;
use crate::accel::{Bvh, TriHit};
use crate::camera::Camera;
use crate::interaction::Interaction;
use crate::light::{AreaLight, Emission, Light, LightSampler};
use crate::material::Material;
use crate::math::gamma;
use crate::mesh::{Mesh, MeshError};

/// The most see-through surfaces one ray crosses (a shadow ray, or a path between two
/// bounces); at the next one, the ray is taken as blocked there (so that a ray grazing
/// along a stack of masks cannot run for ever).
pub(crate) const MAX_CROSSINGS: u32 = 1024;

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
}

struct PendingObject {
    mesh: Mesh,
    material: MaterialId,
    emission: Option<Emission>,
}

/// Collects the parts of a scene.
pub struct SceneBuilder {
    objects: Vec<PendingObject>,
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
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        let mut tangents = Vec::new();
        let mut indices: Vec<[u32; 3]> = Vec::new();
        let mut tri_object = Vec::new();
        let mut objects = Vec::new();
        let mut lights = Vec::new();

        for (oi, obj) in self.objects.into_iter().enumerate() {
            obj.mesh
                .validate()
                .map_err(|source| SceneError::Mesh { object: oi, source })?;
            if obj.material.0 as usize >= self.materials.len() {
                return Err(SceneError::UnknownMaterial {
                    object: oi,
                    material: obj.material.0,
                    count: self.materials.len(),
                });
            }
            let m = &obj.mesh;
            let base = positions.len() as u32;
            let first_prim = indices.len() as u32;
            let smooth = !m.normals.is_empty();
            let has_uv = !m.uvs.is_empty();
            positions.extend_from_slice(&m.positions);
            if smooth {
                normals.extend_from_slice(&m.normals);
            } else {
                normals.extend(std::iter::repeat_n(Vec3::ZERO, m.positions.len()));
            }
            if has_uv {
                uvs.extend_from_slice(&m.uvs);
            } else {
                uvs.extend(std::iter::repeat_n(Vec2::ZERO, m.positions.len()));
            }
            tangents.extend(vertex_tangents(m));
            indices.extend(m.indices.iter().map(|t| t.map(|i| i + base)));
            tri_object.extend(std::iter::repeat_n(oi as u32, m.indices.len()));
            let light = obj.emission.map(|e| {
                let tris = m
                    .indices
                    .iter()
                    .map(|t| t.map(|i| m.positions[i as usize]))
                    .collect();
                lights.push(Light::Area(AreaLight::new(tris, first_prim, e)));
                lights.len() as u32 - 1
            });
            objects.push(ObjectInfo {
                material: obj.material.0,
                light,
                smooth,
                has_uv,
                uv_derivatives: self.materials[obj.material.0 as usize].needs_uv_derivatives(),
            });
        }
        if indices.len() >= u32::MAX as usize / 2 {
            return Err(SceneError::TooLarge(indices.len()));
        }
        lights.extend(self.lights);

        let tri_positions: Vec<[Vec3; 3]> = indices
            .iter()
            .map(|t| t.map(|i| positions[i as usize]))
            .collect();
        let bvh = Bvh::build(&tri_positions);

        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let (center, radius) = if positions.is_empty() {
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
        // What a hit reads, per vertex and per triangle (see `Vertex` and `TriInfo`).
        let vertices = (0..positions.len())
            .map(|i| Vertex {
                p: positions[i],
                n: normals[i],
                uv: uvs[i],
                t: tangents[i],
            })
            .collect();
        let tris = indices
            .iter()
            .zip(&tri_object)
            .map(|(&v, &object)| {
                let [p0, p1, p2] = v.map(|i| positions[i as usize]);
                TriInfo {
                    v,
                    object,
                    ng: (p1 - p0).cross(p2 - p0).normalize_or(Vec3::Z),
                }
            })
            .collect();
        let pass_through = self.materials.iter().any(Material::has_pass_through);
        Ok(Scene {
            pass_through,
            bvh,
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

/// Per-vertex thread directions: dP/du of each triangle's uv parameterisation, averaged
/// at shared vertices (weighted by area), so that the interpolated direction is continuous
/// across the edges of a smooth mesh. Without uvs, an arbitrary frame of the normal.
fn vertex_tangents(m: &Mesh) -> Vec<Vec3> {
    let mut t = vec![Vec3::ZERO; m.positions.len()];
    if !m.uvs.is_empty() {
        for tri in &m.indices {
            let [a, b, c] = tri.map(|i| i as usize);
            let (p0, p1, p2) = (m.positions[a], m.positions[b], m.positions[c]);
            let (uv0, uv1, uv2) = (m.uvs[a], m.uvs[b], m.uvs[c]);
            let (duv02, duv12) = (uv0 - uv2, uv1 - uv2);
            let (dp02, dp12) = (p0 - p2, p1 - p2);
            let det = duv02.x * duv12.y - duv02.y * duv12.x;
            if det.abs() < 1e-12 {
                continue;
            }
            let dpdu = (duv12.y * dp02 - duv02.y * dp12) / det;
            let area = 0.5 * (p1 - p0).cross(p2 - p0).length();
            let dir = dpdu.normalize_or_zero() * area;
            t[a] += dir;
            t[b] += dir;
            t[c] += dir;
        }
    }
    for (i, v) in t.iter_mut().enumerate() {
        if v.length_squared() == 0.0 {
            let n = m.normals.get(i).copied().unwrap_or(Vec3::Z);
            *v = Frame::from_normal(n.normalize_or(Vec3::Z)).x;
        } else {
            *v = v.normalize();
        }
    }
    t
}

/// dp/du and dp/dv of a triangle's uv parameterisation (as Mitsuba's meshes compute
/// them); for uvs that do not span the plane, two tangents of the normal `ng`.
fn uv_derivatives(p: [Vec3; 3], uv: [Vec2; 3], ng: Vec3) -> [Vec3; 2] {
    let (dp0, dp1) = (p[1] - p[0], p[2] - p[0]);
    let (duv0, duv1) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = duv0.x * duv1.y - duv0.y * duv1.x;
    if det == 0.0 || !det.is_finite() {
        let f = Frame::from_normal(ng);
        return [f.x, f.y];
    }
    let inv = 1.0 / det;
    [
        (dp0 * duv1.y - dp1 * duv0.y) * inv,
        (dp1 * duv0.x - dp0 * duv1.x) * inv,
    ]
}

/// A vertex: everything a hit interpolates, in one record (one bounds check and one cache
/// line per vertex instead of four arrays).
#[derive(Clone, Copy, Debug)]
struct Vertex {
    p: Vec3,
    /// Normal (zero for meshes without normals).
    n: Vec3,
    /// Texture coordinates (zero for meshes without them).
    uv: Vec2,
    /// Thread direction.
    t: Vec3,
}

/// A triangle: its vertices, its object and its geometric normal
/// `(p1 - p0) x (p2 - p0)`, normalised (+z when degenerate), computed once at build.
#[derive(Clone, Copy, Debug)]
struct TriInfo {
    v: [u32; 3],
    object: u32,
    ng: Vec3,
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
    /// Acceleration structure.
    pub bvh: Bvh,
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
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Closest hit.
    #[inline]
    pub(crate) fn intersect(&self, ray: &Ray) -> Option<TriHit> {
        self.bvh.intersect(ray)
    }

    /// Whether the segment is blocked.
    #[inline]
    pub(crate) fn occluded(&self, ray: &Ray) -> bool {
        self.bvh.occluded(ray)
    }

    /// The fraction of light that gets through along a shadow ray's segment: 0 when an
    /// opaque surface blocks it, 1 when nothing does, and the product of the surfaces'
    /// [`Material::pass_through`] probabilities (`1 - opacity` of each mask) when only
    /// see-through surfaces lie on it. The expected value of letting the ray through each
    /// surface with that probability, without its noise.
    #[inline]
    pub(crate) fn shadow_transmittance(&self, ray: &Ray) -> f32 {
        if !self.pass_through {
            return if self.occluded(ray) { 0.0 } else { 1.0 };
        }
        let mut ray = *ray;
        let mut tr = 1.0f32;
        for _ in 0..MAX_CROSSINGS {
            let Some(hit) = self.intersect(&ray) else {
                return tr;
            };
            let it = self.interaction(&hit);
            let (pass, _) = self.material(&it).pass_through(|| it.texture_context());
            tr *= pass;
            if tr <= 0.0 {
                return 0.0;
            }
            ray = it.continue_ray(&ray);
        }
        // More see-through surfaces than any real scene stacks: counted as blocked.
        0.0
    }

    /// Surface data at a hit.
    #[inline]
    pub(crate) fn interaction(&self, hit: &TriHit) -> Interaction {
        let tri = &self.tris[hit.prim as usize];
        let [v0, v1, v2] = tri.v.map(|i| &self.vertices[i as usize]);
        let [b0, b1, b2] = hit.b;
        let (p0, p1, p2) = (v0.p, v1.p, v2.p);
        let p = p0 * b0 + p1 * b1 + p2 * b2;
        let p_error = gamma(7) * ((p0 * b0).abs() + (p1 * b1).abs() + (p2 * b2).abs());
        let ng = tri.ng;
        let object = tri.object;
        let info = &self.objects[object as usize];
        let ns = if info.smooth {
            let n = v0.n * b0 + v1.n * b1 + v2.n * b2;
            n.normalize_or(ng)
        } else {
            ng
        };
        let uv = if info.has_uv {
            v0.uv * b0 + v1.uv * b1 + v2.uv * b2
        } else {
            Vec2::new(b1, b2)
        };
        let t = v0.t * b0 + v1.t * b1 + v2.t * b2;
        let dp_duv = if info.uv_derivatives {
            let uvs = if info.has_uv {
                [v0.uv, v1.uv, v2.uv]
            } else {
                [Vec2::ZERO, Vec2::X, Vec2::Y]
            };
            uv_derivatives([p0, p1, p2], uvs, ng)
        } else {
            [Vec3::ZERO; 2]
        };
        Interaction {
            p,
            p_error,
            ng,
            frame: Frame::from_normal_tangent(ns, t),
            uv,
            dp_duv,
            object,
            prim: hit.prim,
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
        let (dp02, dp12) = (v0.p - v2.p, v1.p - v2.p);
        let det = d02.x * d12.y - d02.y * d12.x;
        if det.is_nan() || det.abs() <= 1e-12 {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let inv = 1.0 / det;
        (
            (dp02 * d12.y - dp12 * d02.y) * inv,
            (dp12 * d02.x - dp02 * d12.x) * inv,
        )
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
mod tests {
    use super::*;
    use crate::material::Material;

    #[test]
    fn thread_direction_is_continuous_across_triangle_edges() {
        // Rays hitting a curved smooth mesh just either side of shared edges see
        // (nearly) the same thread direction: no seams in the highlight direction.
        let mut b = SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::ONE));
        b.object(Mesh::drape(2.0, 0.8, 12), m);
        let scene = b.build().unwrap();
        let mut worst = 0.0f32;
        for i in 0..200 {
            let x = -0.9 + 1.8 * i as f32 / 199.0;
            let y = 0.37 * x + 0.05;
            let frame_at = |x: f32| {
                let hit = scene
                    .intersect(&Ray::new(Vec3::new(x, y, 5.0), -Vec3::Z))
                    .unwrap_or_else(|| panic!("miss at ({x}, {y})"));
                scene.interaction(&hit).frame
            };
            let (a, c) = (frame_at(x), frame_at(x + 1e-4));
            worst = worst.max((a.x - c.x).length());
            assert!((a.x.dot(a.z)).abs() < 1e-4, "u not orthogonal to n");
        }
        assert!(worst < 1e-2, "thread direction jumps by {worst}");
    }

    #[test]
    fn uv_derivatives_by_hand() {
        // u runs along x over 2 units, v along y over 3: dp/du = (2, 0, 0), dp/dv =
        // (0, 3, 0); the order of the vertices does not matter.
        let p = [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        let uv = [Vec2::ZERO, Vec2::X, Vec2::Y];
        assert_eq!(
            uv_derivatives(p, uv, Vec3::Z),
            [Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)]
        );
        let [du, dv] = uv_derivatives([p[1], p[2], p[0]], [uv[1], uv[2], uv[0]], Vec3::Z);
        assert!((du - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-6);
        assert!((dv - Vec3::new(0.0, 3.0, 0.0)).length() < 1e-6);
        // uvs on a line: two tangents of the normal.
        let [du, dv] = uv_derivatives(p, [Vec2::ZERO, Vec2::X, Vec2::X * 2.0], Vec3::Z);
        assert!(du.dot(Vec3::Z).abs() < 1e-6 && dv.dot(Vec3::Z).abs() < 1e-6);
        assert!((du.cross(dv) - Vec3::Z).length() < 1e-5);
    }

    #[test]
    fn bad_objects_are_errors() {
        let mut b = SceneBuilder::new();
        b.object(Mesh::rectangle(1.0, 1.0), MaterialId(3));
        assert!(matches!(b.build(), Err(SceneError::UnknownMaterial { .. })));
        let mut b = SceneBuilder::new();
        let m = b.material(Material::Black);
        let mut mesh = Mesh::rectangle(1.0, 1.0);
        mesh.indices.push([0, 1, 7]);
        b.object(mesh, m);
        assert!(matches!(b.build(), Err(SceneError::Mesh { .. })));
    }
}
