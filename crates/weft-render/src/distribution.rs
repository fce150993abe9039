//! Piecewise-constant 1D distributions for importance sampling (lights, env map cells).

/// A piecewise-constant distribution over [0, 1) with `n` equal cells.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    /// Cell weights (non-negative).
    pub func: Vec<f32>,
    /// Cumulative distribution, `n + 1` entries from 0 to 1.
    pub cdf: Vec<f32>,
    /// Integral of `func` over [0, 1).
    pub integral: f32,
}

impl Distribution1D {
    /// Build from non-negative weights (non-finite or negative weights count as 0). All-zero
    /// weights give a uniform distribution with integral 0.
    pub fn new(weights: &[f32]) -> Distribution1D {
        let n = weights.len().max(1);
        let func: Vec<f32> = if weights.is_empty() {
            vec![0.0]
        } else {
            weights
                .iter()
                .map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 })
                .collect()
        };
        let mut cdf = vec![0.0f64; n + 1];
        for i in 0..n {
            cdf[i + 1] = cdf[i] + func[i] as f64 / n as f64;
        }
        let integral = cdf[n];
        let cdf: Vec<f32> = if integral > 0.0 {
            cdf.iter().map(|&c| (c / integral) as f32).collect()
        } else {
            (0..=n).map(|i| i as f32 / n as f32).collect()
        };
        Distribution1D {
            func,
            cdf,
            integral: integral as f32,
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// Whether there are no cells (never true: an empty input gets one zero cell).
    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// Probability of picking cell `i` when sampled discretely.
    #[inline]
    pub fn discrete_pdf(&self, i: usize) -> f32 {
        self.cdf[i + 1] - self.cdf[i]
    }

    /// Pick a cell; returns (index, probability, u remapped to [0, 1) within the cell).
    #[inline]
    pub fn sample_discrete(&self, u: f32) -> (usize, f32, f32) {
        let i = self.find(u);
        let p = self.discrete_pdf(i);
        let rem = if p > 0.0 {
            ((u - self.cdf[i]) / p).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.0
        };
        (i, p, rem)
    }

    /// Sample a continuous x in [0, 1); returns (x, density at x, cell index).
    #[inline]
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        let i = self.find(u);
        let n = self.func.len() as f32;
        let mut du = u - self.cdf[i];
        let w = self.cdf[i + 1] - self.cdf[i];
        if w > 0.0 {
            du /= w;
        }
        let pdf = if self.integral > 0.0 {
            self.func[i] / self.integral
        } else {
            1.0
        };
        let x = ((i as f32 + du.clamp(0.0, 1.0)) / n).min(1.0 - f32::EPSILON / 2.0);
        (x, pdf, i)
    }

    /// Density of the continuous distribution at x in [0, 1).
    #[inline]
    pub fn pdf(&self, x: f32) -> f32 {
        let n = self.func.len();
        let i = ((x * n as f32) as usize).min(n - 1);
        if self.integral > 0.0 {
            self.func[i] / self.integral
        } else {
            1.0
        }
    }

    /// The last cell whose cdf start is <= u, skipping zero-probability cells.
    #[inline]
    fn find(&self, u: f32) -> usize {
        let n = self.func.len();
        // partition_point: first index with cdf[i] > u; we want the cell before it.
        let i = self.cdf.partition_point(|&c| c <= u);
        i.saturating_sub(1).min(n - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_follows_weights() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0]);
        assert!((d.discrete_pdf(0) - 0.25).abs() < 1e-6);
        assert_eq!(d.discrete_pdf(1), 0.0);
        assert_eq!(d.sample_discrete(0.1).0, 0);
        assert_eq!(d.sample_discrete(0.25).0, 2);
        assert_eq!(d.sample_discrete(0.999).0, 2);
    }

    #[test]
    fn zero_weights_are_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!(d.integral, 0.0);
        assert!((d.discrete_pdf(1) - 0.5).abs() < 1e-6);
        let e = Distribution1D::new(&[]);
        assert_eq!(e.len(), 1);
    }
}
