//! Chi-square goodness-of-fit tests of a sampler against its own density.
//!
//! The harness knows nothing about what is being sampled. It takes a sampling closure
//! and a pdf closure over a domain, draws [`ChiSquareTest::sample_count`] samples into a
//! histogram, integrates the pdf over each cell with a sub-cell [`Quadrature`] to get the
//! expected counts, pools cells with small expected counts, and compares the two with
//! Pearson's statistic. The p-value is tested against a Sidak-corrected significance
//! level, so a suite of many tests keeps an overall false-alarm rate of
//! [`ChiSquareTest::significance`].
//!
//! Two domains share all of this:
//! - [`ChiSquareTest::run_sphere`]: directions on the unit sphere with a density in
//!   solid angle, binned in (theta, phi);
//! - [`ChiSquareTest::run_square`]: points of the unit square with a density in area.
//!
//! # Failed samples
//!
//! A sampler may return `None` (a failed sample). Failures are counted and treated as a
//! category of their own: its expected count is `sample_count * (1 - I)`, where `I` is the
//! pdf's integral over the domain (clamped at zero), and it enters the statistic like a
//! cell. So a sampler that fails with probability `q` is consistent with a pdf that
//! integrates to `1 - q` (the density of the directions it does return, per call), and
//! inconsistent with a pdf that integrates to 1. Expected cell counts are always
//! `sample_count` (calls, not valid samples) times the cell integral; nothing is
//! renormalised, so a pdf off by a constant factor fails.
//!
//! Because of this, with a sampler that never fails the pdf integral must be 1 to
//! within about `1/sqrt(sample_count)` *including quadrature error*; if a sharp lobe is
//! integrated poorly, raise the quadrature order.
//!
//! # Immediate failures
//!
//! The test fails without a p-value if a sample lands in a cell where the pdf integrates
//! to zero, a sample is not finite or not in the domain (a direction not of unit length to
//! within 1e-3), the pdf returns a negative or non-finite value, or the pdf integrates to
//! more than `1 + integral_tolerance`.

mod quadrature;
mod sphere;
mod square;
mod statistic;

pub use quadrature::Quadrature;
pub use statistic::{ChiSquareResult, PooledStatistic, pooled_statistic, sidak_threshold};

/// Coordinates a sampler may return: arrays or tuples of `f32` or `f64`.
///
/// `[f32; 3]` covers `glam::Vec3::to_array()`.
pub trait Coords<const N: usize> {
    /// The coordinates in f64.
    fn to_coords(self) -> [f64; N];
}

impl<const N: usize> Coords<N> for [f64; N] {
    fn to_coords(self) -> [f64; N] {
        self
    }
}

impl<const N: usize> Coords<N> for [f32; N] {
    fn to_coords(self) -> [f64; N] {
        self.map(f64::from)
    }
}

impl Coords<2> for (f32, f32) {
    fn to_coords(self) -> [f64; 2] {
        [self.0.into(), self.1.into()]
    }
}

impl Coords<2> for (f64, f64) {
    fn to_coords(self) -> [f64; 2] {
        [self.0, self.1]
    }
}

impl Coords<3> for (f32, f32, f32) {
    fn to_coords(self) -> [f64; 3] {
        [self.0.into(), self.1.into(), self.2.into()]
    }
}

impl Coords<3> for (f64, f64, f64) {
    fn to_coords(self) -> [f64; 3] {
        [self.0, self.1, self.2]
    }
}

/// Configuration of a chi-square goodness-of-fit test.
///
/// Build one with struct update syntax and run it on a domain:
///
/// ```
/// use weft_stats::{ChiSquareTest, Pcg32};
/// let test = ChiSquareTest { sample_count: 100_000, resolution: (11, 21), ..Default::default() };
/// // Uniform sphere sampling against its pdf 1 / (4 pi)
/// let result = test.run_sphere(
///     |rng: &mut Pcg32| {
///         let z = 1.0 - 2.0 * rng.next_f64();
///         let r = (1.0 - z * z).max(0.0).sqrt();
///         let phi = 2.0 * std::f64::consts::PI * rng.next_f64();
///         Some([r * phi.cos(), r * phi.sin(), z])
///     },
///     |_dir: [f64; 3]| 1.0 / (4.0 * std::f64::consts::PI),
/// );
/// assert!(result.passed, "{result}");
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ChiSquareTest {
    /// Histogram resolution: (theta, phi) cells for the sphere, (u, v) cells for the
    /// square. For the sphere the theta resolution must be odd, so that the horizon
    /// theta = pi/2 lies inside a cell rather than on an edge (edges are at `k pi / n`,
    /// which equals `pi / 2` only for even `n`); default (31, 61).
    pub resolution: (usize, usize),
    /// Number of sampler calls; default 10^6.
    pub sample_count: u64,
    /// Per-cell quadrature for the expected counts; default `GaussLegendre(8)` (64 pdf
    /// evaluations per cell, about 125 000 for the default sphere resolution).
    pub quadrature: Quadrature,
    /// Family-wise significance level alpha; default 0.01.
    pub significance: f64,
    /// Number of tests in the family, for the Sidak correction: each test rejects if
    /// `p < 1 - (1 - alpha)^(1 / test_count)`; default 1.
    pub test_count: u32,
    /// Cells with an expected count below this are pooled; default 5.
    pub min_expected: f64,
    /// Seed of the [`Pcg32`](crate::Pcg32) handed to the sampler; default 0.
    pub seed: u64,
    /// How far above 1 the pdf's integral over the domain may be (quadrature error)
    /// before the test fails; default 1e-3.
    pub integral_tolerance: f64,
    /// How many of the worst cells the report lists; default 8.
    pub worst_cells: usize,
}

impl Default for ChiSquareTest {
    fn default() -> Self {
        Self {
            resolution: (31, 61),
            sample_count: 1_000_000,
            quadrature: Quadrature::default(),
            significance: 0.01,
            test_count: 1,
            min_expected: 5.0,
            seed: 0,
            integral_tolerance: 1e-3,
            worst_cells: 8,
        }
    }
}

impl ChiSquareTest {
    /// The settings shared by every domain, checked.
    fn settings(&self) -> statistic::Settings {
        assert!(
            self.resolution.0 >= 1 && self.resolution.1 >= 1,
            "ChiSquareTest: resolution must be at least 1 x 1"
        );
        assert!(
            self.significance > 0.0 && self.significance < 1.0,
            "ChiSquareTest: significance must be in (0, 1)"
        );
        assert!(
            self.test_count >= 1,
            "ChiSquareTest: test_count must be at least 1"
        );
        statistic::Settings {
            significance: self.significance,
            test_count: self.test_count,
            min_expected: self.min_expected,
            integral_tolerance: self.integral_tolerance,
            worst_cells: self.worst_cells,
        }
    }
}

/// Records the first problem found, keeping later ones out of the report.
fn note(slot: &mut Option<String>, what: impl FnOnce() -> String) {
    if slot.is_none() {
        *slot = Some(what());
    }
}
