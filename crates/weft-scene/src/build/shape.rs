//! `<shape>`: meshes from OBJ and PLY files, Mitsuba's analytic shapes (tessellated) and
//! weft's own (`weft_drape`, `weft_cushion`), each with its bsdf and an optional area
//! emitter.

use glam::{Affine3A, Mat3, Vec3};
use weft_render::{Emission, Material, MaterialId, Mesh, Rgb};

use super::{Build, R, plugin_type};
use crate::error::SceneFileError;
use crate::props::Props;
use crate::xml::Element;

/// Shape types.
pub const SHAPES: &[&str] = &[
    "obj",
    "ply",
    "serialized",
    "rectangle",
    "disk",
    "cube",
    "sphere",
    "cylinder",
    "weft_drape",
    "weft_cushion",
    "shapegroup",
    "instance",
];

/// Tessellation of the analytic shapes.
pub const DISK_SEGMENTS: u32 = 128;
/// Sphere tessellation (segments round the equator, rings pole to pole).
pub const SPHERE_SEGMENTS: (u32, u32) = (128, 64);
/// Cylinder tessellation round the axis.
pub const CYLINDER_SEGMENTS: u32 = 128;

impl<'e> Build<'e> {
    /// Mitsuba's default bsdf for a shape that names none: diffuse 0.5, one-sided as
    /// Mitsuba's, or black (diffuse 0) on a shape that emits, so that a light reflects
    /// nothing, as in Mitsuba 3. Each is built once.
    fn default_material(&mut self, emits: bool) -> MaterialId {
        if emits {
            return *self
                .default_emitter_material
                .get_or_insert_with(|| self.b.material(Material::diffuse(Rgb::ZERO)));
        }
        *self.default_material.get_or_insert_with(|| {
            self.b
                .material(super::bsdf::one_sided(Material::diffuse(Rgb::splat(0.5))))
        })
    }

    pub(super) fn shape(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SHAPES)?;
        match ty {
            "shapegroup" => return self.shapegroup(e).map(|_| ()),
            "instance" => return self.instance(e),
            _ => {}
        }
        let first_prim = u32::try_from(self.prims).unwrap_or(u32::MAX);
        let (mesh, material, emission) = self.shape_mesh(e, ty, first_prim, None)?;
        self.prims += mesh.indices.len() as u64;
        match emission {
            Some(em) => self.b.emitter(mesh, material, em),
            None => self.b.object(mesh, material),
        };
        Ok(())
    }

    /// The mesh of shape `e` of type `ty` (not a group or an instance) placed by its
    /// `to_world`, its material and its emission; `first_prim` is the index its first
    /// triangle will have (for face attributes). `group` is the `shapegroup` that holds
    /// it, if any: an emitter there is refused, as in Mitsuba.
    pub(super) fn shape_mesh(
        &mut self,
        e: &'e Element,
        ty: &str,
        first_prim: u32,
        group: Option<&'e Element>,
    ) -> R<(Mesh, MaterialId, Option<Emission>)> {
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?.unwrap_or(Affine3A::IDENTITY);
        let face_normals = p.bool("face_normals", false)?;
        let flip = p.bool("flip_normals", false)?;
        let mut attrs = crate::MeshAttributes::default();
        let mut mesh = match ty {
            "obj" | "ply" | "serialized" => {
                let (m, a) = self.mesh_file(&p, ty)?;
                attrs = a;
                m
            }
            "rectangle" => mitsuba_v(Mesh::rectangle(2.0, 2.0)),
            "disk" => mitsuba_disk(DISK_SEGMENTS),
            "cube" => Mesh::cube(2.0),
            "sphere" => {
                let r = p.float_in("radius", 1.0, 0.0, f32::INFINITY, true)?;
                let c = p.point_opt("center")?.unwrap_or(Vec3::ZERO);
                Mesh::uv_sphere(r, SPHERE_SEGMENTS.0, SPHERE_SEGMENTS.1)
                    .transformed(Affine3A::from_translation(c))
            }
            "cylinder" => {
                let r = p.float_in("radius", 1.0, 0.0, f32::INFINITY, true)?;
                let p0 = p.point_opt("p0")?.unwrap_or(Vec3::ZERO);
                let p1 = p.point_opt("p1")?.unwrap_or(Vec3::Z);
                let axis = p1 - p0;
                if axis.length() == 0.0 {
                    return Err(p.error("p1", "p0 and p1 coincide"));
                }
                // Mitsuba's frame round the axis: u = 0 lies along its first tangent.
                let n = axis.normalize();
                let (s, t) = coordinate_system(n);
                mitsuba_v(Mesh::cylinder(r, axis.length(), CYLINDER_SEGMENTS)).transformed(
                    Affine3A::from_mat3_translation(Mat3::from_cols(s, t, n), (p0 + p1) / 2.0),
                )
            }
            "weft_drape" => {
                let size = p.float_in("size", 2.0, 0.0, f32::INFINITY, true)?;
                let height = p.float("height", 0.5)?;
                let res = p.int_opt("resolution")?.unwrap_or(64);
                if !(1..=1024).contains(&res) {
                    return Err(p.error("resolution", format!("expected 1 ..= 1024, got {res}")));
                }
                Mesh::drape(size, height, res as u32)
            }
            _ => {
                let size = p.float_in("size", 2.0, 0.0, f32::INFINITY, true)?;
                let thickness = p.float_in("thickness", 0.4, 0.0, f32::INFINITY, false)?;
                let res = p.int_opt("resolution")?.unwrap_or(48);
                if !(1..=1024).contains(&res) {
                    return Err(p.error("resolution", format!("expected 1 ..= 1024, got {res}")));
                }
                Mesh::cushion(size, thickness, res as u32)
            }
        };
        if face_normals {
            mesh = mesh.flat();
        }
        if flip {
            mesh = mesh.flip();
        }
        let mesh = mesh.transformed(to_world);
        // Placed in the world, it must be within the renderer's bounds (a huge scale or radius).
        mesh.validate()
            .map_err(|err| p.owner.error(format!("{}: {err}", p.label)))?;
        let emission = match (p.object("emitter")?, group) {
            (Some(em), Some(g)) => {
                return Err(em.error(format!(
                    "an emitter on a shape in the shapegroup at line {} cannot be instanced (Mitsuba 3 refuses it too: \"Instancing of emitters is not supported\"); put the emitting shape outside the group",
                    g.pos.line
                )));
            }
            (Some(em), None) => Some(self.area_emission(em)?),
            (None, _) => None,
        };
        let material = match p.object("bsdf")? {
            Some(b) if self.uses_mesh_attribute(b) => {
                self.material_on_mesh(b, &mesh, attrs, first_prim, &p.label)?
            }
            Some(b) => self.material(b)?,
            None => self.default_material(emission.is_some()),
        };
        p.finish()?;
        Ok((mesh, material, emission))
    }

    /// The mesh file a shape names, with its attributes (PLY only).
    fn mesh_file(&mut self, p: &Props<'e>, ty: &str) -> R<(Mesh, crate::MeshAttributes)> {
        let Some(name) = p.string_opt("filename")? else {
            return Err(p.error("filename", "a mesh shape needs 'filename'"));
        };
        let path = p.owner.resolve(&name);
        let shown = path.display().to_string();
        let read = |f: &std::path::Path| {
            weft_render::input::read_file(f, weft_render::input::MAX_MESH_BYTES)
        };
        let bytes = self
            .inputs
            .read(&path, read)
            .map_err(|err| p.error("filename", format!("the mesh file {shown} {err}")))?;
        let mut attrs = crate::MeshAttributes::default();
        let mut mesh = match ty {
            "obj" => {
                let (mut m, info) = crate::obj::read_obj(&bytes, &shown)?;
                self.warnings.extend(info.warnings);
                // Mitsuba's OBJ loader flips v by default (OBJ's v runs up the image, as
                // weft's does): weft keeps the uvs as written then, and flips them when
                // Mitsuba would not.
                if !p.bool("flip_tex_coords", true)? {
                    m.uvs.iter_mut().for_each(|uv| uv.y = 1.0 - uv.y);
                }
                m
            }
            "serialized" => {
                let index = p.int_opt("shape_index")?.unwrap_or(0);
                if index < 0 {
                    return Err(p.error(
                        "shape_index",
                        format!("expected an index >= 0, got {index}"),
                    ));
                }
                crate::serialized::read_serialized(&bytes, &shown, index as usize)?
            }
            _ => {
                let (m, a) = crate::ply::read_ply_with_attributes(&bytes, &shown)?;
                attrs = a;
                m
            }
        };
        // The file's bytes are not needed once parsed (a large mesh's file is as big as
        // its index buffer): freed before the normals and uvs are added.
        drop(bytes);
        if ty != "obj" {
            // PLY and serialized uvs are in Mitsuba's convention (v down the image).
            mesh = mitsuba_v(mesh);
        }
        mesh.validate()
            .map_err(|err| SceneFileError::file(&shown, err.to_string()))?;
        if mesh.normals.is_empty() {
            mesh.normals = crate::geometry::vertex_normals(&mesh);
        }
        if mesh.uvs.is_empty() {
            let (uvs, plane) = crate::geometry::planar_uvs(&mesh);
            mesh.uvs = uvs;
            self.warnings.push(format!(
                "{shown}: the mesh has no texture coordinates; using a planar projection onto its {plane} plane (u along its longest side)"
            ));
        }
        Ok((mesh, attrs))
    }
}

/// `mesh` with Mitsuba's uvs (v down the image) turned into weft's (v up): v -> 1 - v.
fn mitsuba_v(mut mesh: Mesh) -> Mesh {
    mesh.uvs.iter_mut().for_each(|uv| uv.y = 1.0 - uv.y);
    mesh
}

/// Mitsuba's unit disk facing +z with its uv: u the radius, v the angle from +x over
/// 2 pi (counterclockwise), in weft's convention (v flipped).
fn mitsuba_disk(segments: u32) -> Mesh {
    let mut m = Mesh::parametric(segments.max(3), 1, |s, t| {
        let (sin, cos) = (std::f32::consts::TAU * s).sin_cos();
        // The centre exactly at the origin, so the collapsed triangles have zero area.
        let r = if t == 0.0 { 0.0 } else { t };
        (Vec3::new(r * cos, r * sin, 0.0), Vec3::Z)
    });
    m.uvs
        .iter_mut()
        .for_each(|uv| *uv = glam::Vec2::new(uv.y, uv.x));
    mitsuba_v(m)
}

/// Two unit tangents completing the unit normal `n` to a right-handed frame, as Mitsuba
/// builds its frames (Duff et al. 2017).
pub(crate) fn coordinate_system(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use std::f32::consts::{PI, TAU};

    use glam::Vec2;

    use super::*;

    /// Mitsuba's uv of a point on each shape (hand-written from its documentation: the
    /// rectangle's ((x + 1) / 2, (y + 1) / 2), the disk's (r, phi / 2 pi), the sphere's
    /// (phi / 2 pi, theta / pi), the cylinder's (phi / 2 pi, z)), turned into weft's
    /// (u, 1 - v).
    fn weft_uv(mitsuba: Vec2) -> Vec2 {
        Vec2::new(mitsuba.x, 1.0 - mitsuba.y)
    }

    fn phi(p: Vec3) -> f32 {
        p.y.atan2(p.x).rem_euclid(TAU) / TAU
    }

    /// Every vertex away from a seam (where u wraps from 1 to 0) or a pole has the uv
    /// Mitsuba gives its position.
    fn check(mesh: &Mesh, expected: impl Fn(Vec3) -> Option<Vec2>) {
        let mut checked = 0;
        for (p, uv) in mesh.positions.iter().zip(&mesh.uvs) {
            if let Some(e) = expected(*p) {
                assert!(
                    (weft_uv(e) - *uv).abs().max_element() < 1e-5,
                    "{p} {uv} {e}"
                );
                checked += 1;
            }
        }
        assert!(checked > mesh.positions.len() / 3, "{checked}");
    }

    fn off_seam(p: Vec3) -> bool {
        p.y.abs() > 1e-4 || p.x < 0.0
    }

    #[test]
    fn rectangle_disk_sphere_and_cylinder_have_mitsubas_uvs() {
        let rect = mitsuba_v(Mesh::rectangle(2.0, 2.0));
        check(&rect, |p| {
            Some(Vec2::new((p.x + 1.0) / 2.0, (p.y + 1.0) / 2.0))
        });
        // Named points: Mitsuba's uv (0, 0) is the corner (-1, -1).
        assert_eq!(rect.positions[0], Vec3::new(-1.0, -1.0, 0.0));
        assert_eq!(rect.uvs[0], Vec2::new(0.0, 1.0));

        let disk = mitsuba_disk(64);
        check(&disk, |p| {
            let r = p.length();
            (r > 1e-4 && off_seam(p)).then(|| Vec2::new(r, phi(p)))
        });
        // (r, phi) = (0.5, 1/4 turn) is (0, 0.5) on the disk, as Mitsuba 3 places it.
        let quarter = disk
            .positions
            .iter()
            .position(|p| (*p - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-5)
            .unwrap();
        assert!((disk.uvs[quarter] - Vec2::new(1.0, 0.75)).length() < 1e-5);

        let sphere = Mesh::uv_sphere(1.0, 32, 16);
        check(&sphere, |p| {
            (p.z.abs() < 0.999 && off_seam(p))
                .then(|| Vec2::new(phi(p), p.z.clamp(-1.0, 1.0).acos() / PI))
        });

        let (s, t) = coordinate_system(Vec3::Z);
        assert_eq!((s, t), (Vec3::X, Vec3::Y));
        let cyl = mitsuba_v(Mesh::cylinder(1.0, 1.0, 32));
        check(&cyl, |p| off_seam(p).then(|| Vec2::new(phi(p), p.z + 0.5)));
    }

    #[test]
    fn coordinate_systems_are_orthonormal_and_right_handed() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (s, t) = coordinate_system(n);
            assert!((s.length() - 1.0).abs() < 1e-6 && (t.length() - 1.0).abs() < 1e-6);
            assert!(s.dot(n).abs() < 1e-6 && t.dot(n).abs() < 1e-6 && s.dot(t).abs() < 1e-6);
            assert!((s.cross(t) - n).length() < 1e-5, "{n}");
        }
    }
}
