//! Progressive rendering: a film that keeps every pixel's running sums, and passes that
//! bring each pixel of a region to a target sample count.
//!
//! Sample `i` of pixel (x, y) always uses the same random stream (see [`crate::rng`]) and
//! is added to the pixel's sums in index order, so the image after `n` samples per pixel is
//! bit-identical however the samples were split into passes, sessions or threads. That is
//! what makes interrupting, checkpointing and resuming exact, and tiles merge bit for bit.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use glam::Vec2;
use rayon::prelude::*;

use crate::Rgb;
use crate::film::{FilterSampler, Image, PixelAccumulator};
use crate::render::{Output, PathTracer, RenderError, RenderSettings};
use crate::rng::SampleStream;
use crate::scene::Scene;

/// A rectangle of pixels, half-open: x0 <= x < x1, y0 <= y < y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole image.
    pub fn full((w, h): (u32, u32)) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: w,
            y1: h,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Number of pixels.
    pub fn area(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    /// Whether it is non-empty and lies inside an image of `resolution`.
    pub fn fits(&self, (w, h): (u32, u32)) -> bool {
        self.x0 < self.x1 && self.y0 < self.y1 && self.x1 <= w && self.y1 <= h
    }

    /// Whether the two regions share a pixel.
    pub fn overlaps(&self, other: &Region) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

/// One tile of the film: its rectangle and its pixels' sums, row-major.
#[derive(Clone, Debug)]
struct FilmTile {
    rect: Region,
    pixels: Vec<PixelAccumulator>,
}

/// The film of a progressive render: running sums for each pixel of a region of the image.
///
/// Pixels are stored by tile, so the workers of a pass each own a tile outright.
#[derive(Clone, Debug)]
pub struct Film {
    resolution: (u32, u32),
    region: Region,
    tile_size: u32,
    tiles: Vec<FilmTile>,
}

impl Film {
    /// An empty film for `region` of an image of `resolution`, in tiles of `tile_size`.
    pub fn new(
        resolution: (u32, u32),
        region: Region,
        tile_size: u32,
    ) -> Result<Film, RenderError> {
        let (w, h) = resolution;
        if w == 0 || h == 0 {
            return Err(RenderError::Settings(format!(
                "resolution {w}x{h} is empty"
            )));
        }
        if !region.fits(resolution) {
            return Err(RenderError::Settings(format!(
                "the region {region} is empty or outside the {w}x{h} image"
            )));
        }
        let ts = tile_size.max(1);
        let mut tiles = Vec::new();
        for y0 in (region.y0..region.y1).step_by(ts as usize) {
            for x0 in (region.x0..region.x1).step_by(ts as usize) {
                let rect = Region {
                    x0,
                    y0,
                    x1: (x0 + ts).min(region.x1),
                    y1: (y0 + ts).min(region.y1),
                };
                tiles.push(FilmTile {
                    rect,
                    pixels: vec![PixelAccumulator::default(); rect.area() as usize],
                });
            }
        }
        Ok(Film {
            resolution,
            region,
            tile_size: ts,
            tiles,
        })
    }

    /// The size of the whole image.
    pub fn resolution(&self) -> (u32, u32) {
        self.resolution
    }

    /// The edge of its tiles in pixels.
    pub fn tile_size(&self) -> u32 {
        self.tile_size
    }

    /// The pixels this film holds.
    pub fn region(&self) -> Region {
        self.region
    }

    /// Visit every pixel of the region in row-major order with its index in the region.
    fn for_each_pixel(&self, mut f: impl FnMut(usize, &PixelAccumulator)) {
        let rw = self.region.width() as usize;
        for tile in &self.tiles {
            let tw = tile.rect.width() as usize;
            for (i, p) in tile.pixels.iter().enumerate() {
                let x = tile.rect.x0 as usize + i % tw - self.region.x0 as usize;
                let y = tile.rect.y0 as usize + i / tw - self.region.y0 as usize;
                f(y * rw + x, p);
            }
        }
    }

    /// The pixels' sums in row-major order of the region.
    pub fn accumulators(&self) -> Vec<PixelAccumulator> {
        let mut out = vec![PixelAccumulator::default(); self.region.area() as usize];
        self.for_each_pixel(|i, p| out[i] = *p);
        out
    }

    /// Replace the pixels' sums with `pixels`, given in row-major order of the region.
    pub fn set_accumulators(&mut self, pixels: &[PixelAccumulator]) -> Result<(), RenderError> {
        if pixels.len() as u64 != self.region.area() {
            return Err(RenderError::Settings(format!(
                "{} pixels given for a region of {}",
                pixels.len(),
                self.region.area()
            )));
        }
        let rw = self.region.width() as usize;
        let (rx, ry) = (self.region.x0 as usize, self.region.y0 as usize);
        for tile in &mut self.tiles {
            let tw = tile.rect.width() as usize;
            for (i, p) in tile.pixels.iter_mut().enumerate() {
                let x = tile.rect.x0 as usize + i % tw - rx;
                let y = tile.rect.y0 as usize + i / tw - ry;
                *p = pixels[y * rw + x];
            }
        }
        Ok(())
    }

    /// The image of the region so far: each pixel's mean and the variance of that mean.
    pub fn image(&self) -> Image {
        let n = self.region.area() as usize;
        let mut image = Image {
            width: self.region.width(),
            height: self.region.height(),
            pixels: vec![Rgb::ZERO; n],
            variance: vec![Rgb::ZERO; n],
        };
        self.for_each_pixel(|i, p| {
            let (m, v) = p.finish();
            image.pixels[i] = m;
            image.variance[i] = v;
        });
        image
    }

    /// Samples taken by each pixel, row-major over the region.
    pub fn sample_counts(&self) -> Vec<u32> {
        let mut out = vec![0; self.region.area() as usize];
        self.for_each_pixel(|i, p| out[i] = p.taken());
        out
    }

    /// The fewest and the most samples any pixel has taken.
    pub fn spp_range(&self) -> (u32, u32) {
        let mut lo = u32::MAX;
        let mut hi = 0;
        for p in self.tiles.iter().flat_map(|t| &t.pixels) {
            lo = lo.min(p.taken());
            hi = hi.max(p.taken());
        }
        (lo, hi)
    }
}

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
        weft_core::mix64(seed ^ weft_core::mix64(seed_offset ^ 0x5eed_0ff5_e7ba_7c4e))
    }
}

/// Renders passes of a scene into [`Film`]s on its own thread pool.
pub struct Renderer<'a> {
    scene: &'a Scene,
    settings: RenderSettings,
    filter: FilterSampler,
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
            filter: FilterSampler::new(settings.filter),
            pool,
            stream_seed: stream_seed(settings.seed, settings.seed_offset),
        })
    }

    /// An empty film for `region` of this render's image.
    pub fn film(&self, region: Region) -> Result<Film, RenderError> {
        Film::new(self.settings.resolution, region, self.settings.tile_size)
    }

    /// Bring every pixel of `film` to `target` samples. Workers stop at the next pixel once
    /// `abort` is set; pixels keep the samples they have. `progress(done, total)` is called
    /// after each tile.
    pub fn pass(
        &self,
        film: &mut Film,
        target: u32,
        abort: &AtomicBool,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<PassStats, RenderError> {
        if film.resolution != self.settings.resolution {
            return Err(RenderError::Settings(format!(
                "the film is {:?} but the render is {:?}",
                film.resolution, self.settings.resolution
            )));
        }
        let total = film.tiles.len() as u64;
        let done = AtomicU64::new(0);
        let start = Instant::now();
        let per_tile: Vec<PassStats> = self.pool.install(|| {
            film.tiles
                .par_iter_mut()
                .map(|tile| {
                    let s = self.render_tile(tile, target, abort);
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

    /// Bring one tile's pixels to `target` samples.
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
                let mut s = SampleStream::new(x, y, index, self.stream_seed);
                let (d, weight) = self.filter.sample(s.next_2d());
                let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) + d;
                let ray = scene.camera.ray(film, settings.resolution, s.next_2d());
                let l = match settings.output {
                    Output::Radiance => pt.li(ray, &mut s),
                    _ => pt.debug(ray),
                };
                if l.is_finite() {
                    acc.add(l, weight);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accumulators_round_trip_through_tiles() {
        let region = Region {
            x0: 3,
            y0: 2,
            x1: 40,
            y1: 21,
        };
        let mut film = Film::new((50, 30), region, 8).unwrap();
        let mut pixels = vec![PixelAccumulator::default(); region.area() as usize];
        for (i, p) in pixels.iter_mut().enumerate() {
            p.add(Rgb::splat(i as f32), 1.0);
        }
        film.set_accumulators(&pixels).unwrap();
        assert_eq!(film.accumulators(), pixels);
        let image = film.image();
        assert_eq!((image.width, image.height), (37, 19));
        // Row-major order of the region: pixel (x, y) holds the value y * 37 + x.
        assert_eq!(image.pixels[37 * 5 + 7], Rgb::splat((37 * 5 + 7) as f32));
    }

    #[test]
    fn regions_outside_the_image_are_refused() {
        let r = |x0, y0, x1, y1| Region { x0, y0, x1, y1 };
        assert!(Film::new((10, 10), r(0, 0, 11, 10), 4).is_err());
        assert!(Film::new((10, 10), r(5, 0, 5, 10), 4).is_err());
        assert!(Film::new((10, 10), r(0, 0, 10, 10), 4).is_ok());
        assert!(r(0, 0, 5, 5).overlaps(&r(4, 4, 6, 6)));
        assert!(!r(0, 0, 5, 5).overlaps(&r(5, 0, 6, 5)));
    }

    #[test]
    fn batch_zero_is_the_scene_seed_and_others_differ() {
        assert_eq!(stream_seed(42, 0), 42);
        let seeds: std::collections::HashSet<u64> = (0..100).map(|k| stream_seed(42, k)).collect();
        assert_eq!(seeds.len(), 100);
    }
}
