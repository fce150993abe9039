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

use super::{FilmTile, Filter, PixelAccumulator, Region};
use crate::Rgb;

/// The least tile edge a render with a splatting film should use: its tiles take the
/// samples of a margin around them too, `(T + 2m)^2 / T^2` as many as their own for tiles
/// of `T` and a margin of `m` (1.13 for 64 and 2, against 1.56 for 16).
pub const SPLAT_TILE_SIZE: u32 = 64;

/// The samples of one index over a tile's window (the tile and a margin of `margin`
/// pixels around it), with the filter's weights towards each pixel they can reach.
///
/// The window is not clipped to the image: a position outside it holds a sample of weight
/// 0 and radiance 0, and so does a sample that is not finite. Adding such a sample adds
/// `+0` or `-0` to every sum, which leaves it as it was (a sum starts at `+0` and is never
/// `-0`, and `x + ±0 = x` for every other `x`), so a pixel's sums are exactly those of
/// the finite samples that reach it, and the gather needs no test per neighbour.
pub(crate) struct SplatWindow {
    filter: Filter,
    /// The Gaussian's value at its radius.
    e_r: f32,
    margin: u32,
    /// `2 margin + 1`: the pixels a sample can reach along one axis.
    taps: usize,
    /// The window's first pixel (the tile's minus the margin; may lie outside the image).
    x0: i64,
    y0: i64,
    /// The window's size: the tile's plus twice the margin.
    width: usize,
    height: usize,
    resolution: (u32, u32),
    /// Per sample of the window, row-major: `[1, r, g, b]` in `f64`, or zeros.
    radiance: Vec<[f64; 4]>,
    /// Whether the sample and its extra channels are finite (the others count nowhere).
    finite: Vec<bool>,
    /// Per sample, `2 taps` weights: along x towards the pixels from `margin` right of
    /// its own to `margin` left (so that the gather into a pixel reads weight `dx` of the
    /// sample `dx` to the right of its window's corner), then the same along y.
    weights: Vec<f32>,
    /// Extra channels, `channels` per sample, in `f64` (zeros where not finite).
    values: Vec<f64>,
    channels: usize,
    /// AVX2 where the processor has it: the gather's sums four lanes at a time (the same
    /// IEEE products and sums as without it, so the same bits).
    #[cfg(target_arch = "x86_64")]
    v3: Option<pulp::x86::V3>,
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
        let width = (tile.width() + 2 * m) as usize;
        let height = (tile.height() + 2 * m) as usize;
        let n = width * height;
        let taps = (2 * m + 1) as usize;
        SplatWindow {
            filter,
            e_r: filter.gaussian_floor(),
            margin: m,
            taps,
            x0: tile.x0 as i64 - m as i64,
            y0: tile.y0 as i64 - m as i64,
            width,
            height,
            resolution,
            radiance: vec![[0.0; 4]; n],
            finite: vec![false; n],
            weights: vec![0.0; n * 2 * taps],
            values: vec![0.0; n * channels],
            channels,
            #[cfg(target_arch = "x86_64")]
            v3: pulp::x86::V3::try_new(),
        }
    }

    /// Take the samples of one index: `sample(x, y, values)` gives the sample of pixel
    /// (x, y), its position in the film (in `[x, x + 1) x [y, y + 1)`) and its radiance,
    /// and pushes its extra channels onto `values` (empty when called). Pixels of the
    /// window inside the image, in raster order.
    pub(crate) fn take(&mut self, mut sample: impl FnMut(u32, u32, &mut Vec<f32>) -> (Vec2, Rgb)) {
        let m = self.margin as i64;
        let taps = self.taps;
        let k = self.channels;
        let mut values = Vec::with_capacity(k);
        let (rw, rh) = (self.resolution.0 as i64, self.resolution.1 as i64);
        // Rows and columns of the window inside the image (the others stay zero).
        let rows = (-self.y0).max(0) as usize..((rh - self.y0).max(0) as usize).min(self.height);
        let cols = (-self.x0).max(0) as usize..((rw - self.x0).max(0) as usize).min(self.width);
        for row in rows {
            let y = (self.y0 + row as i64) as u32;
            for col in cols.clone() {
                let x = (self.x0 + col as i64) as u32;
                let i = row * self.width + col;
                values.clear();
                let (film, l) = sample(x, y, &mut values);
                debug_assert_eq!(values.len(), k);
                let finite = l.is_finite() && values.iter().all(|v| v.is_finite());
                self.finite[i] = finite;
                let ws = &mut self.weights[i * 2 * taps..(i + 1) * 2 * taps];
                let vs = &mut self.values[i * k..(i + 1) * k];
                if !finite {
                    self.radiance[i] = [0.0; 4];
                    ws.fill(0.0);
                    vs.fill(0.0);
                    continue;
                }
                self.radiance[i] = [1.0, l.x as f64, l.y as f64, l.z as f64];
                for (s, &v) in vs.iter_mut().zip(&values) {
                    *s = v as f64;
                }
                let (wx, wy) = ws.split_at_mut(taps);
                for t in 0..taps {
                    // The pixels `t - m` away: their centres.
                    let cx = (x as i64 + t as i64 - m) as f32 + 0.5;
                    let cy = (y as i64 + t as i64 - m) as f32 + 0.5;
                    wx[taps - 1 - t] = self.filter.eval_1d(film.x - cx, self.e_r);
                    wy[taps - 1 - t] = self.filter.eval_1d(film.y - cy, self.e_r);
                }
            }
        }
    }

    /// Gather the samples taken (index `index`) into the pixels of `tile` that are at
    /// that index (those that have taken `index` samples; the others are left alone).
    pub(crate) fn gather(&self, tile: &mut FilmTile, index: u32) -> IndexStats {
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.v3 {
            return simd.vectorize(|| self.gather_any(simd, tile, index));
        }
        self.gather_any(Portable, tile, index)
    }

    #[inline(always)]
    fn gather_any<S: Lanes>(&self, simd: S, tile: &mut FilmTile, index: u32) -> IndexStats {
        // The common margins with a constant tap count, so their loops unroll.
        match self.taps {
            3 => self.gather_taps(simd, tile, index, 3),
            5 => self.gather_taps(simd, tile, index, 5),
            taps => self.gather_taps(simd, tile, index, taps),
        }
    }

    #[inline(always)]
    fn gather_taps<S: Lanes>(
        &self,
        simd: S,
        tile: &mut FilmTile,
        index: u32,
        taps: usize,
    ) -> IndexStats {
        let k = self.channels;
        let (m, ww) = (self.margin as usize, self.width);
        let tw = tile.rect.width() as usize;
        let mut stats = IndexStats::default();
        let rows = tile.pixels.chunks_exact_mut(tw.max(1)).enumerate();
        for (ty, row) in rows {
            // The window's rows that reach this row of the tile.
            let radiance = &self.radiance[ty * ww..(ty + taps) * ww];
            let weights = &self.weights[ty * ww * 2 * taps..(ty + taps) * ww * 2 * taps];
            for (tx, acc) in row.iter_mut().enumerate() {
                if acc.taken() != index {
                    continue;
                }
                // The pixel's window: `taps` rows and columns from (tx, ty) of the window's.
                let mut sums = simd.load(acc);
                for dy in 0..taps {
                    let first = dy * ww + tx;
                    let radiance = &radiance[first..first + taps];
                    let weights = &weights[first * 2 * taps..(first + taps) * 2 * taps];
                    for (dx, (v, ws)) in radiance
                        .iter()
                        .zip(weights.chunks_exact(2 * taps))
                        .enumerate()
                    {
                        simd.add(&mut sums, (ws[dx] * ws[taps + dy]) as f64, v);
                    }
                }
                simd.store(sums, acc);
                if k > 0 {
                    let j = ty * tw + tx;
                    self.gather_channels(&mut tile.extra[j * k..(j + 1) * k], tx, ty, taps);
                }
                let own = self.finite[(ty + m) * ww + tx + m];
                acc.end_index(own);
                stats.samples += 1;
                stats.dropped += u64::from(!own);
            }
        }
        stats
    }

    /// The extra channels' sums of the pixel whose window starts at (tx, ty): in the same
    /// order of samples as its radiance's.
    #[inline(always)]
    fn gather_channels(&self, sums: &mut [f64], tx: usize, ty: usize, taps: usize) {
        let k = self.channels;
        for dy in 0..taps {
            let first = (ty + dy) * self.width + tx;
            let weights = &self.weights[first * 2 * taps..(first + taps) * 2 * taps];
            let values = &self.values[first * k..(first + taps) * k];
            for (dx, (vs, ws)) in values
                .chunks_exact(k)
                .zip(weights.chunks_exact(2 * taps))
                .enumerate()
            {
                let w = (ws[dx] * ws[taps + dy]) as f64;
                for (s, &v) in sums.iter_mut().zip(vs) {
                    *s += w * v;
                }
            }
        }
    }
}

/// A pixel's sums as the gather keeps them, four lanes at a time: `[Σw, ΣwL]`,
/// `[Σw², Σw²L]` and `[-, Σw²L²]`, so that a sample `v = [1, r, g, b]` of weight `w`
/// adds `w v`, `w² v` and `(w² v) v`: the products and sums [`PixelAccumulator`]'s
/// definition makes, lane by lane.
trait Lanes: Copy {
    type Sums;
    fn load(self, acc: &PixelAccumulator) -> Self::Sums;
    fn add(self, sums: &mut Self::Sums, w: f64, v: &[f64; 4]);
    fn store(self, sums: Self::Sums, acc: &mut PixelAccumulator);
}

/// [`Lanes`] in plain arrays (what the compiler makes of them at the build's level).
#[derive(Clone, Copy)]
struct Portable;

impl Lanes for Portable {
    type Sums = [[f64; 4]; 3];

    #[inline(always)]
    fn load(self, acc: &PixelAccumulator) -> Self::Sums {
        sums_of(acc)
    }

    #[inline(always)]
    fn add(self, [a, b, c]: &mut Self::Sums, w: f64, v: &[f64; 4]) {
        let w2 = w * w;
        for l in 0..4 {
            let w2v = w2 * v[l];
            a[l] += w * v[l];
            b[l] += w2v;
            c[l] += w2v * v[l];
        }
    }

    #[inline(always)]
    fn store(self, sums: Self::Sums, acc: &mut PixelAccumulator) {
        set_sums(acc, sums)
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes for pulp::x86::V3 {
    type Sums = [pulp::f64x4; 3];

    #[inline(always)]
    fn load(self, acc: &PixelAccumulator) -> Self::Sums {
        sums_of(acc).map(pulp::cast)
    }

    #[inline(always)]
    fn add(self, [a, b, c]: &mut Self::Sums, w: f64, v: &[f64; 4]) {
        let v: pulp::f64x4 = pulp::cast(*v);
        let w2v = self.mul_f64x4(self.splat_f64x4(w * w), v);
        *a = self.add_f64x4(*a, self.mul_f64x4(self.splat_f64x4(w), v));
        *b = self.add_f64x4(*b, w2v);
        *c = self.add_f64x4(*c, self.mul_f64x4(w2v, v));
    }

    #[inline(always)]
    fn store(self, sums: Self::Sums, acc: &mut PixelAccumulator) {
        set_sums(acc, sums.map(pulp::cast))
    }
}

/// A pixel's sums in the lanes of [`Lanes`].
#[inline(always)]
fn sums_of(acc: &PixelAccumulator) -> [[f64; 4]; 3] {
    let ([l0, l1, l2], [m0, m1, m2], [s0, s1, s2]) = (acc.sum_wl, acc.sum_w2l, acc.sum_w2l2);
    [
        [acc.sum_w, l0, l1, l2],
        [acc.sum_w2, m0, m1, m2],
        [0.0, s0, s1, s2],
    ]
}

#[inline(always)]
fn set_sums(acc: &mut PixelAccumulator, [a, b, c]: [[f64; 4]; 3]) {
    acc.sum_w = a[0];
    acc.sum_wl = [a[1], a[2], a[3]];
    acc.sum_w2 = b[0];
    acc.sum_w2l = [b[1], b[2], b[3]];
    acc.sum_w2l2 = [c[1], c[2], c[3]];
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

    /// A tile's gather, sample by sample as the splatting film defines it: for each pixel
    /// at the index, the finite samples of the image within `margin` of it in raster
    /// order, each with the weight `w(dx) w(dy)` when that is positive.
    fn reference_gather(
        filter: Filter,
        tile: &mut FilmTile,
        index: u32,
        resolution: (u32, u32),
        samples: &[(Vec2, Rgb, Vec<f32>)],
    ) {
        let m = filter.margin();
        let e_r = filter.gaussian_floor();
        let k = tile.extra.len() / tile.pixels.len();
        let tw = tile.rect.width();
        for (j, acc) in tile.pixels.iter_mut().enumerate() {
            if acc.taken != index {
                continue;
            }
            let (px, py) = (tile.rect.x0 + j as u32 % tw, tile.rect.y0 + j as u32 / tw);
            let (cx, cy) = (px as f32 + 0.5, py as f32 + 0.5);
            for qy in py.saturating_sub(m)..(py + m + 1).min(resolution.1) {
                for qx in px.saturating_sub(m)..(px + m + 1).min(resolution.0) {
                    let (film, l, values) = &samples[(qy * resolution.0 + qx) as usize];
                    if !l.is_finite() || !values.iter().all(|v| v.is_finite()) {
                        continue;
                    }
                    let w = filter.eval_1d(film.x - cx, e_r) * filter.eval_1d(film.y - cy, e_r);
                    if w > 0.0 {
                        acc.splat(*l, w);
                        for (s, &v) in tile.extra[j * k..(j + 1) * k].iter_mut().zip(values) {
                            *s += w as f64 * v as f64;
                        }
                    }
                }
            }
            let (_, l, values) = &samples[(py * resolution.0 + px) as usize];
            acc.end_index(l.is_finite() && values.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn the_gather_makes_the_sums_of_the_definition_bit_for_bit() {
        // Radiance of both signs (sums that cross 0), some samples NaN or infinite,
        // extra channels or none, tiles at corners, edges and inside, margins 1 to 3, and
        // pixels at different indices: the gather's sums are the bits of the definition.
        let resolution = (11u32, 9u32);
        let tiles = [
            Region {
                x0: 0,
                y0: 0,
                x1: 4,
                y1: 3,
            },
            Region {
                x0: 4,
                y0: 3,
                x1: 9,
                y1: 7,
            },
            Region {
                x0: 8,
                y0: 6,
                x1: 11,
                y1: 9,
            },
            Region {
                x0: 0,
                y0: 0,
                x1: 11,
                y1: 9,
            },
        ];
        let filters = [
            Filter::default(),
            Filter::Gaussian {
                radius: 2.0,
                sigma: 0.5,
            },
            Filter::Gaussian {
                radius: 2.6,
                sigma: 0.9,
            },
            Filter::Gaussian {
                radius: 0.4,
                sigma: 0.3,
            },
        ];
        for (f, filter) in filters.into_iter().enumerate() {
            for (t, rect) in tiles.into_iter().enumerate() {
                for channels in [0usize, 2] {
                    let n = rect.area() as usize;
                    let fresh = FilmTile {
                        rect,
                        pixels: vec![PixelAccumulator::default(); n],
                        extra: vec![0.0; n * channels],
                    };
                    let (mut tile, mut expected) = (fresh.clone(), fresh.clone());
                    // The same through the portable lanes (the other is AVX2 where the
                    // processor has it).
                    let mut portable = fresh;
                    let mut window = SplatWindow::new(filter, rect, resolution, channels);
                    for index in 0..6u32 {
                        let mut samples = Vec::new();
                        for y in 0..resolution.1 {
                            for x in 0..resolution.0 {
                                let mut s = SampleStream::new(x, y, index, 7 + f as u64);
                                let film = Vec2::new(x as f32, y as f32) + s.next_2d();
                                let u = s.next_2d();
                                let mut l = Rgb::new(u.x - 0.5, 3.0 * u.y, u.x * u.y - 0.2);
                                if (x + 2 * y + index) % 17 == 3 {
                                    l.y = f32::NAN;
                                }
                                if (x + y + index) % 23 == 5 {
                                    l.x = f32::INFINITY;
                                }
                                let mut values = vec![u.y - 0.7, u.x * 5.0][..channels].to_vec();
                                if channels > 0 && (x * y + index) % 19 == 4 {
                                    values[1] = f32::NAN;
                                }
                                samples.push((film, l, values));
                            }
                        }
                        window.take(|x, y, values| {
                            let (film, l, v) = &samples[(y * resolution.0 + x) as usize];
                            values.extend_from_slice(v);
                            (*film, *l)
                        });
                        // A pixel set back to index 1 at index 2 catches up first.
                        if index == 2 {
                            tile.pixels[0].taken = 1;
                            expected.pixels[0].taken = 1;
                            portable.pixels[0].taken = 1;
                        }
                        if index == 2 {
                            window.gather(&mut tile, 1);
                            window.gather_any(Portable, &mut portable, 1);
                            reference_gather(filter, &mut expected, 1, resolution, &samples);
                        }
                        window.gather(&mut tile, index);
                        window.gather_any(Portable, &mut portable, index);
                        reference_gather(filter, &mut expected, index, resolution, &samples);
                        assert_eq!(tile.pixels, expected.pixels, "filter {f}, tile {t}");
                        let bits = |e: &[f64]| e.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        assert_eq!(
                            bits(&tile.extra),
                            bits(&expected.extra),
                            "filter {f}, tile {t}"
                        );
                        assert_eq!(portable.pixels, tile.pixels);
                        assert_eq!(bits(&portable.extra), bits(&tile.extra));
                    }
                    // Bits, not just values (PartialEq on f64 takes -0 for +0).
                    for (a, b) in tile.pixels.iter().zip(&expected.pixels) {
                        assert_eq!(a.sum_w.to_bits(), b.sum_w.to_bits());
                        for c in 0..3 {
                            assert_eq!(a.sum_wl[c].to_bits(), b.sum_wl[c].to_bits());
                            assert_eq!(a.sum_w2l[c].to_bits(), b.sum_w2l[c].to_bits());
                            assert_eq!(a.sum_w2l2[c].to_bits(), b.sum_w2l2[c].to_bits());
                        }
                        assert_eq!(a.sum_w2.to_bits(), b.sum_w2.to_bits());
                    }
                    assert!(tile.pixels.iter().all(|p| p.taken == 6));
                    assert!(tile.pixels.iter().any(|p| p.sum_w > 0.0));
                }
            }
        }
    }
}
