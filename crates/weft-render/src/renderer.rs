//! The render loop: a [`Renderer`] brings every pixel of a [`Film`] to a target sample
//! count in passes, tile by tile on its own thread pool; [`render`] is one pass of a whole
//! image.
//!
//! Sample `i` of pixel (x, y) always uses the same random stream ([`SampleStream::for_sample`])
//! and is added to the pixel's sums in index order, so the image after `n` samples per
//! pixel is bit-identical however the samples were split into passes, sessions or threads.
//! A box filter's sample counts in its own pixel; a Gaussian's is splatted onto every
//! pixel the filter reaches, gathered tile by tile in a fixed order (`film/splat.rs`).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use glam::Vec2;
use rayon::prelude::*;
use weft_core::mix64;

use crate::channels::channel_names;
use crate::error::RenderError;
use crate::film::{Film, FilmTile, Image, Reconstruction, Region, SplatWindow};
use crate::integrator::PathTracer;
use crate::rng::SampleStream;
use crate::scene::Scene;
use crate::settings::{Output, RenderSettings};
use crate::{Ray, Rgb};

/// Figures from one pass (or a sum of passes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassStats {
    /// Wall-clock time.
    pub time: Duration,
    /// Camera samples taken.
    pub samples: u64,
    /// Rays traced.
    pub rays: u64,
    /// Samples dropped for a non-finite value.
    pub dropped: u64,
    /// Whether the pass was stopped before every pixel reached its target.
    pub aborted: bool,
}

impl PassStats {
    /// Add another pass's figures to these.
    pub fn add(&mut self, other: &PassStats) {
        self.time += other.time;
        self.samples += other.samples;
        self.rays += other.rays;
        self.dropped += other.dropped;
        self.aborted |= other.aborted;
    }
}

/// The random-stream seed of a batch: the scene seed for batch 0, and for any other
/// `seed_offset` a seed mixed from both, so batches are independent of each other.
pub fn stream_seed(seed: u64, seed_offset: u64) -> u64 {
    if seed_offset == 0 {
        seed
    } else {
        mix64(seed ^ mix64(seed_offset ^ 0x5eed_0ff5_e7ba_7c4e))
    }
}

/// Renders passes of a scene into [`Film`]s on its own thread pool.
pub struct Renderer<'a> {
    scene: &'a Scene,
    settings: RenderSettings,
    pool: rayon::ThreadPool,
    stream_seed: u64,
}

impl<'a> Renderer<'a> {
    /// A renderer for `scene` with `settings` (its `spp` is not used: passes give targets).
    pub fn new(scene: &'a Scene, settings: &RenderSettings) -> Result<Renderer<'a>, RenderError> {
        let (w, h) = settings.resolution;
        if w == 0 || h == 0 {
            return Err(RenderError::Settings(format!(
                "resolution {w}x{h} is empty"
            )));
        }
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(n) = settings.threads {
            builder = builder.num_threads(n.max(1));
        }
        let pool = builder
            .build()
            .map_err(|e| RenderError::ThreadPool(e.to_string()))?;
        Ok(Renderer {
            scene,
            settings: settings.clone(),
            pool,
            stream_seed: stream_seed(settings.seed, settings.seed_offset),
        })
    }

    /// An empty film for `region` of this render's image.
    pub fn film(&self, region: Region) -> Result<Film, RenderError> {
        Film::with_channels(
            self.settings.resolution,
            region,
            self.settings.tile_size,
            channel_names(&self.settings.channels),
            self.settings.filter.reconstruction(),
        )
    }

    /// Bring every pixel of `film` to `target` samples. Workers stop at the next pixel (a
    /// splatting film: at the next sample index of the tile) once `abort` is set; pixels
    /// keep the samples they have. `progress(done, total)` is called
    /// after each tile.
    pub fn pass(
        &self,
        film: &mut Film,
        target: u32,
        abort: &AtomicBool,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<PassStats, RenderError> {
        if film.resolution() != self.settings.resolution {
            return Err(RenderError::Settings(format!(
                "the film is {:?} but the render is {:?}",
                film.resolution(),
                self.settings.resolution
            )));
        }
        let names = channel_names(&self.settings.channels);
        if film.channel_names() != names.as_slice() {
            return Err(RenderError::Settings(format!(
                "the film has the channels [{}] but the render makes [{}]",
                film.channel_names().join(", "),
                names.join(", ")
            )));
        }
        let reconstruction = self.settings.filter.reconstruction();
        if film.reconstruction() != reconstruction {
            let name = |r| match r {
                Reconstruction::Pixel => "gives each sample to its own pixel (a box filter)",
                Reconstruction::Splat => "splats each sample onto the pixels its filter reaches",
            };
            return Err(RenderError::Settings(format!(
                "the film {}, but this render's filter {}: its sums cannot be continued",
                name(film.reconstruction()),
                name(reconstruction)
            )));
        }
        let tiles = film.tiles_mut();
        let total = tiles.len() as u64;
        let done = AtomicU64::new(0);
        let start = Instant::now();
        let per_tile: Vec<PassStats> = self.pool.install(|| {
            tiles
                .par_iter_mut()
                .map(|tile| {
                    let s = if reconstruction == Reconstruction::Splat {
                        self.render_tile_splat(tile, target, abort)
                    } else if tile.extra.is_empty() {
                        self.render_tile(tile, target, abort)
                    } else {
                        self.render_tile_with_channels(tile, target, abort)
                    };
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                    s
                })
                .collect()
        });
        let mut stats = PassStats::default();
        for s in &per_tile {
            stats.add(s);
        }
        stats.time = start.elapsed();
        Ok(stats)
    }

    /// Sample `index` of pixel (x, y) at `film`, a point of the film: the camera ray and
    /// its radiance (or debug value). `s` is the sample's stream, its first two numbers
    /// already drawn for the point. The one definition every tile loop uses.
    #[inline(always)]
    fn trace(&self, pt: &mut PathTracer<'_>, film: Vec2, s: &mut SampleStream) -> (Ray, Rgb) {
        let settings = &self.settings;
        let u_lens = s.next_2d();
        let ray = self.scene.camera.ray(film, settings.resolution, u_lens);
        let l = match settings.output {
            Output::Radiance => {
                let diff = pt.camera_differential(&ray, film, u_lens);
                pt.li(ray, diff, s)
            }
            _ => pt.debug(ray),
        };
        (ray, l)
    }

    /// The stream of sample `index` of pixel (x, y).
    #[inline(always)]
    fn stream(&self, x: u32, y: u32, index: u32) -> SampleStream {
        SampleStream::for_sample(self.settings.sampler, x, y, index, self.stream_seed)
    }

    /// Sample `index` of pixel (x, y) under a box filter: its offset from the pixel
    /// centre is uniform over the box, its weight 1.
    #[inline(always)]
    fn sample(&self, pt: &mut PathTracer<'_>, x: u32, y: u32, index: u32) -> (Ray, Rgb) {
        let mut s = self.stream(x, y, index);
        let d = self.settings.filter.box_offset(s.next_2d());
        let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) + d;
        self.trace(pt, film, &mut s)
    }

    /// Bring one tile's pixels to `target` samples with a splatting filter: index by
    /// index, the samples of the tile and its margin, each uniform in its own pixel, are
    /// taken and gathered into the tile's pixels ([`SplatWindow`]). The abort is checked
    /// between indices, so every pixel of the tile keeps whole indices.
    fn render_tile_splat(&self, tile: &mut FilmTile, target: u32, abort: &AtomicBool) -> PassStats {
        let mut stats = PassStats::default();
        let Some(lo) = tile.pixels.iter().map(|p| p.taken()).min() else {
            return stats;
        };
        if lo >= target {
            return stats;
        }
        let mut pt = PathTracer::new(self.scene, &self.settings);
        let k = tile.extra.len() / tile.pixels.len().max(1);
        let mut window =
            SplatWindow::new(self.settings.filter, tile.rect, self.settings.resolution, k);
        for index in lo..target {
            if abort.load(Ordering::Relaxed) {
                stats.aborted = true;
                break;
            }
            window.take(|x, y, values| {
                let mut s = self.stream(x, y, index);
                let film = Vec2::new(x as f32, y as f32) + s.next_2d();
                let (ray, l) = self.trace(&mut pt, film, &mut s);
                if k > 0 {
                    pt.channel_values(&ray, l, values);
                }
                (film, l)
            });
            let taken = window.gather(tile, index);
            stats.samples += taken.samples;
            stats.dropped += taken.dropped;
        }
        stats.rays = pt.rays;
        stats
    }

    /// Bring one tile's pixels to `target` samples under a box filter.
    fn render_tile(&self, tile: &mut FilmTile, target: u32, abort: &AtomicBool) -> PassStats {
        let scene = self.scene;
        let settings = &self.settings;
        let mut pt = PathTracer::new(scene, settings);
        let mut stats = PassStats::default();
        let tw = tile.rect.width();
        for (i, acc) in tile.pixels.iter_mut().enumerate() {
            if acc.taken() >= target {
                continue;
            }
            if abort.load(Ordering::Relaxed) {
                stats.aborted = true;
                break;
            }
            let (x, y) = (tile.rect.x0 + i as u32 % tw, tile.rect.y0 + i as u32 / tw);
            for index in acc.taken()..target {
                let (_, l) = self.sample(&mut pt, x, y, index);
                if l.is_finite() {
                    acc.add(l);
                } else {
                    acc.drop_sample();
                    stats.dropped += 1;
                }
                stats.samples += 1;
            }
        }
        stats.rays = pt.rays;
        stats
    }

    /// [`Renderer::render_tile`] for a film with extra channels: each sample also adds its
    /// channels' values ([`crate::ChannelGroup`]) with its filter weight (1). A separate loop,
    /// so that a render without channels runs the very code it ran before they existed.
    fn render_tile_with_channels(
        &self,
        tile: &mut FilmTile,
        target: u32,
        abort: &AtomicBool,
    ) -> PassStats {
        let scene = self.scene;
        let settings = &self.settings;
        let mut pt = PathTracer::new(scene, settings);
        let mut stats = PassStats::default();
        let tw = tile.rect.width();
        let k = tile.extra.len() / tile.pixels.len().max(1);
        let mut values = Vec::with_capacity(k);
        for (i, acc) in tile.pixels.iter_mut().enumerate() {
            if acc.taken() >= target {
                continue;
            }
            if abort.load(Ordering::Relaxed) {
                stats.aborted = true;
                break;
            }
            let (x, y) = (tile.rect.x0 + i as u32 % tw, tile.rect.y0 + i as u32 / tw);
            let sums = &mut tile.extra[i * k..(i + 1) * k];
            for index in acc.taken()..target {
                let (ray, l) = self.sample(&mut pt, x, y, index);
                values.clear();
                pt.channel_values(&ray, l, &mut values);
                // A sample dropped for a non-finite radiance or channel adds to nothing.
                if l.is_finite() && values.iter().all(|v| v.is_finite()) {
                    acc.add(l);
                    for (s, &v) in sums.iter_mut().zip(&values) {
                        *s += v as f64;
                    }
                } else {
                    acc.drop_sample();
                    stats.dropped += 1;
                }
                stats.samples += 1;
            }
        }
        stats.rays = pt.rays;
        stats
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

/// Render a scene in one pass of `settings.spp` samples per pixel. `progress(done, total)`
/// is called (from worker threads) after each tile. For passes, time budgets and regions,
/// use [`Renderer`].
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batch_zero_is_the_scene_seed_and_others_differ() {
        assert_eq!(stream_seed(42, 0), 42);
        let seeds: std::collections::HashSet<u64> = (0..100).map(|k| stream_seed(42, k)).collect();
        assert_eq!(seeds.len(), 100);
    }
}
