//! A running mean and variance accumulator.

/// Running mean and variance of a stream of values, by Welford's algorithm in f64
/// (numerically stable: no sum of squares that cancels).
///
/// ```
/// use weft_stats::RunningStats;
/// let stats: RunningStats = [1.0, 2.0, 3.0, 4.0].into_iter().collect();
/// assert_eq!(stats.mean(), 2.5);
/// assert!((stats.variance() - 5.0 / 3.0).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunningStats {
    /// Number of values pushed.
    count: u64,
    /// Mean of the values pushed (0 if none).
    mean: f64,
    /// Sum of squared deviations from the current mean.
    m2: f64,
}

impl RunningStats {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one value.
    #[inline]
    pub fn push(&mut self, x: f64) {
        self.count += 1;
        let delta = x - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (x - self.mean);
    }

    /// Combines with the statistics of another, disjoint set of values (Chan et al.'s
    /// parallel update), as if all had been pushed into one accumulator.
    pub fn merge(&mut self, other: &RunningStats) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *other;
            return;
        }
        let n = (self.count + other.count) as f64;
        let (na, nb) = (self.count as f64, other.count as f64);
        let delta = other.mean - self.mean;
        self.mean += delta * nb / n;
        self.m2 += other.m2 + delta * delta * na * nb / n;
        self.count += other.count;
    }

    /// Number of values pushed.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Mean of the values (0 if there are none).
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Unbiased sample variance (divides by `count - 1`); 0 for fewer than two values.
    pub fn variance(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            self.m2 / (self.count - 1) as f64
        }
    }

    /// Population variance (divides by `count`); 0 if there are no values.
    pub fn population_variance(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.m2 / self.count as f64
        }
    }

    /// Sample standard deviation, `sqrt(variance())`.
    pub fn std_dev(&self) -> f64 {
        self.variance().sqrt()
    }

    /// Standard error of the mean, `sqrt(variance() / count)`; 0 for fewer than two values.
    pub fn std_error(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            (self.variance() / self.count as f64).sqrt()
        }
    }
}

impl Extend<f64> for RunningStats {
    fn extend<I: IntoIterator<Item = f64>>(&mut self, iter: I) {
        for x in iter {
            self.push(x);
        }
    }
}

impl FromIterator<f64> for RunningStats {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        let mut s = Self::new();
        s.extend(iter);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_single() {
        let mut s = RunningStats::new();
        assert_eq!(
            (s.count(), s.mean(), s.variance(), s.std_error()),
            (0, 0.0, 0.0, 0.0)
        );
        s.push(3.0);
        assert_eq!((s.count(), s.mean(), s.variance()), (1, 3.0, 0.0));
    }

    #[test]
    fn stable_with_large_offset() {
        // A naive sum of squares loses everything here; Welford keeps it
        let s: RunningStats = (0..1000).map(|i| 1e9 + f64::from(i % 2)).collect();
        assert!((s.mean() - (1e9 + 0.5)).abs() < 1e-6);
        assert!((s.population_variance() - 0.25).abs() < 1e-9);
    }

    #[test]
    fn merge_equals_sequential() {
        let xs: Vec<f64> = (0..101)
            .map(|i| (f64::from(i) * 0.37).sin() * 5.0 + 2.0)
            .collect();
        let all: RunningStats = xs.iter().copied().collect();
        let mut a: RunningStats = xs[..40].iter().copied().collect();
        let b: RunningStats = xs[40..].iter().copied().collect();
        a.merge(&b);
        a.merge(&RunningStats::new());
        assert_eq!(a.count(), all.count());
        assert!((a.mean() - all.mean()).abs() < 1e-13);
        assert!((a.variance() - all.variance()).abs() < 1e-12);
        let mut e = RunningStats::new();
        e.merge(&all);
        assert_eq!(e, all);
    }
}
