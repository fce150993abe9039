//! `mesh_attribute`: Mitsuba 3's texture of the values a mesh stores per vertex or per
//! face (`vertex_color`, `face_color`, ... from a PLY file's other properties).
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `name` | | the attribute: `vertex_*` (interpolated over each triangle) or `face_*` |
//! | `scale` | 1 | a factor on the values |
//!
//! The texture evaluates the attribute of the shape it is on. A material that holds one
//! is therefore built for each shape that uses it, while that shape's attributes are in
//! reach ([`Build::material_on_mesh`]); a top-level `<bsdf>` or `<texture>` holding one is
//! built only when a shape refers to it.

use std::sync::Arc;

use glam::Affine2;
use weft_render::{MaterialId, Mesh, MeshAttribute, Rgb, RgbTexture as Texture};

use super::{Build, R};
use crate::MeshAttributes;
use crate::props::Props;
use crate::xml::Element;

/// The attributes of the shape being built, laid out by triangle as its texture reads
/// them.
pub(super) struct ShapeAttributes {
    /// The scene index of the shape's first triangle.
    first_prim: u32,
    /// The shape, for messages.
    label: String,
    /// `vertex_*` attributes, three values a triangle (corner order).
    vertex: Vec<(String, Vec<Rgb>)>,
    /// `face_*` attributes, one value a triangle.
    face: Vec<(String, Vec<Rgb>)>,
}

/// How deep `<ref>`s and nested elements are followed looking for a `mesh_attribute`.
const MAX_DEPTH: usize = 64;

impl<'e> Build<'e> {
    /// Whether element `e`, or an element nested in it or referenced from it, is a
    /// `mesh_attribute` texture.
    pub(super) fn uses_mesh_attribute(&self, e: &Element) -> bool {
        self.uses_mesh_attribute_at(e, 0)
    }

    fn uses_mesh_attribute_at(&self, e: &Element, depth: usize) -> bool {
        if depth > MAX_DEPTH {
            return false;
        }
        if e.tag == "texture" && e.attr("type").is_some_and(|a| a.value == "mesh_attribute") {
            return true;
        }
        if e.tag == "ref" {
            return e
                .attr("id")
                .and_then(|id| self.ids.get(&id.value))
                .is_some_and(|t| self.uses_mesh_attribute_at(t, depth + 1));
        }
        e.children
            .iter()
            .any(|c| self.uses_mesh_attribute_at(c, depth + 1))
    }

    /// The material of bsdf element `b` on a shape with mesh `mesh` (placed, with its
    /// final triangles) and attributes `attrs`, whose first triangle will be scene
    /// triangle `first_prim`: built for this shape alone, its `mesh_attribute` textures
    /// reading this mesh.
    pub(super) fn material_on_mesh(
        &mut self,
        b: &'e Element,
        mesh: &Mesh,
        attrs: MeshAttributes,
        first_prim: u32,
        label: &str,
    ) -> R<MaterialId> {
        let corners = |values: &[glam::Vec3]| {
            mesh.indices
                .iter()
                .flat_map(|t| t.map(|i| values[i as usize]))
                .collect()
        };
        self.shape_attributes = Some(ShapeAttributes {
            first_prim,
            label: label.to_owned(),
            vertex: attrs
                .vertex
                .iter()
                .map(|(n, v)| (n.clone(), corners(v)))
                .collect(),
            face: attrs.face,
        });
        // Built apart from the caches: what holds this shape's attributes is its own.
        let saved = (
            std::mem::take(&mut self.materials),
            std::mem::take(&mut self.material_descs),
            std::mem::take(&mut self.textures),
        );
        let id = self.material(b);
        (self.materials, self.material_descs, self.textures) = saved;
        self.shape_attributes = None;
        id
    }
}

/// The `mesh_attribute` texture `p` describes, on the shape being built.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>, _: Option<Affine2>) -> R<Texture> {
    let Some(name) = p.string_opt("name")? else {
        return Err(p.error(
            "name",
            "a mesh_attribute texture needs 'name' (e.g. vertex_color)",
        ));
    };
    let scale = p.float("scale", 1.0)?;
    if !scale.is_finite() {
        return Err(p.error("scale", format!("expected a finite number, got {scale}")));
    }
    let Some(shape) = &b.shape_attributes else {
        return Err(p
            .owner
            .error("a mesh_attribute texture reads the mesh it is on; use it in a shape's bsdf"));
    };
    let (per_vertex, list) = if name.starts_with("vertex_") {
        (true, &shape.vertex)
    } else if name.starts_with("face_") {
        (false, &shape.face)
    } else {
        return Err(p.error(
            "name",
            format!("expected an attribute name starting with vertex_ or face_, got '{name}'"),
        ));
    };
    let Some((_, values)) = list.iter().find(|(n, _)| *n == name) else {
        let have: Vec<&str> = shape
            .vertex
            .iter()
            .chain(&shape.face)
            .map(|(n, _)| n.as_str())
            .collect();
        let have = if have.is_empty() {
            "none".to_owned()
        } else {
            have.join(", ")
        };
        return Err(p.error(
            "name",
            format!("{} has no attribute '{name}' (it has: {have})", shape.label),
        ));
    };
    let values: Vec<Rgb> = values.iter().map(|&v| v * scale).collect();
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(p.error(
            "name",
            format!(
                "{}: attribute '{name}' holds a non-finite value {v}",
                shape.label
            ),
        ));
    }
    Ok(Texture::MeshAttribute(Arc::new(MeshAttribute {
        first_prim: shape.first_prim,
        per_vertex,
        values,
    })))
}
