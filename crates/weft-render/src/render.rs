//! The integrator (unidirectional path tracing with next-event estimation and MIS) and
//! the parallel, deterministic render loop.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use glam::{Vec2, Vec3};
use weft_core::power_heuristic;

use crate::Rgb;
use crate::accel::Ray;
use crate::film::{Filter, Image};
use crate::interaction::Interaction;
use crate::material::{Bsdf, BsdfScratch};
use crate::progressive::{Region, Renderer};
use crate::rng::SampleStream;
use crate::scene::Scene;

/// Which estimators of direct light the integrator combines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Strategy {
    /// BSDF sampling and light sampling, weighted by the power heuristic.
    #[default]
    Mis,
    /// BSDF sampling only (delta lights are still sampled: nothing else can reach them).
    BsdfOnly,
    /// Light sampling only (emission found by BSDF rays counts only after specular bounces).
    LightOnly,
}

/// What each pixel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Output {
    /// Radiance.
    #[default]
    Radiance,
    /// The first hit's albedo.
    Albedo,
    /// The first hit's shading normal, mapped from [-1, 1] to [0, 1].
    Normal,
    /// The first hit's thread direction u, mapped from [-1, 1] to [0, 1].
    ThreadDirection,
    /// The first hit's texture coordinates (fractional part) as red and green.
    Uv,
}

/// How to render.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    /// Image size in pixels.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// Scene seed for the random streams.
    pub seed: u64,
    /// Batch of samples: 0 is the plain render; any other value gives samples independent of
    /// it for the same pixels (see [`crate::progressive::stream_seed`]).
    pub seed_offset: u64,
    /// Longest path, in bounces (1 = direct light only).
    pub max_depth: u32,
    /// Bounces before Russian roulette starts.
    pub rr_depth: u32,
    /// Direct-light estimator.
    pub strategy: Strategy,
    /// What to output.
    pub output: Output,
    /// Pixel filter.
    pub filter: Filter,
    /// Worker threads (None: rayon's default).
    pub threads: Option<usize>,
    /// Tile edge in pixels.
    pub tile_size: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            resolution: (640, 360),
            spp: 16,
            seed: 0,
            seed_offset: 0,
            max_depth: 8,
            rr_depth: 3,
            strategy: Strategy::Mis,
            output: Output::Radiance,
            filter: Filter::default(),
            threads: None,
            tile_size: 16,
        }
    }
}

/// Figures from a render.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderStats {
    /// Wall-clock time of the render loop.
    pub time: Duration,
    /// Camera samples taken.
    pub samples: u64,
    /// Rays traced (camera, extension and shadow rays).
    pub rays: u64,
    /// Samples dropped for a non-finite value.
    pub dropped: u64,
}

impl RenderStats {
    /// Samples per second.
    pub fn samples_per_second(&self) -> f64 {
        self.samples as f64 / self.time.as_secs_f64().max(1e-9)
    }

    /// Rays per second.
    pub fn rays_per_second(&self) -> f64 {
        self.rays as f64 / self.time.as_secs_f64().max(1e-9)
    }
}

/// Why a render cannot run.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Zero-sized image or zero samples.
    #[error("invalid settings: {0}")]
    Settings(String),
    /// The thread pool could not be created.
    #[error("cannot create the thread pool: {0}")]
    ThreadPool(String),
}

/// A path's state through one sample.
pub(crate) struct PathTracer<'a> {
    scene: &'a Scene,
    settings: &'a RenderSettings,
    /// Rays traced so far.
    pub(crate) rays: u64,
    /// Where materials build their tables for a hit's `wo` (cloth's sampling table), kept
    /// for the tracer's life so that they are allocated once.
    scratch: BsdfScratch<'a>,
}

impl<'a> PathTracer<'a> {
    /// A tracer that has traced no rays yet.
    pub(crate) fn new(scene: &'a Scene, settings: &'a RenderSettings) -> PathTracer<'a> {
        PathTracer {
            scene,
            settings,
            rays: 0,
            scratch: BsdfScratch::default(),
        }
    }

    /// Radiance along a camera ray.
    // Inlined into the sample loop, its one caller, as it was before passes moved that
    // loop to another module: 7% of wall-clock time on the Cornell box (cachegrind: more
    // data references and branch misses when it is called).
    #[inline]
    pub(crate) fn li(&mut self, mut ray: Ray, s: &mut SampleStream) -> Rgb {
        let scene = self.scene;
        let strategy = self.settings.strategy;
        let mut l = Rgb::ZERO;
        let mut beta = Rgb::ONE;
        let mut specular_bounce = false;
        let mut prev_pdf = 0.0f32;
        let mut prev_p = Vec3::ZERO;
        let mut depth = 0u32;
        let mut scratch = std::mem::take(&mut self.scratch);
        loop {
            self.rays += 1;
            let Some(hit) = scene.intersect(&ray) else {
                // Escaped: environment lights.
                let d = ray.d.normalize();
                for &li in &scene.infinite_lights {
                    let light = &scene.lights[li as usize];
                    let le = light.le(d);
                    if le == Rgb::ZERO {
                        continue;
                    }
                    let w = if depth == 0 || specular_bounce || strategy == Strategy::BsdfOnly {
                        1.0
                    } else if strategy == Strategy::LightOnly {
                        0.0
                    } else {
                        let pdf_light =
                            scene.light_sampler.pmf(li as usize) * light.pdf_infinite(d);
                        power_heuristic(prev_pdf, pdf_light)
                    };
                    l += beta * le * w;
                }
                break;
            };
            let it = scene.interaction(&hit);
            let wo = -ray.d.normalize();

            // Emission found by the path.
            if let Some((li, le)) = scene.emitted(&it, wo) {
                if le != Rgb::ZERO {
                    let w = if depth == 0 || specular_bounce || strategy == Strategy::BsdfOnly {
                        1.0
                    } else if strategy == Strategy::LightOnly {
                        0.0
                    } else if let crate::light::Light::Area(a) = &scene.lights[li as usize] {
                        let pdf_light =
                            scene.light_sampler.pmf(li as usize) * a.pdf(prev_p, it.p, it.ng);
                        power_heuristic(prev_pdf, pdf_light)
                    } else {
                        1.0
                    };
                    l += beta * le * w;
                }
            }
            if depth >= self.settings.max_depth {
                break;
            }

            let material = &scene.materials[scene.objects[it.object as usize].material as usize];
            let bsdf = it.bsdf(material, wo, &mut scratch);
            let flags = bsdf.flags();

            // Next-event estimation.
            let u_light = s.next_1d();
            let u_light2 = s.next_2d();
            if flags.has_density() && !scene.lights.is_empty() {
                l += beta * self.sample_direct(&it, &bsdf, u_light, u_light2);
            }

            // Continue the path by sampling the BSDF.
            let u_lobe = s.next_1d();
            let u_dir = s.next_2d();
            let Some(bs) = bsdf.sample(u_lobe, u_dir) else {
                break;
            };
            if bs.weight == Rgb::ZERO {
                break;
            }
            beta *= bs.weight;
            specular_bounce = bs.specular;
            prev_pdf = bs.pdf;
            prev_p = it.p;
            ray = it.spawn_ray(bs.wi);
            depth += 1;

            // Russian roulette.
            let u_rr = s.next_1d();
            if depth > self.settings.rr_depth {
                let m = beta.max_element();
                if m < 1.0 {
                    let q = (1.0 - m).max(0.0);
                    if u_rr < q {
                        break;
                    }
                    beta /= 1.0 - q;
                }
            }
        }
        self.scratch = scratch;
        l
    }

    /// One light sample, with its MIS weight, for the reflected radiance at `it`.
    #[inline]
    fn sample_direct(&mut self, it: &Interaction, bsdf: &Bsdf, u_light: f32, u: Vec2) -> Rgb {
        let scene = self.scene;
        let strategy = self.settings.strategy;
        let (li, pmf, _) = scene.light_sampler.sample(u_light);
        if pmf == 0.0 {
            return Rgb::ZERO;
        }
        let light = &scene.lights[li];
        let Some(ls) = light.sample_li(it.p, u) else {
            return Rgb::ZERO;
        };
        if strategy == Strategy::BsdfOnly && !ls.delta {
            return Rgb::ZERO;
        }
        let f = bsdf.eval(ls.wi);
        if f == Rgb::ZERO {
            return Rgb::ZERO;
        }
        // Shadow ray.
        let shadow = it.spawn_ray_to(&ls.target, ls.wi);
        self.rays += 1;
        if scene.occluded(&shadow) {
            return Rgb::ZERO;
        }
        let pdf_light = pmf * ls.pdf;
        let w = if ls.delta || strategy == Strategy::LightOnly {
            1.0
        } else {
            power_heuristic(pdf_light, bsdf.pdf(ls.wi))
        };
        f * ls.li * (w / pdf_light)
    }

    /// Debug outputs: properties of the first hit.
    pub(crate) fn debug(&mut self, ray: Ray) -> Rgb {
        self.rays += 1;
        let Some(hit) = self.scene.intersect(&ray) else {
            return Rgb::ZERO;
        };
        let it = self.scene.interaction(&hit);
        match self.settings.output {
            Output::Albedo => {
                let m =
                    &self.scene.materials[self.scene.objects[it.object as usize].material as usize];
                it.albedo(m, -ray.d.normalize())
            }
            Output::Normal => it.frame.z * 0.5 + Vec3::splat(0.5),
            Output::ThreadDirection => it.frame.x * 0.5 + Vec3::splat(0.5),
            Output::Uv => Vec3::new(it.uv.x.rem_euclid(1.0), it.uv.y.rem_euclid(1.0), 0.0),
            Output::Radiance => Rgb::ZERO,
        }
    }
}

/// Render a scene in one pass of `settings.spp` samples per pixel. `progress(done, total)`
/// is called (from worker threads) after each tile. For passes, time budgets and regions,
/// use [`crate::progressive::Renderer`].
pub fn render(
    scene: &Scene,
    settings: &RenderSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Image, RenderStats), RenderError> {
    if settings.spp == 0 {
        return Err(RenderError::Settings("0 samples per pixel".into()));
    }
    let renderer = Renderer::new(scene, settings)?;
    let mut film = renderer.film(Region::full(settings.resolution))?;
    let pass = renderer.pass(&mut film, settings.spp, &AtomicBool::new(false), progress)?;
    let stats = RenderStats {
        time: pass.time,
        samples: pass.samples,
        rays: pass.rays,
        dropped: pass.dropped,
    };
    Ok((film.image(), stats))
}
