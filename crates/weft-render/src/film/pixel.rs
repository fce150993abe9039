//! The running sums of one pixel's samples.

use crate::Rgb;

/// Per-pixel accumulator for one pixel's samples (f64, so long renders stay exact).
///
/// Samples are added in a fixed order (their index, and for a splatting film the raster
/// order of the pixels they belong to within each index), so a pixel's value depends only
/// on how many samples it has taken, never on how they were split into passes, sessions,
/// threads or tiles.
///
/// The sums are of the samples that count in the pixel, each with its filter weight `w`:
/// a pixel's own samples with `w = 1` in a film of one pixel per sample (a box filter),
/// every sample its filter reaches in a splatting film. `Σw`, `ΣwL`, `Σw²L` and `Σw²L²`,
/// and `Σw²` in a splatting film only (a box film's is `n`: it stays 0 there, so its
/// checkpoints keep their old format).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelAccumulator {
    pub(crate) sum_w: f64,
    pub(crate) sum_wl: [f64; 3],
    /// `Σ w² L` (with `w = 1`, `Σ L`).
    pub(crate) sum_w2l: [f64; 3],
    /// `Σ w² L²` (with `w = 1`, `Σ L²`).
    pub(crate) sum_w2l2: [f64; 3],
    /// `Σ w²`, in a splatting film; 0 in a film of one pixel per sample.
    pub(crate) sum_w2: f64,
    /// Finite samples of its own added (a splatting film: of the samples placed in this
    /// pixel, those that were finite; the samples of neighbours that reach it are not
    /// counted here).
    pub(crate) n: u32,
    /// Sample indices taken, including samples dropped for a non-finite value: the index
    /// of the next one. It is the pixel's sample count (spp) in either film.
    pub(crate) taken: u32,
}

impl PixelAccumulator {
    /// Add one of its own samples of radiance `l` (a film of one pixel per sample, where
    /// every sample's weight is 1, so that `Σw²L` and `Σw²L²` are `ΣL` and `ΣL²`).
    #[inline]
    pub fn add(&mut self, l: Rgb) {
        self.sum_w += 1.0;
        self.n += 1;
        self.taken += 1;
        for (c, v) in l.to_array().into_iter().enumerate() {
            let v = v as f64;
            self.sum_wl[c] += v;
            self.sum_w2l[c] += v;
            self.sum_w2l2[c] += v * v;
        }
    }

    /// Add a finite sample of radiance `l` that reaches this pixel with filter weight `w`
    /// (a splatting film; any pixel's sample, this pixel's own or a neighbour's). Does
    /// not count it: [`PixelAccumulator::end_index`] does, once per index.
    ///
    /// The definition of the sums: the gather (`splat.rs`) forms the same products and
    /// sums four lanes at a time, and its tests hold it to this, bit for bit.
    #[cfg(test)]
    pub(crate) fn splat(&mut self, l: Rgb, w: f32) {
        let w = w as f64;
        let w2 = w * w;
        self.sum_w += w;
        self.sum_w2 += w2;
        for (c, v) in l.to_array().into_iter().enumerate() {
            let v = v as f64;
            self.sum_wl[c] += w * v;
            self.sum_w2l[c] += w2 * v;
            self.sum_w2l2[c] += w2 * v * v;
        }
    }

    /// End a sample index of a splatting film, after [`PixelAccumulator::splat`] of
    /// every sample of that index that reaches the pixel; `own_finite` says whether the
    /// pixel's own sample of the index was finite.
    #[inline]
    pub(crate) fn end_index(&mut self, own_finite: bool) {
        self.taken += 1;
        self.n += u32::from(own_finite);
    }

    /// Count a sample that was taken but dropped (its value was not finite).
    #[inline]
    pub fn drop_sample(&mut self) {
        self.taken += 1;
    }

    /// Samples taken so far (the index of the next one).
    #[inline]
    pub fn taken(&self) -> u32 {
        self.taken
    }

    /// Weighted mean and the variance of the mean (estimated from unweighted moments): a
    /// film of one pixel per sample.
    pub fn finish(&self) -> (Rgb, Rgb) {
        let mut mean = [0.0f32; 3];
        let mut var = [0.0f32; 3];
        if self.n == 0 {
            return (Rgb::ZERO, Rgb::ZERO);
        }
        let n = self.n as f64;
        for c in 0..3 {
            mean[c] = if self.sum_w > 0.0 {
                (self.sum_wl[c] / self.sum_w) as f32
            } else {
                0.0
            };
            if self.n > 1 {
                let m = self.sum_w2l[c] / n;
                let v = ((self.sum_w2l2[c] / n - m * m) * n / (n - 1.0)).max(0.0);
                var[c] = (v / n) as f32;
            }
        }
        (Rgb::from(mean), Rgb::from(var))
    }

    /// Weighted mean `m = ΣwL / Σw` and the variance of that mean, for a splatting film.
    ///
    /// The mean is a ratio of sums over independent samples; to first order (the delta
    /// method) its variance is `Σ w² (L - m)² / (Σw)²`, which with `Σw²L²`, `Σw²L` and
    /// `Σw²` is `(Σw²L² - 2m Σw²L + m² Σw²) / (Σw)²`. Times `k / (k - 1)` for the `k =
    /// (Σw)² / Σw²` samples it is worth (Kish's effective sample size), which is Bessel's
    /// correction `n / (n - 1)` when the weights are equal; 0 when `k <= 1`, as for one
    /// sample. It is the variance of each pixel alone: neighbouring pixels share samples,
    /// so their errors are correlated.
    pub fn finish_splat(&self) -> (Rgb, Rgb) {
        if self.sum_w <= 0.0 {
            return (Rgb::ZERO, Rgb::ZERO);
        }
        let w = self.sum_w;
        let k = w * w / self.sum_w2;
        let mut mean = [0.0f32; 3];
        let mut var = [0.0f32; 3];
        for c in 0..3 {
            let m = self.sum_wl[c] / w;
            mean[c] = m as f32;
            if k > 1.0 {
                let s = self.sum_w2l2[c] - 2.0 * m * self.sum_w2l[c] + m * m * self.sum_w2;
                var[c] = (s.max(0.0) / (w * w) * k / (k - 1.0)) as f32;
            }
        }
        (Rgb::from(mean), Rgb::from(var))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accumulator_mean_and_variance() {
        let mut a = PixelAccumulator::default();
        for v in [1.0, 2.0, 3.0, 4.0] {
            a.add(Rgb::splat(v));
        }
        let (m, v) = a.finish();
        assert!((m.x - 2.5).abs() < 1e-6);
        // Sample variance 5/3, variance of the mean 5/12.
        assert!((v.x - 5.0 / 12.0).abs() < 1e-6);
    }

    #[test]
    fn splatted_mean_and_variance() {
        // Equal weights: the plain mean and variance of the mean, whatever the weight.
        let mut a = PixelAccumulator::default();
        for v in [1.0, 2.0, 3.0, 4.0] {
            a.splat(Rgb::splat(v), 0.25);
        }
        a.end_index(true);
        let (m, v) = a.finish_splat();
        assert!((m.x - 2.5).abs() < 1e-6);
        assert!((v.x - 5.0 / 12.0).abs() < 1e-6, "{}", v.x);
        assert_eq!((a.taken, a.n), (1, 1));
        // Weights 1 and 3 on values 0 and 4: mean 3; Σw²(L - m)² = 9 + 9 = 18 over
        // (Σw)² = 16; k = 16 / 10 = 1.6, so times 1.6 / 0.6: 18 / 16 * 8 / 3 = 3.
        let mut b = PixelAccumulator::default();
        b.splat(Rgb::splat(0.0), 1.0);
        b.splat(Rgb::splat(4.0), 3.0);
        let (m, v) = b.finish_splat();
        assert!((m.x - 3.0).abs() < 1e-6);
        assert!((v.x - 3.0).abs() < 1e-5, "{}", v.x);
        // One sample: its value, no variance; none: 0.
        let mut c = PixelAccumulator::default();
        c.splat(Rgb::splat(7.0), 0.5);
        assert_eq!(c.finish_splat(), (Rgb::splat(7.0), Rgb::ZERO));
        assert_eq!(
            PixelAccumulator::default().finish_splat(),
            (Rgb::ZERO, Rgb::ZERO)
        );
    }
}
