//! weft's scene files: a documented subset of the Mitsuba 3 XML scene format
//! (`docs/scene-format.md`), OBJ and PLY meshes, and the `microcylinder` BSDF plugin.
//!
//! ```
//! let xml = r#"<scene version="3.0.0">
//!     <sensor type="perspective">
//!         <float name="fov" value="$fov"/>
//!         <transform name="to_world"><lookat origin="0, -4, 1" target="0, 0, 0" up="0, 0, 1"/></transform>
//!         <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="24"/></film>
//!     </sensor>
//!     <shape type="sphere"><bsdf type="microcylinder"><string name="preset" value="velvet"/></bsdf></shape>
//!     <emitter type="constant"/>
//! </scene>"#;
//! let options = weft_scene::LoadOptions { defines: vec![("fov".into(), "40".into())] };
//! let loaded = weft_scene::load_str(xml, "inline.xml", std::path::Path::new("."), &options)?;
//! assert_eq!(loaded.settings.resolution, (32, 24));
//! // The files the load read (none here: no include, mesh, image or fabric file).
//! assert!(loaded.inputs().is_empty());
//!
//! // A typo is an error at its line and column, with the nearest valid name.
//! let bad = xml.replace("microcylinder", "microcylindre");
//! let err = weft_scene::load_str(&bad, "inline.xml", std::path::Path::new("."), &options).err().unwrap();
//! assert_eq!((err.line(), err.column()), (Some(7), Some(38)));
//! assert!(err.to_string().contains("did you mean 'microcylinder'?"), "{err}");
//! # Ok::<(), weft_scene::SceneFileError>(())
//! ```

mod build;
mod error;
mod geometry;
mod image_io;
mod inputs;
mod numbers;
mod obj;
mod ply;
mod ply_attributes;
mod ply_body;
mod props;
mod serialized;
pub mod spectra;
mod spectrum_values;
mod tables;
mod xml;

use std::path::{Path, PathBuf};
use std::rc::Rc;

pub use build::{
    BSDFS, CYLINDER_SEGMENTS, DISK_SEGMENTS, EMITTERS, FILTERS, FovAxis, INTEGRATORS, SAMPLERS,
    SENSORS, SHAPES, SPHERE_SEGMENTS, TEXTURES, UNBOUNDED_DEPTH,
};
pub use error::{Position, SceneFileError};
pub use geometry::{planar_uvs, vertex_normals};
pub use image_io::{load_image, srgb_to_linear};
pub use obj::{ObjInfo, read_obj};
pub use ply::{read_ply, read_ply_with_attributes};
pub use ply_attributes::MeshAttributes;

use weft_render::{RenderSettings, Scene};

/// How to load a scene.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `-D name=value` parameters; they take precedence over the file's `<default>`s.
    pub defines: Vec<(String, String)>,
}

/// A loaded scene with the render settings its integrator, film and sampler ask for.
pub struct LoadedScene {
    /// The compiled scene.
    pub scene: Scene,
    /// Resolution, samples, seed, depths, filter and output from the file.
    pub settings: RenderSettings,
    /// Things worth telling the user that are not errors (e.g. a planar uv fallback).
    pub warnings: Vec<String>,
    sensor: Option<build::SensorSpec>,
    inputs: Vec<PathBuf>,
}

impl LoadedScene {
    /// Change the image size, recomputing the camera's field of view where the file gives
    /// it along an axis that depends on the aspect ratio (Mitsuba's `fov_axis`). With a
    /// film crop the image stays the same window of the film, which grows with it.
    pub fn set_resolution(&mut self, resolution: (u32, u32)) {
        self.settings.resolution = resolution;
        if let Some(spec) = self.sensor {
            let film = build::film_size(resolution, self.scene.camera.window);
            self.scene.camera.projection = build::projection(spec, film);
        }
    }

    /// Every file the load read, in the order first read, each once: the scene file, its
    /// `<include>`d files, OBJ and PLY meshes, bitmap textures and environment maps, and
    /// fabric files. Paths are as the loader opened them: a name in a file is joined to
    /// that file's folder, so a relative scene path gives relative inputs. A file opened
    /// under two spellings (`a/./b.obj`, `a/b.obj`) is listed once, under the first.
    /// For [`load_str`] the text itself has no entry: the list holds only the files read
    /// after it. Hashing these files and the `-D` values identifies the scene's content.
    pub fn inputs(&self) -> &[PathBuf] {
        &self.inputs
    }
}

/// Load the scene file at `path`.
pub fn load_file(path: &Path, options: &LoadOptions) -> Result<LoadedScene, SceneFileError> {
    let mut reader = xml::XmlReader::new(&options.defines);
    let root = reader.read_file(path)?;
    finish(&root, reader)
}

/// Load a scene from text; `name` names it in messages and `dir` resolves its relative paths.
pub fn load_str(
    text: &str,
    name: &str,
    dir: &Path,
    options: &LoadOptions,
) -> Result<LoadedScene, SceneFileError> {
    let mut reader = xml::XmlReader::new(&options.defines);
    let file = Rc::new(xml::SourceFile {
        name: name.to_owned(),
        dir: dir.to_path_buf(),
        included_from: None,
        search: reader.search_path(dir),
    });
    let root = reader.read_text(text, file)?;
    finish(&root, reader)
}

fn finish(root: &xml::Element, reader: xml::XmlReader) -> Result<LoadedScene, SceneFileError> {
    let unused = reader.unused_defines();
    let mut built = build::Build::run(root, reader.inputs)?;
    for name in unused {
        built.warnings.push(format!(
            "{}: the parameter '{name}' given with -D is not used by the scene",
            root.file.name
        ));
    }
    let scene = built
        .builder
        .build()
        .map_err(|e| root.error(format!("the scene cannot be built: {e}")))?;
    Ok(LoadedScene {
        scene,
        settings: built.settings,
        warnings: built.warnings,
        sensor: built.sensor,
        inputs: built.inputs.into_paths(),
    })
}

/// Parse a command-line `name=value` definition.
pub fn parse_define(s: &str) -> Result<(String, String), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not NAME=VALUE"))?;
    let name = name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(format!(
            "parameter name '{name}' must be letters, digits and '_'"
        ));
    }
    Ok((name.to_owned(), value.to_owned()))
}
