//! A thread set's tangent curve as a function of the curve parameter s (weave spec
//! section 3.4), and the erf the across kernel's normalisation needs.

use crate::params::{Quadrature, ThreadParams};

/// One segment of non-zero length: `[s0, s1)` of s, offsets `a0` to `a1` in degrees.
#[derive(Debug, Clone, Copy)]
struct Segment {
    s0: f64,
    s1: f64,
    a0: f64,
    a1: f64,
}

/// The tangent offset `a(s)` of one thread set, in degrees.
#[derive(Debug, Clone)]
pub(crate) struct OffsetCurve {
    quadrature: Quadrature,
    /// The control points, degrees.
    points: Vec<f64>,
    segments: Vec<Segment>,
    /// `Delta_j`: last minus first control point.
    pub delta: f64,
}

impl OffsetCurve {
    pub fn new(set: &ThreadParams, quadrature: Quadrature) -> OffsetCurve {
        let points: Vec<f64> = set.offsets.iter().map(|&a| f64::from(a)).collect();
        let lengths: Vec<f64> = match &set.lengths {
            Some(l) => l.iter().map(|&l| f64::from(l)).collect(),
            None => vec![1.0; points.len().saturating_sub(1)],
        };
        let total: f64 = lengths.iter().sum();
        let mut segments = Vec::new();
        let mut s = 0.0;
        for (k, &length) in lengths.iter().enumerate() {
            if length == 0.0 {
                continue;
            }
            let share = length / total;
            segments.push(Segment {
                s0: s,
                s1: s + share,
                a0: points[k],
                a1: points[k + 1],
            });
            s += share;
        }
        let delta = points[points.len() - 1] - points[0];
        OffsetCurve {
            quadrature,
            points,
            segments,
            delta,
        }
    }

    /// `a(s)` in degrees for s in [0, 1].
    pub fn offset(&self, s: f64) -> f64 {
        let k = self.points.len();
        if self.quadrature == Quadrature::ControlPoints || k == 1 {
            let index = ((k as f64 * s).floor().max(0.0) as usize).min(k - 1);
            return self.points[index];
        }
        if s >= 1.0 {
            return self.points[k - 1];
        }
        // Segments are few (at most a handful): a linear scan.
        let seg = self
            .segments
            .iter()
            .find(|g| s < g.s1)
            .unwrap_or(&self.segments[self.segments.len() - 1]);
        let t = ((s - seg.s0) / (seg.s1 - seg.s0)).clamp(0.0, 1.0);
        seg.a0 + (seg.a1 - seg.a0) * t
    }

    /// The s of every far-field quadrature node, with its weight, in the order
    /// `curve::nodes` builds them (for the matched quadrature of weave spec 4.4).
    pub fn node_positions(
        &self,
        tangent_samples: Option<u32>,
        set: &ThreadParams,
    ) -> Vec<(f64, f64)> {
        let k = self.points.len();
        if self.quadrature == Quadrature::ControlPoints || k == 1 {
            return (0..k)
                .map(|i| ((i as f64 + 0.5) / k as f64, 1.0 / k as f64))
                .collect();
        }
        let mut out = Vec::new();
        for g in &self.segments {
            let share = g.s1 - g.s0;
            if g.a0 == g.a1 {
                out.push((0.5 * (g.s0 + g.s1), share));
                continue;
            }
            let n = tangent_samples.unwrap_or_else(|| {
                crate::curve::default_node_count(
                    g.a1 - g.a0,
                    f64::from(set.gamma_s),
                    f64::from(set.gamma_v),
                )
            });
            for i in 0..n {
                let t = (f64::from(i) + 0.5) / f64::from(n);
                out.push((g.s0 + share * t, share / f64::from(n)));
            }
        }
        out
    }
}

/// The error function in f64, absolute error below 1e-9 (series below 3.5, the
/// asymptotic expansion of erfc above).
pub(crate) fn erf64(x: f64) -> f64 {
    let a = x.abs();
    let value = if a < 3.5 {
        // erf(a) = 2/sqrt(pi) exp(-a^2) sum 2^n a^(2n+1) / (1 3 5 ... (2n+1)): positive terms.
        let mut term = a;
        let mut sum = a;
        let a2 = a * a;
        let mut n = 0.0;
        while term > 1e-17 * sum {
            n += 1.0;
            term *= 2.0 * a2 / (2.0 * n + 1.0);
            sum += term;
        }
        std::f64::consts::FRAC_2_SQRT_PI * (-a2).exp() * sum
    } else {
        let inv = 1.0 / (2.0 * a * a);
        let series = 1.0 - inv + 3.0 * inv * inv - 15.0 * inv * inv * inv;
        1.0 - (-a * a).exp() / (a * std::f64::consts::PI.sqrt()) * series
    };
    value.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_values() {
        // Values from tables (Abramowitz and Stegun, Table 7.1).
        for (x, want) in [
            (0.0, 0.0),
            (0.5, 0.520_499_877_8),
            (1.0, 0.842_700_792_9),
            (2.0, 0.995_322_265_0),
            (3.0, 0.999_977_909_5),
            (3.6, 0.999_999_644_1),
            (-1.0, -0.842_700_792_9),
        ] {
            assert!((erf64(x) - want).abs() < 1e-9, "{x}: {}", erf64(x));
        }
    }
}
