//! The film of a progressive render: running sums for each pixel of a region of the image,
//! stored by tile so that the workers of a pass each own a tile outright.
//!
//! Sample `i` of pixel (x, y) always uses the same random stream and is added to the
//! pixel's sums in index order, so the image after `n` samples per pixel is bit-identical
//! however the samples were split into passes, sessions or threads. That is what makes
//! interrupting, checkpointing and resuming exact, and tiles merge bit for bit. A
//! splatting film ([`Reconstruction::Splat`]) keeps that: a pixel's sums take the
//! samples of its neighbours too, in an order that depends on nothing but the pixel and
//! the sample index (`splat.rs`), so its tiles are still owned outright by one worker.

use super::{Image, PixelAccumulator, Reconstruction, Region};
use crate::Rgb;
use crate::error::RenderError;

/// One tile of the film: its rectangle and its pixels' sums, row-major.
#[derive(Clone, Debug)]
pub(crate) struct FilmTile {
    /// The tile's rectangle of the image.
    pub(crate) rect: Region,
    /// Its pixels' sums, row-major.
    pub(crate) pixels: Vec<PixelAccumulator>,
    /// The extra channels' filter-weighted sums, `channels` per pixel, row-major: empty
    /// when the film has none.
    pub(crate) extra: Vec<f64>,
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
    /// The extra channels' names ([`crate::channel_names`]), none for a plain render.
    channels: Vec<String>,
    /// Whether each sample counts in its own pixel only or is splatted.
    reconstruction: Reconstruction,
}

impl Film {
    /// An empty film for `region` of an image of `resolution`, in tiles of `tile_size`,
    /// each sample counting in its own pixel only ([`Reconstruction::Pixel`]).
    pub fn new(
        resolution: (u32, u32),
        region: Region,
        tile_size: u32,
    ) -> Result<Film, RenderError> {
        Film::with_channels(
            resolution,
            region,
            tile_size,
            Vec::new(),
            Reconstruction::Pixel,
        )
    }

    /// An empty film as [`Film::new`] gives, which also sums the extra channels named
    /// `channels` (see [`crate::ChannelGroup`]) and reconstructs its pixels as
    /// `reconstruction` says.
    pub fn with_channels(
        resolution: (u32, u32),
        region: Region,
        tile_size: u32,
        channels: Vec<String>,
        reconstruction: Reconstruction,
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
                    extra: vec![0.0; rect.area() as usize * channels.len()],
                });
            }
        }
        Ok(Film {
            resolution,
            region,
            tile_size: ts,
            tiles,
            channels,
            reconstruction,
        })
    }

    /// How its pixels are made of samples.
    pub fn reconstruction(&self) -> Reconstruction {
        self.reconstruction
    }

    /// The names of the extra channels it sums (none for a plain render).
    pub fn channel_names(&self) -> &[String] {
        &self.channels
    }

    /// The extra channels' filter-weighted sums, `channel_names().len()` per pixel in
    /// row-major order of the region (for checkpoints).
    pub fn channel_sums(&self) -> Vec<f64> {
        let k = self.channels.len();
        let mut out = vec![0.0; self.region.area() as usize * k];
        if k == 0 {
            return out;
        }
        self.for_each_index(|tile, i, j| {
            out[j * k..(j + 1) * k].copy_from_slice(&tile.extra[i * k..(i + 1) * k]);
        });
        out
    }

    /// Replace the extra channels' sums with `sums`, as [`Film::channel_sums`] gives them.
    pub fn set_channel_sums(&mut self, sums: &[f64]) -> Result<(), RenderError> {
        let k = self.channels.len();
        if sums.len() as u64 != self.region.area() * k as u64 {
            return Err(RenderError::Settings(format!(
                "{} channel sums given for {} channels of a region of {}",
                sums.len(),
                k,
                self.region.area()
            )));
        }
        let rw = self.region.width() as usize;
        let (rx, ry) = (self.region.x0 as usize, self.region.y0 as usize);
        for tile in &mut self.tiles {
            let tw = tile.rect.width() as usize;
            for i in 0..tile.pixels.len() {
                let x = tile.rect.x0 as usize + i % tw - rx;
                let y = tile.rect.y0 as usize + i / tw - ry;
                let j = y * rw + x;
                tile.extra[i * k..(i + 1) * k].copy_from_slice(&sums[j * k..(j + 1) * k]);
            }
        }
        Ok(())
    }

    /// Each extra channel's image: per pixel, its filter-weighted mean (0 for a pixel
    /// without samples), in row-major order of the region; one list per channel, in the
    /// order of [`Film::channel_names`].
    pub fn channel_images(&self) -> Vec<Vec<f32>> {
        let k = self.channels.len();
        let n = self.region.area() as usize;
        let mut out = vec![vec![0.0f32; n]; k];
        self.for_each_index(|tile, i, j| {
            let w = tile.pixels[i].sum_w;
            if w > 0.0 {
                for (c, image) in out.iter_mut().enumerate() {
                    image[j] = (tile.extra[i * k + c] / w) as f32;
                }
            }
        });
        out
    }

    /// Visit every pixel of the region with its tile, its index in the tile and its index
    /// in row-major order of the region.
    fn for_each_index(&self, mut f: impl FnMut(&FilmTile, usize, usize)) {
        let rw = self.region.width() as usize;
        for tile in &self.tiles {
            let tw = tile.rect.width() as usize;
            for i in 0..tile.pixels.len() {
                let x = tile.rect.x0 as usize + i % tw - self.region.x0 as usize;
                let y = tile.rect.y0 as usize + i / tw - self.region.y0 as usize;
                f(tile, i, y * rw + x);
            }
        }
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

    /// The tiles, for the workers of a pass.
    pub(crate) fn tiles_mut(&mut self) -> &mut [FilmTile] {
        &mut self.tiles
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
        let splat = self.reconstruction == Reconstruction::Splat;
        self.for_each_pixel(|i, p| {
            let (m, v) = if splat { p.finish_splat() } else { p.finish() };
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
            p.add(Rgb::splat(i as f32));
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
}
