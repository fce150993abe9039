//! The chi-square test over points of the unit square.

use super::statistic::{ChiSquareResult, Tally, finish};
use super::{ChiSquareTest, Coords, note};
use crate::Pcg32;

impl ChiSquareTest {
    /// Tests a sampler of points in the unit square `[0, 1]^2` against its density in
    /// area (with respect to du dv), e.g. an environment map's importance sampling in
    /// image coordinates.
    ///
    /// - `sample` is called `sample_count` times in sequence with the same [`Pcg32`]
    ///   (seeded with `seed`, which the sampler may ignore) and returns a point `(u, v)`,
    ///   or `None` for a failed sample.
    ///   Points outside `[0, 1]^2` are an immediate failure; `u = 1` or `v = 1` falls in
    ///   the last cell.
    /// - `pdf` returns the density at `(u, v)`.
    ///
    /// The histogram has `resolution.0` cells in u and `resolution.1` in v (any sizes;
    /// oddness is not required here); [`ChiSquareResult::observed`] is row-major with v
    /// rows: cell `(i_u, i_v)` is at `i_v * resolution.0 + i_u`. For a piecewise-constant
    /// density (an image), choose a resolution that divides the image's, so that no
    /// pixel edge falls inside a cell and the quadrature is exact.
    ///
    /// # Panics
    /// If the configuration is invalid.
    pub fn run_square<S, D, P>(&self, mut sample: S, mut pdf: P) -> ChiSquareResult
    where
        S: FnMut(&mut Pcg32) -> Option<D>,
        D: Coords<2>,
        P: FnMut([f64; 2]) -> f64,
    {
        let settings = self.settings();
        let (n_u, n_v) = self.resolution;
        let mut failure = None;

        // Sample and bin
        let mut observed = vec![0u64; n_u * n_v];
        let mut valid = 0u64;
        let mut rng = Pcg32::new(self.seed);
        for index in 0..self.sample_count {
            let Some(p) = sample(&mut rng) else { continue };
            let [u, v] = p.to_coords();
            if !((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)) {
                note(&mut failure, || {
                    format!("sample {index} is outside the unit square: ({u}, {v})")
                });
                continue;
            }
            let i_u = ((u * n_u as f64) as usize).min(n_u - 1);
            let i_v = ((v * n_v as f64) as usize).min(n_v - 1);
            observed[i_v * n_u + i_u] += 1;
            valid += 1;
        }

        // Expected counts by tensor-product quadrature per cell
        let rule = self.quadrature.unit_rule();
        let (du, dv) = (1.0 / n_u as f64, 1.0 / n_v as f64);
        let n = self.sample_count as f64;
        let mut expected = vec![0.0; n_u * n_v];
        let mut integral = 0.0;
        for i_v in 0..n_v {
            for i_u in 0..n_u {
                let mut cell = 0.0;
                for &(tv, wv) in &rule {
                    let v = (i_v as f64 + tv) * dv;
                    for &(tu, wu) in &rule {
                        let u = (i_u as f64 + tu) * du;
                        let p = pdf([u, v]);
                        if !(p >= 0.0 && p.is_finite()) {
                            note(&mut failure, || format!("pdf({u}, {v}) = {p}"));
                            continue;
                        }
                        cell += wu * wv * p;
                    }
                }
                cell *= du * dv;
                integral += cell;
                expected[i_v * n_u + i_u] = n * cell;
            }
        }

        let describe = |i: usize| {
            let (i_u, i_v) = (i % n_u, i / n_u);
            format!(
                "u [{:.4}, {:.4}] v [{:.4}, {:.4}]",
                i_u as f64 * du,
                (i_u + 1) as f64 * du,
                i_v as f64 * dv,
                (i_v + 1) as f64 * dv
            )
        };
        finish(
            &settings,
            Tally {
                observed,
                expected,
                pdf_integral: integral,
                sample_count: self.sample_count,
                valid_samples: valid,
                failure,
                describe: &describe,
            },
        )
    }
}
