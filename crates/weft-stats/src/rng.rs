//! The seeded random number generator of the tests: weft-core's [`Pcg32`], so that
//! statistical tests and the renderer share one implementation.
//!
//! Seed it with [`Pcg32::new`] or [`Pcg32::with_stream`] (SplitMix64-expanded, so nearby
//! seeds give unrelated streams); the sequences are fixed, so seeded tests keep their
//! results.

pub use weft_core::Pcg32;
