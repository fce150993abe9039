//! `<shape type="shapegroup">` and `<shape type="instance">`, as Mitsuba 3 has them: a
//! group holds shapes that are not rendered themselves, and each instance renders the
//! group it references under its `to_world`. The group is built once (its meshes, its
//! materials and, in the renderer, its BVH), however many instances place it.
//!
//! Refused as Mitsuba 3.9.1 refuses them (each checked in its scalar_rgb variant): a
//! group in a group, an instance in a group, an emitter on a grouped shape, anything but
//! shapes in a group, an instance without a group, with two, of anything but a group (an
//! instance of an instance), with another object in it, or with its group written
//! inside it instead of referenced. A group that no instance places is not an error
//! (it is not rendered), and a group's `to_world` is ignored, both as in Mitsuba (weft
//! warns about the second). weft refuses one thing Mitsuba loads: an instance whose
//! transform cannot be inverted (Mitsuba traces it with an infinite inverse).

use glam::{Affine3A, Vec3};
use weft_render::{GroupId, MAX_COORDINATE, MAX_INSTANCES};

use super::{Build, R, SHAPES, key, plugin_type};
use crate::xml::Element;

/// A built group: its id in the scene and the bounds of its triangles in group space
/// (`None` when it has none).
#[derive(Clone, Copy, Debug)]
pub(super) struct BuiltGroup {
    id: GroupId,
    bounds: Option<(Vec3, Vec3)>,
}

/// How a plugin element names itself in a message: its type, id and place.
fn describe(e: &Element) -> String {
    let ty = e.attr("type").map_or("", |a| a.value.as_str());
    let id = e
        .attr("id")
        .map_or(String::new(), |a| format!(" '{}'", a.value));
    format!(
        "<{} type=\"{ty}\">{id} ({}:{})",
        e.tag, e.file.name, e.pos.line
    )
}

impl<'e> Build<'e> {
    /// The group of `<shape type="shapegroup">` `e`, built the first time it is asked
    /// for (where it is declared, or by the first instance that references it).
    pub(super) fn shapegroup(&mut self, e: &'e Element) -> R<BuiltGroup> {
        if let Some(g) = self.groups.get(&key(e)) {
            return Ok(*g);
        }
        let p = self.props(e)?;
        // Mitsuba 3.9.1 loads a group's `to_world` and ignores it (checked in its
        // scalar_rgb variant): so does weft, with a warning.
        if p.transform("to_world")?.is_some() {
            let at = e
                .children
                .iter()
                .find(|c| {
                    c.tag == "transform" && c.attr("name").is_some_and(|a| a.value == "to_world")
                })
                .unwrap_or(e);
            self.warn(
                at,
                "a shapegroup's to_world is ignored (as Mitsuba 3 ignores it); place the group with the to_world of each <shape type=\"instance\">",
            );
        }
        let id = self.b.group();
        let mut prims = 0u64;
        let mut bounds: Option<(Vec3, Vec3)> = None;
        for c in p.objects("shape") {
            let ty = plugin_type(c, SHAPES)?;
            match ty {
                "shapegroup" => {
                    return Err(c.error(format!(
                        "a shapegroup cannot hold another (Mitsuba 3: \"Nested ShapeGroup is not permitted\"); the outer one is {}",
                        describe(e)
                    )));
                }
                "instance" => {
                    return Err(c.error(format!(
                        "a shapegroup cannot hold an instance (Mitsuba 3: \"Nested instancing is not permitted\"); the group is {}",
                        describe(e)
                    )));
                }
                _ => {}
            }
            let first_prim = u32::try_from(prims).unwrap_or(u32::MAX);
            let (mesh, material, _) = self.shape_mesh(c, ty, first_prim, Some(e))?;
            prims += mesh.indices.len() as u64;
            for &q in &mesh.positions {
                bounds = Some(match bounds {
                    Some((lo, hi)) => (lo.min(q), hi.max(q)),
                    None => (q, q),
                });
            }
            self.b.group_object(id, mesh, material);
        }
        p.finish()?;
        let g = BuiltGroup { id, bounds };
        self.groups.insert(key(e), g);
        Ok(g)
    }

    /// `<shape type="instance">` `e`: its group, placed by its `to_world`.
    pub(super) fn instance(&mut self, e: &'e Element) -> R<()> {
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?.unwrap_or(Affine3A::IDENTITY);
        let shapes = p.objects("shape");
        let target = match shapes.as_slice() {
            [] => {
                return Err(e.error(
                    "an instance needs the shapegroup it places, as <ref id=\"...\"/> (Mitsuba 3: \"A reference to a 'shapegroup' must be specified\")",
                ));
            }
            [one] => *one,
            [_, second, ..] => {
                return Err(e.error(format!(
                    "an instance places one shapegroup, found {} (the second is {})",
                    shapes.len(),
                    describe(second)
                )));
            }
        };
        if e.children.iter().any(|c| std::ptr::eq(c, target)) {
            return Err(target.error(
                "a shapegroup cannot be written inside an instance (Mitsuba 3 cannot load that either); declare it in <scene> with an id and place it with <ref id=\"...\"/>",
            ));
        }
        if target.attr("type").map(|a| a.value.as_str()) != Some("shapegroup") {
            return Err(e.error(format!(
                "an instance can only place a <shape type=\"shapegroup\">, not {} (Mitsuba 3: \"Only a shapegroup can be specified in an instance\")",
                describe(target)
            )));
        }
        p.finish()?;
        let det = to_world.matrix3.determinant();
        if !to_world.is_finite() || !det.is_finite() || det == 0.0 {
            return Err(p.error(
                "to_world",
                "the transform of an instance must be invertible (it flattens the group)",
            ));
        }
        self.instances += 1;
        if self.instances > MAX_INSTANCES {
            return Err(e.error(format!(
                "more than {MAX_INSTANCES} instances in the scene; weft places at most that many"
            )));
        }
        let g = self.shapegroup(target)?;
        if let Some((lo, hi)) = g.bounds {
            // Every corner of the group's box, placed, within the renderer's bounds.
            for k in 0..8 {
                let c = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let w = to_world.transform_point3(c);
                if !w.is_finite() || w.abs().max_element() > MAX_COORDINATE {
                    return Err(p.error(
                        "to_world",
                        format!(
                            "it places the group's corner {c} at {w}, beyond weft's limit of {MAX_COORDINATE:e} on each axis"
                        ),
                    ));
                }
            }
        }
        self.b.instance(g.id, to_world);
        Ok(())
    }
}
