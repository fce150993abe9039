//! The running sums of one pixel's samples.

use crate::Rgb;

/// Per-pixel accumulator for one pixel's samples (f64, so long renders stay exact).
///
/// Samples are added in the order of their index, so a pixel's value depends only on how
/// many samples it has taken, never on how they were split into passes or sessions.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelAccumulator {
    pub(crate) sum_w: f64,
    pub(crate) sum_wl: [f64; 3],
    pub(crate) sum_l: [f64; 3],
    pub(crate) sum_l2: [f64; 3],
    /// Finite samples added.
    pub(crate) n: u32,
    /// Samples taken, including those dropped for a non-finite value: the index of the
    /// next sample.
    pub(crate) taken: u32,
}

impl PixelAccumulator {
    /// Add one sample of radiance `l` with filter weight `w`.
    #[inline]
    pub fn add(&mut self, l: Rgb, w: f32) {
        self.sum_w += w as f64;
        self.n += 1;
        self.taken += 1;
        for (c, v) in l.to_array().into_iter().enumerate() {
            let v = v as f64;
            self.sum_wl[c] += w as f64 * v;
            self.sum_l[c] += v;
            self.sum_l2[c] += v * v;
        }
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

    /// Weighted mean and the variance of the mean (estimated from unweighted moments).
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
                let m = self.sum_l[c] / n;
                let v = ((self.sum_l2[c] / n - m * m) * n / (n - 1.0)).max(0.0);
                var[c] = (v / n) as f32;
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
            a.add(Rgb::splat(v), 1.0);
        }
        let (m, v) = a.finish();
        assert!((m.x - 2.5).abs() < 1e-6);
        // Sample variance 5/3, variance of the mean 5/12.
        assert!((v.x - 5.0 / 12.0).abs() < 1e-6);
    }
}
