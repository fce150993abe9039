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

use super::gauss::{GaussLanes, Gaussian1d, Scalar};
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
    /// One axis of the filter (a Gaussian: only they splat).
    gauss: Option<Gaussian1d>,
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
    /// Per sample, its position in the film.
    film: Vec<Vec2>,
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
        debug_assert!(filter.gaussian().is_some(), "only Gaussian films splat");
        SplatWindow {
            gauss: filter.gaussian(),
            margin: m,
            taps,
            x0: tile.x0 as i64 - m as i64,
            y0: tile.y0 as i64 - m as i64,
            width,
            height,
            resolution,
            radiance: vec![[0.0; 4]; n],
            finite: vec![false; n],
            film: vec![Vec2::ZERO; n],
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
        let taps = self.taps;
        let k = self.channels;
        let mut values = Vec::with_capacity(k);
        for (row, col) in self.inside() {
            let (x, y) = ((self.x0 + col as i64) as u32, (self.y0 + row as i64) as u32);
            let i = row * self.width + col;
            values.clear();
            let (film, l) = sample(x, y, &mut values);
            debug_assert_eq!(values.len(), k);
            let finite = l.is_finite() && values.iter().all(|v| v.is_finite());
            self.finite[i] = finite;
            self.film[i] = film;
            let vs = &mut self.values[i * k..(i + 1) * k];
            if !finite {
                self.radiance[i] = [0.0; 4];
                self.weights[i * 2 * taps..(i + 1) * 2 * taps].fill(0.0);
                vs.fill(0.0);
                continue;
            }
            self.radiance[i] = [1.0, l.x as f64, l.y as f64, l.z as f64];
            for (s, &v) in vs.iter_mut().zip(&values) {
                *s = v as f64;
            }
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.v3 {
            return simd.vectorize(|| self.weigh(simd));
        }
        self.weigh(Scalar);
    }

    /// The window's positions inside the image, (row, column) in raster order (the
    /// others stay zero).
    fn inside(&self) -> impl Iterator<Item = (usize, usize)> + use<> {
        let (rw, rh) = (self.resolution.0 as i64, self.resolution.1 as i64);
        let rows = (-self.y0).max(0) as usize..((rh - self.y0).max(0) as usize).min(self.height);
        let cols = (-self.x0).max(0) as usize..((rw - self.x0).max(0) as usize).min(self.width);
        rows.flat_map(move |row| cols.clone().map(move |col| (row, col)))
    }

    /// The weights of the finite samples taken, four at a time.
    #[inline(always)]
    fn weigh<S: GaussLanes>(&mut self, simd: S) {
        let Some(gauss) = self.gauss else {
            return;
        };
        let taps = self.taps;
        let m = self.margin as f64;
        // Offsets from the pixels each sample reaches, `m` right of its own down to `m`
        // left, then the same along y: to the pixel `m - j` away, centre `x + m - j +
        // 1/2`, the offset `film - (x + m + 1/2) + j`, exact in f64 (the f32 position
        // has 24 bits, the offset a few above them).
        let lanes = (2 * taps).next_multiple_of(4);
        let (mut d, mut w) = (vec![0.0f64; lanes], vec![0.0f32; lanes]);
        for (row, col) in self.inside() {
            let i = row * self.width + col;
            if !self.finite[i] {
                continue;
            }
            let film = self.film[i];
            let ox = film.x as f64 - ((self.x0 + col as i64) as f64 + m + 0.5);
            let oy = film.y as f64 - ((self.y0 + row as i64) as f64 + m + 0.5);
            let (dx, dy) = d.split_at_mut(taps);
            for (j, (dx, dy)) in dx.iter_mut().zip(&mut dy[..taps]).enumerate() {
                (*dx, *dy) = (ox + j as f64, oy + j as f64);
            }
            for (w, d) in w.chunks_exact_mut(4).zip(d.chunks_exact(4)) {
                w.copy_from_slice(&simd.weights(&gauss, [d[0], d[1], d[2], d[3]]));
            }
            self.weights[i * 2 * taps..(i + 1) * 2 * taps].copy_from_slice(&w[..2 * taps]);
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
#[path = "splat_tests.rs"]
mod tests;
