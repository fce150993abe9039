//! From the element tree to a weft scene: the walk over the scene's top-level elements,
//! which hands each plugin to the file of its kind.
//!
//! One file per plugin kind: [`integrator`], [`sensor`] (with its film and sampler),
//! [`shape`] (with [`instance`] for shapegroups and instances), [`emitter`], and the folders [`texture`] and [`bsdf`] with one file per
//! plugin and the table of their plugins in their `mod.rs`. Every plugin reads its
//! properties through [`Props`], so an unread property is an error at its line.

mod attributes;
mod bsdf;
mod channels;
mod emitter;
mod instance;
mod integrator;
mod refs;
mod sensor;
mod shape;
mod texture;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use weft_render::{
    FilmWindow, Filter, ImageTexture, Material, MaterialId, RenderSettings, RgbTexture as Texture,
    SceneBuilder,
};

use crate::error::{SceneFileError, expected_names};
use crate::inputs::Inputs;
use crate::props::Props;
use crate::xml::Element;

pub use bsdf::BSDFS;
pub use emitter::EMITTERS;
pub use integrator::{INTEGRATORS, UNBOUNDED_DEPTH};
pub use sensor::{FILTERS, FovAxis, SAMPLERS, SENSORS};
pub(crate) use sensor::{SensorSpec, film_size, projection};
pub use shape::{CYLINDER_SEGMENTS, DISK_SEGMENTS, SHAPES, SPHERE_SEGMENTS};
pub use texture::TEXTURES;

type R<T> = Result<T, SceneFileError>;

/// What the build produces.
pub(crate) struct Built {
    pub builder: SceneBuilder,
    pub settings: RenderSettings,
    pub warnings: Vec<String>,
    pub sensor: Option<SensorSpec>,
    /// The files read: those given to [`Build::run`], then meshes, images and fabrics.
    pub inputs: Inputs,
}

/// The state of one build, shared by the plugins of every kind.
pub(crate) struct Build<'e> {
    ids: HashMap<String, &'e Element>,
    b: SceneBuilder,
    /// Materials and textures built so far, by element (a `<ref>` reuses them).
    materials: HashMap<usize, MaterialId>,
    /// The material each bsdf element describes, for `twosided` wrappers of it.
    material_descs: HashMap<usize, Material>,
    textures: HashMap<usize, Texture>,
    /// Images by resolved path and `raw`, shared by textures and environment maps.
    images: HashMap<(PathBuf, bool), Arc<ImageTexture>>,
    default_material: Option<MaterialId>,
    /// The black default of emitting shapes without a bsdf.
    default_emitter_material: Option<MaterialId>,
    warnings: Vec<String>,
    settings: RenderSettings,
    sensor: Option<SensorSpec>,
    /// The film's crop window, from `<film>` for the sensor that holds it.
    crop: Option<FilmWindow>,
    /// The attributes of the shape whose material is being built, for `mesh_attribute`.
    shape_attributes: Option<attributes::ShapeAttributes>,
    /// Triangles added to the scene so far (the next shape's first scene triangle).
    prims: u64,
    /// Shapegroups built so far, by element.
    groups: HashMap<usize, instance::BuiltGroup>,
    /// Instances placed so far.
    instances: usize,
    inputs: Inputs,
}

/// An element's identity, for the caches of built materials and textures.
fn key(e: &Element) -> usize {
    e as *const Element as usize
}

/// The index in `valid` of plugin `e`'s `type`, an error naming the valid ones if it is
/// none of them.
fn plugin_index(e: &Element, valid: &[&str]) -> R<usize> {
    let kind = e.tag.as_str();
    e.check_attrs(&["type", "id", "name"])?;
    let a = e.require("type")?;
    valid.iter().position(|v| *v == a.value).ok_or_else(|| {
        e.attr_error(
            a,
            format!(
                "unknown {kind} type '{}'{}",
                a.value,
                expected_names(&a.value, valid)
            ),
        )
    })
}

/// The `type` of plugin `e`, which must be one of `valid`.
fn plugin_type<'n>(e: &Element, valid: &[&'n str]) -> R<&'n str> {
    Ok(valid[plugin_index(e, valid)?])
}

/// The type names of a table of plugins (name, builder), in its order.
const fn plugin_names<P, const N: usize>(plugins: &[(&'static str, P); N]) -> [&'static str; N] {
    let mut names = [""; N];
    let mut i = 0;
    while i < N {
        names[i] = plugins[i].0;
        i += 1;
    }
    names
}

/// Gather every element with an id (refs excluded), rejecting duplicates.
fn collect_ids<'e>(e: &'e Element, ids: &mut HashMap<String, &'e Element>) -> R<()> {
    for c in &e.children {
        if c.tag != "ref" {
            if let Some(id) = c.attr("id") {
                if let Some(first) = ids.get(&id.value) {
                    return Err(c.attr_error(
                        id,
                        format!(
                            "id '{}' is already used at {}:{}",
                            id.value, first.file.name, first.pos
                        ),
                    ));
                }
                ids.insert(id.value.clone(), c);
            }
        }
        collect_ids(c, ids)?;
    }
    Ok(())
}

impl<'e> Build<'e> {
    /// Build the scene of `root`; `inputs` holds the files read so far (the XML files),
    /// to which the build adds every file it reads.
    pub fn run(root: &'e Element, inputs: Inputs) -> R<Built> {
        let mut ids = HashMap::new();
        collect_ids(root, &mut ids)?;
        refs::check(root, &ids)?;
        let mut s = Build {
            ids,
            b: SceneBuilder::new(),
            materials: HashMap::new(),
            material_descs: HashMap::new(),
            textures: HashMap::new(),
            images: HashMap::new(),
            default_material: None,
            default_emitter_material: None,
            warnings: Vec::new(),
            settings: RenderSettings {
                resolution: (768, 576),
                spp: 4,
                max_depth: UNBOUNDED_DEPTH,
                rr_depth: 4,
                filter: Filter::Gaussian {
                    radius: 2.0,
                    sigma: 0.5,
                },
                ..Default::default()
            },
            sensor: None,
            crop: None,
            shape_attributes: None,
            prims: 0,
            groups: HashMap::new(),
            instances: 0,
            inputs,
        };
        let (mut integrator, mut sensor) = (None::<&Element>, None::<&Element>);
        for c in &root.children {
            match c.tag.as_str() {
                "integrator" => {
                    if let Some(first) = integrator {
                        return Err(c.error(format!(
                            "a second <integrator> (the first is at line {})",
                            first.pos.line
                        )));
                    }
                    integrator = Some(c);
                    s.integrator(c)?;
                }
                "sensor" => {
                    if let Some(first) = sensor {
                        return Err(c.error(format!(
                            "a second <sensor> (the first is at line {}); weft renders one camera",
                            first.pos.line
                        )));
                    }
                    sensor = Some(c);
                    s.sensor(c)?;
                }
                "shape" => s.shape(c)?,
                "emitter" => {
                    let light = s.emitter(c)?;
                    match light {
                        Some(l) => {
                            s.b.light(l);
                        }
                        // An area emitter with an id is declared for shapes to reference.
                        None if c.attr("id").is_some() => {}
                        None => {
                            return Err(c.error(
                                "an area emitter must be nested in a <shape> (or given an id for shapes to reference)",
                            ));
                        }
                    }
                }
                // One that reads a shape's mesh is built for the shapes that use it.
                "bsdf" | "texture" if s.uses_mesh_attribute(c) => {}
                "bsdf" => {
                    s.material(c)?;
                }
                "texture" => {
                    s.texture(c)?;
                }
                // Declared for a sensor to reference (Mitsuba allows them at the top).
                "sampler" | "film" | "rfilter" if c.attr("id").is_some() => {}
                "sampler" | "film" | "rfilter" => {
                    return Err(c.error(format!(
                        "a <{}> in <scene> needs an id for a <sensor> to reference it with <ref id=\"...\"/>",
                        c.tag
                    )));
                }
                other => {
                    let top = [
                        "integrator",
                        "sensor",
                        "shape",
                        "emitter",
                        "bsdf",
                        "texture",
                        "include",
                        "default",
                    ];
                    return Err(c.error(format!(
                        "unexpected element <{other}> in <scene>{}",
                        expected_names(other, &top)
                    )));
                }
            }
        }
        if sensor.is_none() {
            s.warnings.push(format!(
                "{}: the scene has no <sensor>; using weft's default camera",
                root.file.name
            ));
        }
        Ok(Built {
            builder: s.b,
            settings: s.settings,
            warnings: s.warnings,
            sensor: s.sensor,
            inputs: s.inputs,
        })
    }

    /// The properties of plugin `e`.
    fn props(&self, e: &'e Element) -> R<Props<'e>> {
        Props::new(e, &self.ids)
    }
}
