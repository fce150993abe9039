//! The scene's geometry as it is gathered and stored: vertex positions, the vertices'
//! shading attributes and triangles in one record each, per-vertex thread directions and
//! dP/du, dP/dv of a triangle.

use glam::{Vec2, Vec3};
use weft_core::Frame;

use super::{MaterialId, SceneError};
use crate::material::Material;
use crate::mesh::Mesh;

/// An object's mesh must be valid and its material known; `oi` names it in the error.
pub(super) fn check_object(
    mesh: &Mesh,
    material: MaterialId,
    materials: &[Material],
    oi: usize,
) -> Result<(), SceneError> {
    mesh.validate()
        .map_err(|source| SceneError::Mesh { object: oi, source })?;
    if material.0 as usize >= materials.len() {
        return Err(SceneError::UnknownMaterial {
            object: oi,
            material: material.0,
            count: materials.len(),
        });
    }
    Ok(())
}

/// The scene's vertices and triangles as they are gathered, object after object, in the
/// records a hit reads: one copy of the geometry, which the BVH is built from too. The
/// positions are apart from the other vertex attributes: a hit takes its corners from the
/// BVH's leaf-ordered triangle records (just read by the triangle test), so the records it
/// reads per vertex are 32 bytes, half a cache line, instead of 44 bytes across two; the
/// positions serve the build (the BVH, the scene's bounds) and are not kept after it.
#[derive(Default)]
pub(super) struct Geometry {
    pub(super) positions: Vec<Vec3>,
    pub(super) vertices: Vec<Vertex>,
    pub(super) tris: Vec<TriInfo>,
}

impl Geometry {
    /// Room for `vertices` and `triangles` more, so that the vectors are allocated once
    /// at their final size instead of growing (a grown vector can hold twice its need).
    pub(super) fn reserve(&mut self, vertices: usize, triangles: usize) {
        self.positions.reserve_exact(vertices);
        self.vertices.reserve_exact(vertices);
        self.tris.reserve_exact(triangles);
    }

    /// Append object `object`'s mesh; returns whether it has normals and uvs. The mesh
    /// is consumed: its indices are freed before its vertices are copied, so that at
    /// most one of its arrays is held twice at a time.
    pub(super) fn add(&mut self, m: Mesh, object: u32) -> (bool, bool) {
        let base = self.positions.len() as u32;
        let smooth = !m.normals.is_empty();
        let has_uv = !m.uvs.is_empty();
        let tangents = vertex_tangents(&m);
        self.tris.extend(m.indices.iter().map(|&v| {
            let [p0, p1, p2] = v.map(|i| m.positions[i as usize]);
            TriInfo {
                v: v.map(|i| i + base),
                object,
                ng: (p1 - p0).cross(p2 - p0).normalize_or(Vec3::Z),
            }
        }));
        let Mesh {
            positions,
            normals,
            uvs,
            indices,
        } = m;
        drop(indices);
        self.positions.extend_from_slice(&positions);
        drop(positions);
        self.vertices
            .extend(tangents.into_iter().enumerate().map(|(i, t)| Vertex {
                n: normals.get(i).copied().unwrap_or(Vec3::ZERO),
                uv: uvs.get(i).copied().unwrap_or(Vec2::ZERO),
                t,
            }));
        (smooth, has_uv)
    }

    /// The corners of triangle `i`.
    #[inline]
    pub(super) fn corners(&self, i: usize) -> [Vec3; 3] {
        self.tris[i].v.map(|v| self.positions[v as usize])
    }
}

/// Per-vertex thread directions: dP/du of each triangle's uv parameterisation, averaged
/// at shared vertices (weighted by area), so that the interpolated direction is continuous
/// across the edges of a smooth mesh. Without uvs, an arbitrary frame of the normal.
pub(super) fn vertex_tangents(m: &Mesh) -> Vec<Vec3> {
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
pub(super) fn uv_derivatives(p: [Vec3; 3], uv: [Vec2; 3], ng: Vec3) -> [Vec3; 2] {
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

/// A vertex's shading attributes: everything a hit interpolates but the position (which
/// it takes from the BVH's triangle record), in one record of 32 bytes aligned to 32, so
/// that each vertex a hit reads is one cache line (a 44-byte record with the position
/// spanned two in five cases of eight).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(super) struct Vertex {
    /// Normal (zero for meshes without normals).
    pub(super) n: Vec3,
    /// Texture coordinates (zero for meshes without them).
    pub(super) uv: Vec2,
    /// Thread direction.
    pub(super) t: Vec3,
}

// The record sizes the cache-line arguments above and below rest on.
const _: () = assert!(std::mem::size_of::<Vertex>() == 32 && std::mem::align_of::<Vertex>() == 32);
const _: () =
    assert!(std::mem::size_of::<TriInfo>() == 32 && std::mem::align_of::<TriInfo>() == 32);

/// A triangle: its vertices, its object and its geometric normal
/// `(p1 - p0) x (p2 - p0)`, normalised (+z when degenerate), computed once at build.
/// Aligned to 32 bytes (28 and 4 of padding), so that a hit reads one cache line for it
/// (at 28 bytes, two in three cases of eight).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(super) struct TriInfo {
    pub(super) v: [u32; 3],
    pub(super) object: u32,
    pub(super) ng: Vec3,
}
