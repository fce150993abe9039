//! `weft._weft`, the compiled part of the `weft` Python package (`python/weft/`): the
//! cloth BSDF's kernels over numpy rows, scene renders, and the random numbers of
//! `weft bsdf sample`. The Python side checks dtypes and shapes and passes C-contiguous
//! float64 arrays as bytes; everything here checks values and returns `ValueError`s
//! naming the argument, and releases the GIL while it computes.

mod arrays;
mod fabric;
mod model;
mod render;
mod scene_bsdf;

use pyo3::prelude::*;

/// The preset keys, in the order `weft bsdf presets` lists them, with their descriptions.
#[pyfunction]
fn presets() -> Vec<(&'static str, &'static str)> {
    weft_bsdf::PRESET_KEYS
        .iter()
        .map(|&k| (k, weft_fabric::preset_description(k).unwrap_or("")))
        .collect()
}

/// `count` rows of the numbers `weft bsdf sample --seed SEED` draws: per call, the
/// lobe's number, then the direction's two. For checking the CLI's rows from Python.
#[pyfunction]
fn cli_sample_numbers(seed: u64, count: usize) -> Vec<[f32; 3]> {
    let mut rng = weft_render::SampleStream::from_seed(seed, 0);
    (0..count)
        .map(|_| {
            let u = rng.next_1d();
            let v = rng.next_2d();
            [u, v.x, v.y]
        })
        .collect()
}

#[pymodule]
fn _weft(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<fabric::PyFabric>()?;
    m.add_class::<fabric::PyCloth>()?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(cli_sample_numbers, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(scene_bsdf::cloth_from_properties, m)?)?;
    Ok(())
}
