//! Fitting the microcylinder cloth model (weft's spec, `docs/model.md`) to
//! BSDF measurements: how a user gets a new fabric from a gonioreflectometer.
//!
//! - [`Dataset`]: measurement CSV files (`theta_i,phi_i,theta_o,phi_o,r,g,b[,weight]`,
//!   degrees, f in 1/sr or the projected F), read as a bounded stream of lines (regular
//!   files and pipes only, at most [`MAX_FILE_BYTES`], lines of at most
//!   [`MAX_LINE_BYTES`]) with every problem named by file, line and field.
//! - [`ParamSpace`]: the free parameters of both thread sets as a vector with bounds
//!   (names such as `warp.gamma_s`, `weft.albedo.g`; groups such as `warp.albedo`).
//! - [`fit()`]: bounded Levenberg-Marquardt ([`lm`]) with deterministic restarts, and a
//!   [`FitReport`] with residuals, uncertainties from the Jacobian and strong correlations.
//! - [`synthesize`]: a gonioreflectometer pattern evaluated on a fabric, with noise.
//! - [`plot_fit`]: measured against fitted values as a PNG.
//!
//! The guide is `docs/fitting.md`.
//!
//! ```
//! use weft_fit::{FitOptions, ParamSpace, Quantity, fit, gonio_pattern, space, synthesize};
//!
//! let truth = weft_bsdf::preset("linen-plain")?;
//! let data = synthesize(&truth, &gonio_pattern(15.0)?, Quantity::Conventional, 0.0, 1)?;
//! let mut start = truth.clone();
//! start.threads[0].gamma_s = 9.0;
//! let free = space::parse_list("warp.gamma_s")?;
//! let space = ParamSpace::new(start, free)?;
//! let report = fit(&data, &space, &FitOptions { starts: 1, ..FitOptions::default() })?;
//! assert!((report.value("warp.gamma_s").unwrap() - 12.0).abs() < 1e-3);
//! # Ok::<(), weft_fit::FitError>(())
//! ```

mod csv;
mod data;
mod error;
mod fit;
pub mod lm;
mod model;
mod plot;
mod quote;
pub mod space;
mod synth;

pub use csv::{MAX_FILE_BYTES, MAX_LINE_BYTES};
pub use data::{COLUMNS, Dataset, MAX_VALUE, Measurement, Quantity, direction};
pub use error::FitError;
pub use fit::{
    CORRELATION_THRESHOLD, FitOptions, FitReport, FittedParam, MAX_ITERATIONS, MAX_STARTS, fit,
};
pub use model::{HUBER_DELTA, Loss, RELATIVE_STEP, Values, evaluate, freeze_nodes, node_counts};
pub use plot::plot_fit;
pub use space::{AtBound, Kind, Param, ParamSpace};
pub use synth::{
    MAX_NOISE, MAX_STEP, MAX_THETA, MIN_STEP, gonio_pattern, standard_normal, synthesize,
};
