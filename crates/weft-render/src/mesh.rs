//! Triangle meshes and the shapes weft generates in code.
//!
//! A mesh holds positions, optional per-vertex normals (none = flat shading), optional
//! texture coordinates and triangle indices. The `u` texture direction is what cloth uses
//! as its warp (thread set 1) direction, so every generator below lays out uvs so that
//! threads follow the surface.

use std::f32::consts::{PI, TAU};

use glam::{Affine3A, Vec2, Vec3};

/// Why a mesh is unusable.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {index}, but the mesh has {count} vertices")]
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        count: usize,
    },
    /// Normals or uvs are given but their count differs from the positions'.
    #[error("the mesh has {positions} positions but {other} {what}")]
    CountMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of the other attribute.
        other: usize,
        /// Which attribute.
        what: &'static str,
    },
    /// A position, normal or uv is NaN or infinite.
    #[error("vertex {0} has a non-finite attribute")]
    NonFinite(usize),
    /// A position is farther from the origin than [`MAX_COORDINATE`] on some axis.
    #[error(
        "vertex {vertex} lies at {position}, beyond weft's limit of {MAX_COORDINATE:e} on each axis (scale the scene down)"
    )]
    TooFar {
        /// The vertex.
        vertex: usize,
        /// Its position.
        position: Vec3,
    },
}

/// The largest coordinate (in absolute value, on each axis) a mesh position may have.
///
/// Measured: the BVH builder (obvhs) panics once a box's surface area overflows f32, which
/// for a cube starts between 1e18 and 1e19 (6 x 1e19^2 > f32::MAX), and 1e20 for any shape.
/// 1e15 leaves a factor of 1000 below that; f32 positions there are 1e8 apart anyway, so no
/// scene that renders sensibly is refused.
pub const MAX_COORDINATE: f32 = 1e15;

/// A triangle mesh. Invariants (checked by [`Mesh::validate`]): `normals` and `uvs` are
/// either empty or as long as `positions`; every index is `< positions.len()`; every
/// attribute is finite and every position within [`MAX_COORDINATE`] on each axis.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals (unit), or empty for flat shading.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates, or empty.
    pub uvs: Vec<Vec2>,
    /// Triangles as vertex index triples, counter-clockwise seen from the front.
    pub indices: Vec<[u32; 3]>,
}

impl Mesh {
    /// Check the invariants.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        if !self.normals.is_empty() && self.normals.len() != n {
            return Err(MeshError::CountMismatch {
                positions: n,
                other: self.normals.len(),
                what: "normals",
            });
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return Err(MeshError::CountMismatch {
                positions: n,
                other: self.uvs.len(),
                what: "uvs",
            });
        }
        for (t, tri) in self.indices.iter().enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        index: i,
                        count: n,
                    });
                }
            }
        }
        for i in 0..n {
            let ok = self.positions[i].is_finite()
                && self.normals.get(i).is_none_or(|v| v.is_finite())
                && self.uvs.get(i).is_none_or(|v| v.is_finite());
            if !ok {
                return Err(MeshError::NonFinite(i));
            }
            let position = self.positions[i];
            if position.abs().max_element() > MAX_COORDINATE {
                return Err(MeshError::TooFar {
                    vertex: i,
                    position,
                });
            }
        }
        Ok(())
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The mesh with `xf` applied (normals by the inverse transpose, renormalised).
    /// The three corners of every triangle, in triangle order.
    pub fn triangle_corners(&self) -> Vec<[Vec3; 3]> {
        self.indices
            .iter()
            .map(|t| t.map(|i| self.positions[i as usize]))
            .collect()
    }

    /// A transform with negative determinant flips the winding so fronts stay fronts.
    pub fn transformed(mut self, xf: Affine3A) -> Mesh {
        let normal_matrix = xf.matrix3.inverse().transpose();
        for p in &mut self.positions {
            *p = xf.transform_point3(*p);
        }
        for n in &mut self.normals {
            *n = Vec3::from(normal_matrix * glam::Vec3A::from(*n)).normalize_or_zero();
        }
        if xf.matrix3.determinant() < 0.0 {
            for t in &mut self.indices {
                t.swap(1, 2);
            }
        }
        self
    }

    /// Drop the vertex normals: shade with the flat triangle normals.
    pub fn flat(mut self) -> Mesh {
        self.normals.clear();
        self
    }

    /// Scale the texture coordinates (e.g. to repeat a texture).
    pub fn scale_uvs(mut self, s: Vec2) -> Mesh {
        for uv in &mut self.uvs {
            *uv *= s;
        }
        self
    }

    /// Flip the front side: reverse winding and negate normals.
    pub fn flip(mut self) -> Mesh {
        for t in &mut self.indices {
            t.swap(1, 2);
        }
        for n in &mut self.normals {
            *n = -*n;
        }
        self
    }

    /// Append another mesh.
    pub fn merge(mut self, other: &Mesh) -> Mesh {
        let base = self.positions.len() as u32;
        let keep_normals = !self.normals.is_empty() && !other.normals.is_empty();
        let keep_uvs = !self.uvs.is_empty() && !other.uvs.is_empty();
        self.positions.extend_from_slice(&other.positions);
        if keep_normals {
            self.normals.extend_from_slice(&other.normals);
        } else {
            self.normals.clear();
        }
        if keep_uvs {
            self.uvs.extend_from_slice(&other.uvs);
        } else {
            self.uvs.clear();
        }
        self.indices
            .extend(other.indices.iter().map(|t| t.map(|i| i + base)));
        self
    }

    /// A grid of `nu x nv` quads over a parametric surface `f(s, t) -> (position, normal)`
    /// with uv = (s, t) in [0, 1]^2.
    pub fn parametric(nu: u32, nv: u32, f: impl Fn(f32, f32) -> (Vec3, Vec3)) -> Mesh {
        let nu = nu.max(1);
        let nv = nv.max(1);
        let mut m = Mesh::default();
        for j in 0..=nv {
            for i in 0..=nu {
                let s = i as f32 / nu as f32;
                let t = j as f32 / nv as f32;
                let (p, n) = f(s, t);
                m.positions.push(p);
                m.normals.push(n.normalize_or_zero());
                m.uvs.push(Vec2::new(s, t));
            }
        }
        let row = nu + 1;
        for j in 0..nv {
            for i in 0..nu {
                let a = j * row + i;
                let b = a + 1;
                let c = a + row;
                let d = c + 1;
                m.indices.push([a, b, d]);
                m.indices.push([a, d, c]);
            }
        }
        m
    }

    /// A `width x height` rectangle in the xy plane centred on the origin, facing +z,
    /// uv (0, 0) at (-w/2, -h/2), u along +x.
    pub fn rectangle(width: f32, height: f32) -> Mesh {
        let (hw, hh) = (width / 2.0, height / 2.0);
        Mesh {
            positions: vec![
                Vec3::new(-hw, -hh, 0.0),
                Vec3::new(hw, -hh, 0.0),
                Vec3::new(hw, hh, 0.0),
                Vec3::new(-hw, hh, 0.0),
            ],
            normals: vec![Vec3::Z; 4],
            uvs: vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    /// A disk of `radius` in the xy plane facing +z, uv = (x, y) mapped to [0, 1]^2.
    pub fn disk(radius: f32, segments: u32) -> Mesh {
        let segments = segments.max(3);
        let mut m = Mesh::default();
        m.positions.push(Vec3::ZERO);
        m.normals.push(Vec3::Z);
        m.uvs.push(Vec2::splat(0.5));
        for i in 0..segments {
            let a = TAU * i as f32 / segments as f32;
            let (s, c) = a.sin_cos();
            m.positions.push(Vec3::new(radius * c, radius * s, 0.0));
            m.normals.push(Vec3::Z);
            m.uvs.push(Vec2::new(0.5 + 0.5 * c, 0.5 + 0.5 * s));
        }
        for i in 0..segments {
            m.indices.push([0, 1 + i, 1 + (i + 1) % segments]);
        }
        m
    }

    /// An axis-aligned cube of edge `size` centred on the origin, flat faces facing out,
    /// each face with its own [0, 1]^2 uvs.
    pub fn cube(size: f32) -> Mesh {
        let h = size / 2.0;
        let mut m = Mesh::default();
        // (normal, tangent u, tangent v) per face, v = n x u.
        let faces = [
            (Vec3::X, -Vec3::Z),
            (-Vec3::X, Vec3::Z),
            (Vec3::Y, Vec3::X),
            (-Vec3::Y, Vec3::X),
            (Vec3::Z, Vec3::X),
            (-Vec3::Z, -Vec3::X),
        ];
        for (n, u) in faces {
            let v = n.cross(u);
            let base = m.positions.len() as u32;
            for (s, t) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
                let p = n * h + u * (h * (2.0 * s - 1.0)) + v * (h * (2.0 * t - 1.0));
                m.positions.push(p);
                m.normals.push(n);
                m.uvs.push(Vec2::new(s, t));
            }
            m.indices.push([base, base + 1, base + 2]);
            m.indices.push([base, base + 2, base + 3]);
        }
        m
    }

    /// A UV sphere of `radius` centred on the origin, z up; u runs round the equator
    /// (longitude), v from the south to the north pole.
    pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
        Mesh::parametric(segments.max(3), rings.max(2), |s, t| {
            let phi = TAU * s;
            let theta = PI * (1.0 - t);
            // Exact poles, so the degenerate pole triangles have exactly zero area.
            let (st, ct) = if t == 0.0 || t == 1.0 {
                (0.0, theta.cos().signum())
            } else {
                theta.sin_cos()
            };
            let n = Vec3::new(st * phi.cos(), st * phi.sin(), ct);
            (radius * n, n)
        })
    }

    /// The side of a cylinder of `radius` and `height` round the z axis (open ends),
    /// u round the axis, v along it.
    pub fn cylinder(radius: f32, height: f32, segments: u32) -> Mesh {
        Mesh::parametric(segments.max(3), 1, |s, t| {
            let phi = TAU * s;
            let n = Vec3::new(phi.cos(), phi.sin(), 0.0);
            (radius * n + Vec3::Z * (height * (t - 0.5)), n)
        })
    }

    /// A bolt of fabric: cloth wrapped round a cylinder of `radius` and `length` lying
    /// along x, with the warp (u) along the bolt's length, as on a real bolt.
    pub fn bolt(radius: f32, length: f32, segments: u32) -> Mesh {
        Mesh::parametric(8, segments.max(3), |s, t| {
            let phi = -TAU * t;
            let n = Vec3::new(0.0, phi.cos(), phi.sin());
            (radius * n + Vec3::X * (length * (s - 0.5)), n)
        })
    }

    /// A square cloth of edge `size` in the xy plane draped over a round bump of height
    /// `height` (a tablecloth over a ball): z = height * exp(-r^2 / (2 w^2)) with
    /// w = size / 4.5; u along +x, facing +z.
    pub fn drape(size: f32, height: f32, resolution: u32) -> Mesh {
        let w = size / 4.5;
        Mesh::parametric(resolution, resolution, |s, t| {
            let x = size * (s - 0.5);
            let y = size * (t - 0.5);
            let g = (-(x * x + y * y) / (2.0 * w * w)).exp();
            let z = height * g;
            // Gradient of the height field gives the normal (-dz/dx, -dz/dy, 1).
            let dzdx = -z * x / (w * w);
            let dzdy = -z * y / (w * w);
            (Vec3::new(x, y, z), Vec3::new(-dzdx, -dzdy, 1.0))
        })
    }

    /// A cushion: a closed pillow of edge `size` and thickness `thickness` centred on the
    /// origin in the xy plane (top facing +z, bottom facing -z), u along +x on both faces.
    pub fn cushion(size: f32, thickness: f32, resolution: u32) -> Mesh {
        let face = |sign: f32| {
            Mesh::parametric(resolution, resolution, move |s, t| {
                let x = size * (s - 0.5);
                let y = size * (t - 0.5) * sign;
                // Puffed profile (1 - (2x/size)^4)^0.5 per axis: flat seams at the border.
                let fx = |a: f32| (1.0 - (2.0 * a / size).powi(4)).max(0.0);
                let hx = fx(x).sqrt();
                let hy = fx(y).sqrt();
                let h = thickness / 2.0 * hx * hy;
                // d/da sqrt(1 - (2a/s)^4) = -(32 a^3 / s^4) / sqrt(...)
                let dfx = |a: f32, f: f32| {
                    let r = f.sqrt().max(1e-3);
                    -32.0 * a.powi(3) / size.powi(4) / r
                };
                let dhdx = thickness / 2.0 * dfx(x, fx(x)) * hy;
                let dhdy = thickness / 2.0 * hx * dfx(y, fx(y));
                let p = Vec3::new(x, y, sign * h);
                let n = Vec3::new(-dhdx, -dhdy, sign);
                (p, n)
            })
        };
        face(1.0).merge(&face(-1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_shapes_are_valid() {
        for (k, m) in [
            Mesh::rectangle(1.0, 2.0),
            Mesh::disk(1.0, 16),
            Mesh::cube(1.0),
            Mesh::uv_sphere(1.0, 16, 8),
            Mesh::cylinder(1.0, 2.0, 16),
            Mesh::bolt(0.3, 2.0, 32),
            Mesh::drape(2.0, 0.5, 32),
            Mesh::cushion(1.0, 0.3, 16),
        ]
        .into_iter()
        .enumerate()
        {
            m.validate().unwrap();
            assert!(m.triangle_count() > 0);
            // Winding agrees with the shading normals.
            for t in &m.indices {
                let [a, b, c] = t.map(|i| i as usize);
                let ng = (m.positions[b] - m.positions[a]).cross(m.positions[c] - m.positions[a]);
                if ng.length() > 1e-9 {
                    let ns = m.normals[a] + m.normals[b] + m.normals[c];
                    assert!(
                        ng.dot(ns) > 0.0,
                        "shape {k}: winding disagrees with normals"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_meshes_are_rejected() {
        let mut m = Mesh::rectangle(1.0, 1.0);
        m.indices.push([0, 1, 9]);
        assert!(matches!(
            m.validate(),
            Err(MeshError::IndexOutOfRange { .. })
        ));
        let mut m = Mesh::rectangle(1.0, 1.0);
        m.uvs.pop();
        assert!(matches!(m.validate(), Err(MeshError::CountMismatch { .. })));
        let mut m = Mesh::rectangle(1.0, 1.0);
        m.positions[0].x = f32::NAN;
        assert_eq!(m.validate(), Err(MeshError::NonFinite(0)));
    }

    #[test]
    fn mirrored_transform_keeps_fronts() {
        let m =
            Mesh::rectangle(1.0, 1.0).transformed(Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        let [a, b, c] = m.indices[0].map(|i| m.positions[i as usize]);
        assert!((b - a).cross(c - a).z > 0.0);
    }
}
