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

/// The tile edge of a splatting film over `width` x `height` pixels on `threads` workers:
/// 128 (1.06 times the samples for a margin of 2, against 1.13 at 64) when the region
/// still makes at least eight such tiles per worker, so that the last tiles leave no
/// worker idle for long; else [`SPLAT_TILE_SIZE`]. Tiling never changes a pixel's value
/// (module doc), only how many margin samples are taken again.
pub fn splat_tile_size(width: u32, height: u32, threads: usize) -> u32 {
    const LARGE: u32 = 2 * SPLAT_TILE_SIZE;
    let tiles = u64::from(width.div_ceil(LARGE)) * u64::from(height.div_ceil(LARGE));
    if tiles >= 8 * threads.max(1) as u64 {
        LARGE
    } else {
        SPLAT_TILE_SIZE
    }
}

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
    /// The length of each plane below: the window's samples and [`LANES`] more, so that
    /// four pixels' windows can be read four samples at a time up to the last one.
    stride: usize,
    /// Three planes of `stride` (r, g and b), per sample of the window in raster order:
    /// its radiance in `f64`, or zero.
    radiance: Vec<f64>,
    /// Whether the sample and its extra channels are finite (the others count nowhere).
    finite: Vec<bool>,
    /// Per sample, its position in the film.
    film: Vec<Vec2>,
    /// `2 taps` planes of `stride`, tap-major: plane `j < taps` holds every sample's
    /// weight along x towards the pixel `margin - j` columns from its own (so that the
    /// gather into a pixel reads plane `dx` at the sample `dx` to the right of its
    /// window's corner, and four neighbouring pixels read four neighbouring samples),
    /// plane `taps + j` the same along y; zero for a sample that is not finite or lies
    /// outside the image.
    weights: Vec<f32>,
    /// Extra channels, `channels` per sample, in `f64` (zeros where not finite).
    values: Vec<f64>,
    channels: usize,
    /// AVX2 where the processor has it: the gather's sums four lanes at a time (the same
    /// IEEE products and sums as without it, so the same bits).
    #[cfg(target_arch = "x86_64")]
    v3: Option<pulp::x86::V3>,
}

/// The pixels the gather takes at a time, one per lane, and the samples the weights pass
/// weighs at a time.
const LANES: usize = 4;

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
        let stride = n + LANES;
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
            stride,
            radiance: vec![0.0; 3 * stride],
            finite: vec![false; n],
            film: vec![Vec2::ZERO; n],
            weights: vec![0.0; 2 * taps * stride],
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
        let (k, st) = (self.channels, self.stride);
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
            // The weights pass gives a sample that is not finite weight 0.
            let l = if finite { l.to_array() } else { [0.0; 3] };
            for (c, v) in l.into_iter().enumerate() {
                self.radiance[c * st + i] = v as f64;
            }
            if !finite {
                vs.fill(0.0);
                continue;
            }
            for (s, &v) in vs.iter_mut().zip(&values) {
                *s = v as f64;
            }
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.v3 {
            return simd.vectorize(|| self.weigh_any(simd));
        }
        self.weigh_any(Scalar);
    }

    /// The window's rows and columns inside the image (the others stay zero).
    fn inside_ranges(&self) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let (rw, rh) = (self.resolution.0 as i64, self.resolution.1 as i64);
        let rows = (-self.y0).max(0) as usize..((rh - self.y0).max(0) as usize).min(self.height);
        let cols = (-self.x0).max(0) as usize..((rw - self.x0).max(0) as usize).min(self.width);
        (rows, cols)
    }

    /// The window's positions inside the image, (row, column) in raster order.
    fn inside(&self) -> impl Iterator<Item = (usize, usize)> + use<> {
        let (rows, cols) = self.inside_ranges();
        rows.flat_map(move |row| cols.clone().map(move |col| (row, col)))
    }

    #[inline(always)]
    fn weigh_any<S: GaussLanes>(&mut self, simd: S) {
        // The common margins with a constant tap count, so their loops unroll.
        match self.taps {
            3 => self.weigh(simd, 3),
            5 => self.weigh(simd, 5),
            taps => self.weigh(simd, taps),
        }
    }

    /// The weights of the samples taken, along x and y of one tap for four samples of a
    /// row at a time (zero for those that are not finite).
    #[inline(always)]
    fn weigh<S: GaussLanes>(&mut self, simd: S, taps: usize) {
        let Some(gauss) = self.gauss else {
            return;
        };
        let (m, st) = (self.margin as f64, self.stride);
        let (rows, cols) = self.inside_ranges();
        for row in rows {
            for c in cols.clone().step_by(LANES) {
                let i = row * self.width + c;
                let live = (cols.end - c).min(LANES);
                // Offsets from the pixels each sample reaches, `m` right of its own down
                // to `m` left, then the same along y: to the pixel `m - j` away, centre
                // `x + m - j + 1/2`, the offset `film - (x + m + 1/2) + j`, exact in f64
                // (the f32 position has 24 bits, the offset a few above them).
                let (mut ox, mut oy) = ([0.0f64; LANES], [0.0f64; LANES]);
                let mut finite = [false; LANES];
                for p in 0..live {
                    let film = self.film[i + p];
                    ox[p] = film.x as f64 - ((self.x0 + (c + p) as i64) as f64 + m + 0.5);
                    oy[p] = film.y as f64 - ((self.y0 + row as i64) as f64 + m + 0.5);
                    finite[p] = self.finite[i + p];
                }
                let all = live == LANES && finite == [true; LANES];
                for j in 0..taps {
                    let at = |o: [f64; LANES]| o.map(|o| o + j as f64);
                    let (wx, wy) = simd.weights_pair(&gauss, at(ox), at(oy));
                    for (q, w) in [(j, wx), (taps + j, wy)] {
                        let dst = &mut self.weights[q * st + i..q * st + i + LANES];
                        if all {
                            dst.copy_from_slice(&w);
                        } else {
                            for p in 0..live {
                                dst[p] = if finite[p] { w[p] } else { 0.0 };
                            }
                        }
                    }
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

    /// The gather, four pixels of a row of the tile at a time, one per lane: each lane
    /// adds its pixel's samples in the order of the definition.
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
        let rows = tile.pixels.chunks_mut(tw.max(1)).enumerate();
        for (ty, row) in rows {
            for (g, accs) in row.chunks_mut(LANES).enumerate() {
                let tx = g * LANES;
                let at = |p: usize| accs.get(p).is_some_and(|a| a.taken() == index);
                let live: [bool; LANES] = std::array::from_fn(at);
                if live == [false; LANES] {
                    continue;
                }
                let mut sums = load_sums(simd, accs);
                self.gather_group(simd, &mut sums, ty * ww + tx, taps);
                for (p, acc) in accs.iter_mut().enumerate() {
                    if !live[p] {
                        continue;
                    }
                    store_sums(simd, &sums, p, acc);
                    if k > 0 {
                        let j = ty * tw + tx + p;
                        let sums = &mut tile.extra[j * k..(j + 1) * k];
                        self.gather_channels(sums, tx + p, ty, taps);
                    }
                    let own = self.finite[(ty + m) * ww + tx + p + m];
                    acc.end_index(own);
                    stats.samples += 1;
                    stats.dropped += u64::from(!own);
                }
            }
        }
        stats
    }

    /// The sums of four pixels whose windows start at window sample `corner` and the
    /// three after it: for each of the `taps` rows and columns of a window in turn, each
    /// lane's sample (four neighbouring samples of the window) with its weight.
    #[inline(always)]
    fn gather_group<S: Lanes>(&self, simd: S, sums: &mut [S::V; 11], corner: usize, taps: usize) {
        let (st, ww) = (self.stride, self.width);
        let len = taps + LANES - 1;
        for dy in 0..taps {
            let first = corner + dy * ww;
            let r = &self.radiance[first..first + len];
            let g = &self.radiance[st + first..st + first + len];
            let b = &self.radiance[2 * st + first..2 * st + first + len];
            let wy = &self.weights[(taps + dy) * st + first..(taps + dy) * st + first + len];
            for dx in 0..taps {
                let wx = &self.weights[dx * st + first + dx..dx * st + first + dx + LANES];
                let w = simd.weight(lanes(wx), lanes(&wy[dx..]));
                let v = [
                    simd.vector(lanes(&r[dx..])),
                    simd.vector(lanes(&g[dx..])),
                    simd.vector(lanes(&b[dx..])),
                ];
                simd.add(sums, w, v);
            }
        }
    }

    /// The extra channels' sums of the pixel whose window starts at (tx, ty): in the same
    /// order of samples as its radiance's.
    #[inline(always)]
    fn gather_channels(&self, sums: &mut [f64], tx: usize, ty: usize, taps: usize) {
        let (k, st) = (self.channels, self.stride);
        for dy in 0..taps {
            let first = (ty + dy) * self.width + tx;
            let values = &self.values[first * k..(first + taps) * k];
            for (dx, vs) in values.chunks_exact(k).enumerate() {
                let s = first + dx;
                let w = (self.weights[dx * st + s] * self.weights[(taps + dy) * st + s]) as f64;
                for (s, &v) in sums.iter_mut().zip(vs) {
                    *s += w * v;
                }
            }
        }
    }
}

/// The first four values of `s` (one load of all four: built value by value, the array
/// was four loads and stores, and the gather twice as long).
#[inline(always)]
fn lanes<T: Copy>(s: &[T]) -> [T; LANES] {
    *s.first_chunk::<LANES>().expect("four values")
}

/// Four pixels' sums as the gather keeps them, one pixel per lane: `Σw`, `Σw²`, then
/// `ΣwL`, `Σw²L` and `Σw²L²` of r, g and b. A sample of radiance `v` and weight `w` adds
/// `w`, `w²`, `w v`, `w² v` and `(w² v) v`: the products and sums [`PixelAccumulator`]'s
/// definition makes (its `w * 1` and `w² * 1` are `w` and `w²`, and 0 for the zero weight
/// of a sample that is not finite), lane by lane.
trait Lanes: Copy {
    type V: Copy;
    fn vector(self, a: [f64; LANES]) -> Self::V;
    fn to_array(self, v: Self::V) -> [f64; LANES];
    /// The product of two weights in `f32`, lane by lane, in `f64`.
    fn weight(self, wx: [f32; LANES], wy: [f32; LANES]) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    fn sum(self, a: Self::V, b: Self::V) -> Self::V;

    /// Add a sample of weight `w` and radiance `v` (r, g and b) to every lane's sums.
    #[inline(always)]
    fn add(self, sums: &mut [Self::V; 11], w: Self::V, v: [Self::V; 3]) {
        let w2 = self.mul(w, w);
        sums[0] = self.sum(sums[0], w);
        sums[1] = self.sum(sums[1], w2);
        for (c, v) in v.into_iter().enumerate() {
            let w2v = self.mul(w2, v);
            sums[2 + c] = self.sum(sums[2 + c], self.mul(w, v));
            sums[5 + c] = self.sum(sums[5 + c], w2v);
            sums[8 + c] = self.sum(sums[8 + c], self.mul(w2v, v));
        }
    }
}

/// The sums of the (up to four) pixels `accs` in lanes; zero in lanes past the last.
#[inline(always)]
fn load_sums<S: Lanes>(simd: S, accs: &[PixelAccumulator]) -> [S::V; 11] {
    let get = |f: fn(&PixelAccumulator) -> f64| {
        let a: [f64; LANES] = if accs.len() >= LANES {
            std::array::from_fn(|p| f(&accs[p]))
        } else {
            std::array::from_fn(|p| accs.get(p).map_or(0.0, f))
        };
        simd.vector(a)
    };
    [
        get(|a| a.sum_w),
        get(|a| a.sum_w2),
        get(|a| a.sum_wl[0]),
        get(|a| a.sum_wl[1]),
        get(|a| a.sum_wl[2]),
        get(|a| a.sum_w2l[0]),
        get(|a| a.sum_w2l[1]),
        get(|a| a.sum_w2l[2]),
        get(|a| a.sum_w2l2[0]),
        get(|a| a.sum_w2l2[1]),
        get(|a| a.sum_w2l2[2]),
    ]
}

/// Lane `p` of the sums into its pixel.
#[inline(always)]
fn store_sums<S: Lanes>(simd: S, sums: &[S::V; 11], p: usize, acc: &mut PixelAccumulator) {
    let s: [f64; 11] = std::array::from_fn(|q| simd.to_array(sums[q])[p]);
    acc.sum_w = s[0];
    acc.sum_w2 = s[1];
    acc.sum_wl = [s[2], s[3], s[4]];
    acc.sum_w2l = [s[5], s[6], s[7]];
    acc.sum_w2l2 = [s[8], s[9], s[10]];
}

/// [`Lanes`] in plain arrays (what the compiler makes of them at the build's level).
#[derive(Clone, Copy)]
struct Portable;

impl Lanes for Portable {
    type V = [f64; LANES];

    #[inline(always)]
    fn vector(self, a: [f64; LANES]) -> Self::V {
        a
    }

    #[inline(always)]
    fn to_array(self, v: Self::V) -> [f64; LANES] {
        v
    }

    #[inline(always)]
    fn weight(self, wx: [f32; LANES], wy: [f32; LANES]) -> Self::V {
        std::array::from_fn(|p| (wx[p] * wy[p]) as f64)
    }

    #[inline(always)]
    fn mul(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|p| a[p] * b[p])
    }

    #[inline(always)]
    fn sum(self, a: Self::V, b: Self::V) -> Self::V {
        std::array::from_fn(|p| a[p] + b[p])
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes for pulp::x86::V3 {
    type V = pulp::f64x4;

    #[inline(always)]
    fn vector(self, a: [f64; LANES]) -> Self::V {
        pulp::cast(a)
    }

    #[inline(always)]
    fn to_array(self, v: Self::V) -> [f64; LANES] {
        pulp::cast(v)
    }

    #[inline(always)]
    fn weight(self, wx: [f32; LANES], wy: [f32; LANES]) -> Self::V {
        self.convert_f32x4_to_f64x4(self.mul_f32x4(pulp::cast(wx), pulp::cast(wy)))
    }

    #[inline(always)]
    fn mul(self, a: Self::V, b: Self::V) -> Self::V {
        self.mul_f64x4(a, b)
    }

    #[inline(always)]
    fn sum(self, a: Self::V, b: Self::V) -> Self::V {
        self.add_f64x4(a, b)
    }
}

#[cfg(test)]
#[path = "splat_tests.rs"]
mod tests;
