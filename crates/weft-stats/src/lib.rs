//! Statistical test helpers for weft: chi-square goodness-of-fit tests of samplers
//! against their densities, z-tests of estimates, a running mean/variance accumulator
//! and a small seeded random number generator. Depends on nothing (not even on the
//! rest of weft), so any crate can use it in its tests.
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
