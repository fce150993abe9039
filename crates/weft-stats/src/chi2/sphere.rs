//! The chi-square test over directions on the unit sphere.

use std::f64::consts::{PI, TAU};

use super::statistic::{ChiSquareResult, Tally, finish};
use super::{ChiSquareTest, Coords, note};
use crate::Pcg32;

impl ChiSquareTest {
    /// Tests a direction sampler against its density in solid angle.
    ///
    /// - `sample` is called `sample_count` times in sequence with the same [`Pcg32`]
    ///   (seeded with `seed`) and returns a unit direction, or `None` for a failed sample.
    ///   A sampler that wants the sample index can count calls itself; one that brings
    ///   its own generator (or a low-discrepancy sequence) can ignore the argument.
    /// - `pdf` returns the density in solid angle (1/sr) of a unit direction.
    ///
    /// Directions are binned by theta in `[0, pi]` (from +z, `resolution.0` cells) and
    /// phi = atan2(y, x) in `[0, 2 pi)` (`resolution.1` cells); [`ChiSquareResult::observed`]
    /// is row-major with theta rows. Each cell's expected count integrates the pdf in
    /// (cos theta, phi), where the solid angle measure is flat, with the tensor-product
    /// quadrature rule; the cell containing the horizon is integrated as two halves,
    /// above and below z = 0, so that a pdf that jumps there is integrated accurately.
    ///
    /// # Panics
    /// If the theta resolution is even, or the configuration is otherwise invalid.
    pub fn run_sphere<S, D, P>(&self, mut sample: S, mut pdf: P) -> ChiSquareResult
    where
        S: FnMut(&mut Pcg32) -> Option<D>,
        D: Coords<3>,
        P: FnMut([f64; 3]) -> f64,
    {
        let settings = self.settings();
        let (n_theta, n_phi) = self.resolution;
        assert!(
            n_theta % 2 == 1,
            "ChiSquareTest::run_sphere: the theta resolution must be odd (got {n_theta}) so \
             that no cell edge lies on the horizon"
        );
        let mut failure = None;

        // Sample and bin
        let mut observed = vec![0u64; n_theta * n_phi];
        let mut valid = 0u64;
        let mut rng = Pcg32::new(self.seed);
        let theta_scale = n_theta as f64 / PI;
        let phi_scale = n_phi as f64 / TAU;
        for index in 0..self.sample_count {
            let Some(d) = sample(&mut rng) else { continue };
            let [x, y, z] = d.to_coords();
            let len2 = x * x + y * y + z * z;
            if !len2.is_finite() || (len2 - 1.0).abs() > 2e-3 {
                note(&mut failure, || {
                    format!("sample {index} is not a unit direction: ({x}, {y}, {z})")
                });
                continue;
            }
            let inv_len = 1.0 / len2.sqrt();
            let theta = (z * inv_len).clamp(-1.0, 1.0).acos();
            let mut phi = y.atan2(x);
            if phi < 0.0 {
                phi += TAU;
            }
            let row = ((theta * theta_scale) as usize).min(n_theta - 1);
            let col = ((phi * phi_scale) as usize).min(n_phi - 1);
            observed[row * n_phi + col] += 1;
            valid += 1;
        }

        // Quadrature nodes per theta row in z = cos theta (weights include the length),
        // splitting the horizon row at z = 0
        let rule = self.quadrature.unit_rule();
        let theta_edge = |i: usize| i as f64 * PI / n_theta as f64;
        let z_nodes: Vec<Vec<(f64, f64)>> = (0..n_theta)
            .map(|row| {
                let (z_hi, z_lo) = (theta_edge(row).cos(), theta_edge(row + 1).cos());
                let pieces: Vec<(f64, f64)> = if z_lo < 0.0 && z_hi > 0.0 {
                    vec![(z_lo, 0.0), (0.0, z_hi)]
                } else {
                    vec![(z_lo, z_hi)]
                };
                pieces
                    .into_iter()
                    .flat_map(|(a, b)| {
                        rule.iter()
                            .map(move |&(t, w)| (a + (b - a) * t, (b - a) * w))
                    })
                    .collect()
            })
            .collect();
        let dphi = TAU / n_phi as f64;
        let phi_nodes: Vec<Vec<(f64, f64, f64)>> = (0..n_phi)
            .map(|col| {
                rule.iter()
                    .map(|&(t, w)| {
                        let phi = (col as f64 + t) * dphi;
                        (phi.cos(), phi.sin(), w * dphi)
                    })
                    .collect()
            })
            .collect();

        // Expected counts
        let n = self.sample_count as f64;
        let mut expected = vec![0.0; n_theta * n_phi];
        let mut integral = 0.0;
        for (row, zs) in z_nodes.iter().enumerate() {
            for (col, phis) in phi_nodes.iter().enumerate() {
                let mut cell = 0.0;
                for &(z, wz) in zs {
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    for &(c, s, wp) in phis {
                        let dir = [r * c, r * s, z];
                        let p = pdf(dir);
                        if !(p >= 0.0 && p.is_finite()) {
                            note(&mut failure, || {
                                format!("pdf({}, {}, {}) = {p}", dir[0], dir[1], dir[2])
                            });
                            continue;
                        }
                        cell += wz * wp * p;
                    }
                }
                integral += cell;
                expected[row * n_phi + col] = n * cell;
            }
        }

        let describe = |i: usize| {
            let (row, col) = (i / n_phi, i % n_phi);
            let deg = 180.0 / PI;
            format!(
                "theta [{:6.2}, {:6.2}] phi [{:6.2}, {:6.2}] deg",
                theta_edge(row) * deg,
                theta_edge(row + 1) * deg,
                col as f64 * dphi * deg,
                (col + 1) as f64 * dphi * deg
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
