//! `<shape>`: meshes from OBJ and PLY files, Mitsuba's analytic shapes (tessellated) and
//! weft's own (`weft_drape`, `weft_cushion`), each with its bsdf and an optional area
//! emitter.

use glam::{Affine3A, Mat3, Vec3};
use weft_render::{Material, MaterialId, Mesh, Rgb};

use super::{Build, R, plugin_type};
use crate::error::SceneFileError;
use crate::props::Props;
use crate::xml::Element;

/// Shape types.
pub const SHAPES: &[&str] = &[
    "obj",
    "ply",
    "rectangle",
    "disk",
    "cube",
    "sphere",
    "cylinder",
    "weft_drape",
    "weft_cushion",
];

/// Tessellation of the analytic shapes.
pub const DISK_SEGMENTS: u32 = 128;
/// Sphere tessellation (segments round the equator, rings pole to pole).
pub const SPHERE_SEGMENTS: (u32, u32) = (128, 64);
/// Cylinder tessellation round the axis.
pub const CYLINDER_SEGMENTS: u32 = 128;

impl<'e> Build<'e> {
    /// Mitsuba's default bsdf: diffuse 0.5, built once.
    fn default_material(&mut self) -> MaterialId {
        *self
            .default_material
            .get_or_insert_with(|| self.b.material(Material::diffuse(Rgb::splat(0.5))))
    }

    pub(super) fn shape(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SHAPES)?;
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?.unwrap_or(Affine3A::IDENTITY);
        let face_normals = p.bool("face_normals", false)?;
        let flip = p.bool("flip_normals", false)?;
        let mut mesh = match ty {
            "obj" | "ply" => self.mesh_file(&p, ty)?,
            "rectangle" => Mesh::rectangle(2.0, 2.0),
            "disk" => Mesh::disk(1.0, DISK_SEGMENTS),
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
                let rot = Mat3::from_quat(glam::Quat::from_rotation_arc(Vec3::Z, axis.normalize()));
                Mesh::cylinder(r, axis.length(), CYLINDER_SEGMENTS)
                    .transformed(Affine3A::from_mat3_translation(rot, (p0 + p1) / 2.0))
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
        let material = match p.object("bsdf")? {
            Some(b) => self.material(b)?,
            None => self.default_material(),
        };
        let emission = match p.object("emitter")? {
            Some(em) => Some(self.area_emission(em)?),
            None => None,
        };
        p.finish()?;
        match emission {
            Some(em) => self.b.emitter(mesh, material, em),
            None => self.b.object(mesh, material),
        };
        Ok(())
    }

    fn mesh_file(&mut self, p: &Props<'e>, ty: &str) -> R<Mesh> {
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
        let mut mesh = if ty == "obj" {
            let (m, info) = crate::obj::read_obj(&bytes, &shown)?;
            self.warnings.extend(info.warnings);
            m
        } else {
            crate::ply::read_ply(&bytes, &shown)?
        };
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
        Ok(mesh)
    }
}
