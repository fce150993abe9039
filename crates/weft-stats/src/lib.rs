//! Statistical test helpers for weft: chi-square goodness-of-fit tests of samplers
//! against their densities, z-tests of estimates, a running mean/variance accumulator
//! and a small seeded random number generator. Depends on nothing of weft but the
//! small weft-core (whose PCG32 it re-exports), so any crate can use it in its tests.
//!
//! - [`ChiSquareTest`]: goodness of fit of a sampler against its pdf, over directions
//!   on the sphere ([`ChiSquareTest::run_sphere`]) or points of the unit square
//!   ([`ChiSquareTest::run_square`]); see [`chi2`] for what it does with failed samples.
//! - [`RunningStats`]: Welford mean and variance; [`compare_estimates`] and
//!   [`compare_to_known`]: z-tests returning a printable [`ZTest`].
//! - [`Pcg32`]: a seeded deterministic generator, so tests need no `rand`.
//! - [`special`]: the regularised incomplete gamma function and the chi-square cdf.
//!
//! Statistical tests built on these should be seeded, state their significance level,
//! and print what they compared when they fail; every result here `Display`s that.
//!
//! # Example
//!
//! A chi-square test of cosine-weighted hemisphere sampling against its pdf
//! `cos(theta) / pi`, as a sampling test of a BSDF would run it:
//!
//! ```
//! use weft_stats::{ChiSquareTest, Pcg32};
//! use std::f64::consts::PI;
//!
//! let test = ChiSquareTest {
//!     resolution: (15, 31),
//!     sample_count: 200_000,
//!     test_count: 5, // five such tests in the suite: Sidak-corrected
//!     ..Default::default()
//! };
//! let result = test.run_sphere(
//!     |rng: &mut Pcg32| {
//!         let (u1, u2) = (rng.next_f64(), rng.next_f64());
//!         let r = u1.sqrt();
//!         let phi = 2.0 * PI * u2;
//!         Some([r * phi.cos(), r * phi.sin(), (1.0 - u1).sqrt()])
//!     },
//!     |d: [f64; 3]| if d[2] > 0.0 { d[2] / PI } else { 0.0 },
//! );
//! assert!(result.passed, "{result}");
//!
//! // A z-test of a Monte Carlo mean against its closed form (the mean of u^2 is 1/3)
//! let mut rng = Pcg32::new(1);
//! let stats: weft_stats::RunningStats = (0..10_000).map(|_| rng.next_f64().powi(2)).collect();
//! let z = stats.compare_to_known(1.0 / 3.0, 4.0);
//! assert!(z.agrees, "{z}");
//! ```

pub mod chi2;
mod moments;
mod rng;
pub mod special;
mod ztest;

pub use chi2::{ChiSquareResult, ChiSquareTest, Coords, Quadrature};
pub use moments::RunningStats;
pub use rng::Pcg32;
pub use ztest::{ZTest, compare_estimates, compare_to_known};
