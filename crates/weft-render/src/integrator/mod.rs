//! The integrator: unidirectional path tracing with next-event estimation and multiple
//! importance sampling (`path.rs`), and the debug outputs that show properties of the
//! first hit instead of radiance (`debug.rs`); what the woven cloth adds, ray
//! differentials and shadow rays through its gaps (`weave.rs`).
//!
//! It sees materials only through [`Bsdf`](crate::material::Bsdf) and lights only through
//! the [`Light`](crate::light::Light) interface: no match on a material's or a light's
//! kind, no frame or ray-offset arithmetic.

mod channels;
mod debug;
mod path;
mod sky_bsdf;
mod weave;

use std::cell::RefCell;

use crate::material::BsdfScratch;
use crate::scene::Scene;
use crate::settings::RenderSettings;

/// A path tracer for one worker: the scene, the settings, and what it keeps from sample
/// to sample.
pub(crate) struct PathTracer<'a> {
    scene: &'a Scene,
    settings: &'a RenderSettings,
    /// Rays traced so far.
    pub(crate) rays: u64,
    /// Where materials build their tables for a hit's `wo` (cloth's sampling table), kept
    /// for the tracer's life so that they are allocated once. In a cell so that the path
    /// loop borrows it in place while it calls the tracer's other methods (taking it out
    /// and putting it back cost a `Default` and a drop per camera sample).
    scratch: RefCell<BsdfScratch<'a>>,
    /// Whether the scene has a woven cloth, so that camera rays carry differentials.
    differentials: bool,
    /// Whether the scene has a cloth with see-through gaps, so that shadow rays may
    /// cross cloth.
    see_through: bool,
}

impl<'a> PathTracer<'a> {
    /// A tracer that has traced no rays yet.
    pub(crate) fn new(scene: &'a Scene, settings: &'a RenderSettings) -> PathTracer<'a> {
        PathTracer {
            scene,
            settings,
            rays: 0,
            scratch: RefCell::default(),
            differentials: weave::has_woven_cloth(scene),
            see_through: weave::has_see_through_cloth(scene),
        }
    }
}
