//! Splatting, as a gather: the samples of one sample index over a tile and its margin,
//! and their filter-weighted sums into the tile's pixels.
//!
//! A pixel of a splatting film is `Σ w(x_i - c_p) L_i / Σ w(x_i - c_p)` over every
//! sample `i` whose filter reaches the pixel's centre `c_p`, the samples uniform in their
//! own pixels. Its sums are defined in one order: for each sample index `s` in turn, for
//! each pixel `q` of the window of `margin` pixels around it in raster order, sample
//! `(q, s)` if it reaches the pixel. Sample `(q, s)` is a pure function of the seed, `q`
//! and `s` (`SampleStream::for_sample`), so a tile computes the samples of its pixels and
//! of a margin around them (clipped to the image), which the neighbouring tiles compute
//! again, and gathers them into its own pixels in that order. Nothing depends on which
//! tile, thread, pass, session or region part computes a pixel: the image after `n`
//! samples per pixel is the same bits however it was made.

use glam::Vec2;

use super::{FilmTile, Filter, Region};
use crate::Rgb;

/// The least tile edge a render with a splatting film should use: its tiles take the
/// samples of a margin around them too, `(T + 2m)^2 / T^2` as many as their own for tiles
/// of `T` and a margin of `m` (1.13 for 64 and 2, against 1.56 for 16).
pub const SPLAT_TILE_SIZE: u32 = 64;

/// The samples of one index over a tile's window (the tile and its margin within the
/// image), with the filter's weights towards each pixel they can reach.
pub(crate) struct SplatWindow {
    filter: Filter,
    /// The Gaussian's value at its radius.
    e_r: f32,
    margin: u32,
    /// The tile's pixels and the margin around them, clipped to the image.
    window: Region,
    /// Per sample of the window, row-major: its radiance.
    radiance: Vec<Rgb>,
    /// Whether the sample and its extra channels are finite (the others count nowhere).
    finite: Vec<bool>,
    /// Per sample, `2 margin + 1` weights along x towards the pixels from `margin` left of
    /// its own to `margin` right; the same along y.
    wx: Vec<f32>,
    wy: Vec<f32>,
    /// Extra channels, `channels` per sample.
    values: Vec<f32>,
    channels: usize,
}

/// What one index of a tile took: its pixels' samples, and those dropped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct IndexStats {
    /// Samples of the tile's own pixels gathered (the margin's are not counted).
    pub(crate) samples: u64,
    /// Of them, those dropped for a non-finite value.
    pub(crate) dropped: u64,
}

impl SplatWindow {
    /// The window of `tile` in an image of `resolution` for `filter`, with `channels`
    /// extra channels per sample.
    pub(crate) fn new(
        filter: Filter,
        tile: Region,
        resolution: (u32, u32),
        channels: usize,
    ) -> SplatWindow {
        let m = filter.margin();
        let window = Region {
            x0: tile.x0.saturating_sub(m),
            y0: tile.y0.saturating_sub(m),
            x1: (tile.x1 + m).min(resolution.0),
            y1: (tile.y1 + m).min(resolution.1),
        };
        let n = window.area() as usize;
        let taps = (2 * m + 1) as usize;
        SplatWindow {
            filter,
            e_r: filter.gaussian_floor(),
            margin: m,
            window,
            radiance: vec![Rgb::ZERO; n],
            finite: vec![false; n],
            wx: vec![0.0; n * taps],
            wy: vec![0.0; n * taps],
            values: vec![0.0; n * channels],
            channels,
        }
    }

    /// Take the samples of one index: `sample(x, y, values)` gives the sample of pixel
    /// (x, y), its position in the film (in `[x, x + 1) x [y, y + 1)`) and its radiance,
    /// and pushes its extra channels onto `values` (empty when called). Pixels in raster
    /// order of the window.
    pub(crate) fn take(&mut self, mut sample: impl FnMut(u32, u32, &mut Vec<f32>) -> (Vec2, Rgb)) {
        let m = self.margin as i64;
        let taps = (2 * m + 1) as usize;
        let k = self.channels;
        let mut values = Vec::with_capacity(k);
        let ww = self.window.width() as usize;
        for y in self.window.y0..self.window.y1 {
            for x in self.window.x0..self.window.x1 {
                let i = (y - self.window.y0) as usize * ww + (x - self.window.x0) as usize;
                values.clear();
                let (film, l) = sample(x, y, &mut values);
                debug_assert_eq!(values.len(), k);
                self.radiance[i] = l;
                self.finite[i] = l.is_finite() && values.iter().all(|v| v.is_finite());
                self.values[i * k..(i + 1) * k].copy_from_slice(&values);
                for t in 0..taps {
                    // The pixels `t - m` away: their centres.
                    let cx = (x as i64 + t as i64 - m) as f32 + 0.5;
                    let cy = (y as i64 + t as i64 - m) as f32 + 0.5;
                    self.wx[i * taps + t] = self.filter.eval_1d(film.x - cx, self.e_r);
                    self.wy[i * taps + t] = self.filter.eval_1d(film.y - cy, self.e_r);
                }
            }
        }
    }

    /// Gather the samples taken (index `index`) into the pixels of `tile` that are at
    /// that index (those that have taken `index` samples; the others are left alone).
    pub(crate) fn gather(&self, tile: &mut FilmTile, index: u32) -> IndexStats {
        let m = self.margin;
        let taps = (2 * m + 1) as usize;
        let k = self.channels;
        let w = &self.window;
        let ww = w.width() as usize;
        let rect = tile.rect;
        let tw = rect.width() as usize;
        let mut stats = IndexStats::default();
        for (j, acc) in tile.pixels.iter_mut().enumerate() {
            if acc.taken() != index {
                continue;
            }
            let (px, py) = (rect.x0 + (j % tw) as u32, rect.y0 + (j / tw) as u32);
            let sums = &mut tile.extra[j * k..(j + 1) * k];
            for qy in py.saturating_sub(m).max(w.y0)..(py + m + 1).min(w.y1) {
                // Pixel p is `py - qy` below q: tap `py - qy + m` of q's weights.
                let ty = (py + m - qy) as usize;
                for qx in px.saturating_sub(m).max(w.x0)..(px + m + 1).min(w.x1) {
                    let tx = (px + m - qx) as usize;
                    let i = (qy - w.y0) as usize * ww + (qx - w.x0) as usize;
                    if !self.finite[i] {
                        continue;
                    }
                    let weight = self.wx[i * taps + tx] * self.wy[i * taps + ty];
                    if weight > 0.0 {
                        acc.splat(self.radiance[i], weight);
                        for (s, &v) in sums.iter_mut().zip(&self.values[i * k..(i + 1) * k]) {
                            *s += weight as f64 * v as f64;
                        }
                    }
                }
            }
            let own = (py - w.y0) as usize * ww + (px - w.x0) as usize;
            acc.end_index(self.finite[own]);
            stats.samples += 1;
            stats.dropped += u64::from(!self.finite[own]);
        }
        stats
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::film::PixelAccumulator;
    use crate::rng::SampleStream;

    /// erf by its Taylor series (enough terms for |x| < 3 to 1e-12).
    fn erf(x: f64) -> f64 {
        let (mut term, mut sum) = (x, x);
        for n in 1..120 {
            term *= -x * x / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        sum * 2.0 / PI.sqrt()
    }

    /// The integral of the truncated Gaussian `exp(-x^2 / 2 sigma^2) - e_r` over
    /// `[-r, t]`, `t` within `[-r, r]`: closed form.
    fn integral(t: f64, r: f64, sigma: f64) -> f64 {
        let s = sigma * 2f64.sqrt();
        let e_r = (-(r * r) / (2.0 * sigma * sigma)).exp();
        sigma * (PI / 2.0).sqrt() * (erf(t / s) - erf(-r / s)) - e_r * (t + r)
    }

    #[test]
    fn a_step_edge_is_the_filtered_step() {
        // Radiance 1 left of x = 6.3 in the film and 0 right of it, on a 12 x 5 image.
        // Samples are uniform, one per pixel per index, so the expected weighted sums of a
        // pixel whose filter lies inside the image are integrals, and the y integrals
        // cancel: the value at the pixel centred at c is F(6.3 - c), F(t) the share of
        // the filter's integral left of t. Row 2 (its support [0.5, 4.5] inside the
        // image), columns 2 to 9 (supports inside [0, 12]).
        let (r, sigma, edge) = (2.0f64, 0.5f64, 6.3f64);
        let filter = Filter::Gaussian {
            radius: r as f32,
            sigma: sigma as f32,
        };
        let (w, h) = (12u32, 5u32);
        let rect = Region::full((w, h));
        let mut tile = FilmTile {
            rect,
            pixels: vec![PixelAccumulator::default(); rect.area() as usize],
            extra: Vec::new(),
        };
        let mut window = SplatWindow::new(filter, rect, (w, h), 0);
        let n = 16000u32;
        for index in 0..n {
            window.take(|x, y, _| {
                let film =
                    Vec2::new(x as f32, y as f32) + SampleStream::new(x, y, index, 99).next_2d();
                let l = if (film.x as f64) < edge { 1.0 } else { 0.0 };
                (film, Rgb::splat(l))
            });
            let s = window.gather(&mut tile, index);
            assert_eq!(
                s,
                IndexStats {
                    samples: 60,
                    dropped: 0
                }
            );
        }
        // Noise: the mean's variance is, to first order, E[Σ w² (L - m)²] / E[Σ w]² over
        // n indices, at most (∫g² / (∫g)²)² / n with |L - m| <= 1 (the x and y integrals
        // alike); ∫g² <= ∫exp(-x² / σ²) = σ √π. Five standard deviations, and 1 / n for
        // the ratio's bias.
        let total = integral(r, r, sigma);
        let ratio = sigma * PI.sqrt() / (total * total);
        let tolerance = 5.0 * ratio / (n as f64).sqrt() + 1.0 / n as f64;
        assert!(tolerance < 0.03, "{tolerance}");
        let mut seen_middle = false;
        for px in 2..=9u32 {
            let c = px as f64 + 0.5;
            let t = (edge - c).clamp(-r, r);
            let expected = integral(t, r, sigma) / total;
            let acc = &tile.pixels[(2 * w + px) as usize];
            assert_eq!(acc.taken(), n);
            let (m, _) = acc.finish_splat();
            assert!(
                (m.x as f64 - expected).abs() < tolerance,
                "pixel {px}: {} against {expected} (tolerance {tolerance})",
                m.x
            );
            seen_middle |= (0.2..0.8).contains(&expected);
        }
        assert!(seen_middle);
    }

    #[test]
    fn a_non_finite_sample_is_dropped_from_every_pixel_it_reaches() {
        // Every sample 1 but pixel (3, 3)'s, which is NaN at index 0: no pixel's value
        // changes, the pixel itself counts its sample taken and not finite.
        let filter = Filter::default();
        let rect = Region {
            x0: 2,
            y0: 2,
            x1: 5,
            y1: 5,
        };
        let mut tile = FilmTile {
            rect,
            pixels: vec![PixelAccumulator::default(); 9],
            extra: vec![0.0; 9],
        };
        let mut window = SplatWindow::new(filter, rect, (8, 8), 1);
        for index in 0..2 {
            window.take(|x, y, values| {
                let bad = (x, y, index) == (3, 3, 0);
                values.push(if bad { f32::NAN } else { 2.0 });
                (Vec2::new(x as f32 + 0.5, y as f32 + 0.25), Rgb::splat(1.0))
            });
            let s = window.gather(&mut tile, index);
            assert_eq!(s.dropped, u64::from(index == 0));
        }
        for (j, acc) in tile.pixels.iter().enumerate() {
            assert_eq!(acc.finish_splat().0, Rgb::splat(1.0));
            assert_eq!(tile.extra[j] / acc.sum_w, 2.0);
            assert_eq!((acc.taken, acc.n), (2, if j == 4 { 1 } else { 2 }));
        }
        // Only the pixels at the index gathered take its samples.
        let before = tile.pixels.clone();
        tile.pixels[0].taken = 1;
        let s = window.gather(&mut tile, 1);
        assert_eq!(s.samples, 1);
        assert_eq!(tile.pixels[0].taken, 2);
        assert_eq!(tile.pixels[1..], before[1..]);
    }
}
