//! `weft._weft.render`: a scene file rendered as `weft render` renders it, into memory.
//!
//! The scene is loaded and rendered on a worker thread while the calling thread, with the
//! GIL released, wakes every few milliseconds to run Python's signal handlers
//! (`Python::check_signals`); when one raises (Ctrl-C: `KeyboardInterrupt`), the abort flag
//! stops the render at the next pixel and the exception propagates.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use weft_render::{Image, PassStats, Region, Renderer};

use crate::arrays::to_bytes;

/// How often the waiting thread checks for signals.
const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// What a render is asked for, beyond the scene file's own settings.
struct Request {
    path: PathBuf,
    spp: Option<u32>,
    resolution: Option<(u32, u32)>,
    seed: Option<u64>,
    threads: Option<usize>,
    defines: Vec<(String, String)>,
}

/// A finished render.
struct Rendered {
    image: Image,
    stats: PassStats,
    spp: u32,
    seed: u64,
    warnings: Vec<String>,
}

/// Renders the scene file at `scene_path`; returns the image as float32 bytes (row-major,
/// top row first, RGB), its width and height, and the statistics as a dict.
#[pyfunction]
#[pyo3(signature = (scene_path, spp = None, resolution = None, seed = None, threads = None, defines = None))]
pub fn render<'py>(
    py: Python<'py>,
    scene_path: PathBuf,
    spp: Option<u32>,
    resolution: Option<(u32, u32)>,
    seed: Option<u64>,
    threads: Option<usize>,
    defines: Option<Vec<(String, String)>>,
) -> PyResult<(Bound<'py, PyBytes>, u32, u32, Bound<'py, PyDict>)> {
    if spp == Some(0) {
        return Err(PyValueError::new_err(
            "spp: expected at least 1 sample per pixel, got 0",
        ));
    }
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads: expected at least 1, got 0"));
    }
    if let Some((w, h)) = resolution {
        if w == 0 || h == 0 || w > 1 << 16 || h > 1 << 16 {
            return Err(PyValueError::new_err(format!(
                "resolution: expected (width, height) from 1 to 65536 each, got ({w}, {h})"
            )));
        }
    }
    if !scene_path.is_file() {
        return Err(PyFileNotFoundError::new_err(format!(
            "scene file {} does not exist",
            scene_path.display()
        )));
    }
    let request = Request {
        path: scene_path,
        spp,
        resolution,
        seed,
        threads,
        defines: defines.unwrap_or_default(),
    };
    let abort = AtomicBool::new(false);
    let outcome = std::thread::scope(|s| {
        let worker = s.spawn(|| run(&request, &abort));
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(SIGNAL_POLL));
            if let Err(interrupt) = py.check_signals() {
                abort.store(true, Ordering::Relaxed);
                // The render stops at its next pixel; wait for it without the GIL.
                let _ = py.detach(|| worker.join());
                return Err(interrupt);
            }
        }
        worker
            .join()
            .map_err(|_| PyRuntimeError::new_err("the render failed (a worker panicked)"))
    })?;
    let r = outcome.map_err(PyValueError::new_err)?;
    let stats = PyDict::new(py);
    stats.set_item("time", r.stats.time.as_secs_f64())?;
    stats.set_item("samples", r.stats.samples)?;
    stats.set_item("rays", r.stats.rays)?;
    stats.set_item("dropped", r.stats.dropped)?;
    stats.set_item("spp", r.spp)?;
    stats.set_item("seed", r.seed)?;
    stats.set_item("resolution", (r.image.width, r.image.height))?;
    stats.set_item("mean", r.image.mean())?;
    stats.set_item("mean_standard_error", r.image.mean_standard_error())?;
    stats.set_item("warnings", r.warnings)?;
    let pixels: Vec<f32> = r.image.pixels.iter().flat_map(|p| p.to_array()).collect();
    Ok((
        PyBytes::new(py, &to_bytes(&pixels)),
        r.image.width,
        r.image.height,
        stats,
    ))
}

/// Loads and renders, as `weft render` does with the same flags (one pass to the target:
/// the image is the same however the CLI splits its passes).
fn run(request: &Request, abort: &AtomicBool) -> Result<Rendered, String> {
    let options = weft_scene::LoadOptions {
        defines: request.defines.clone(),
    };
    let mut loaded = weft_scene::load_file(&request.path, &options).map_err(|e| e.to_string())?;
    if let Some(r) = request.resolution {
        loaded.set_resolution(r);
    }
    let mut settings = loaded.settings.clone();
    if let Some(seed) = request.seed {
        settings.seed = seed;
    }
    settings.threads = request.threads;
    let spp = request.spp.unwrap_or(settings.spp);
    let renderer = Renderer::new(&loaded.scene, &settings).map_err(|e| e.to_string())?;
    let mut film = renderer
        .film(Region::full(settings.resolution))
        .map_err(|e| e.to_string())?;
    let stats = renderer
        .pass(&mut film, spp, abort, &|_, _| {})
        .map_err(|e| e.to_string())?;
    Ok(Rendered {
        image: film.image(),
        stats,
        spp,
        seed: settings.seed,
        warnings: loaded.warnings.clone(),
    })
}
