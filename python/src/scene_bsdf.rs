//! A `microcylinder` BSDF from the properties of a host's scene (the Mitsuba plugin's):
//! the properties, written as the XML of weft's own scene files, are built by
//! `weft_scene`'s `microcylinder` plugin itself, so a property means in a Mitsuba scene
//! exactly what it means to `weft render`, with the same checks and messages.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use weft_render::Material;

use crate::fabric::PyCloth;

/// The cloth of `<bsdf type="microcylinder">` with the property elements `properties`
/// (XML such as `<string name="preset" value="velvet"/>`); relative fabric files are found
/// in `dir`. Textured albedos are the host's: leave them out here.
#[pyfunction]
pub fn cloth_from_properties(properties: &str, dir: &str) -> PyResult<PyCloth> {
    let text = format!(
        "<scene version=\"3.0.0\"><shape type=\"sphere\"><bsdf type=\"microcylinder\">\
         {properties}</bsdf></shape></scene>"
    );
    let options = weft_scene::LoadOptions::default();
    let loaded = weft_scene::load_str(
        &text,
        "the microcylinder bsdf",
        std::path::Path::new(dir),
        &options,
    )
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    match loaded.scene.materials.into_iter().next() {
        Some(Material::Cloth(m)) => Ok(PyCloth { cloth: *m.cloth }),
        _ => Err(PyValueError::new_err(
            "the microcylinder bsdf did not build a cloth material",
        )),
    }
}
