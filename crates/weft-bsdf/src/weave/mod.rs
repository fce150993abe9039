//! The weave up close (weave spec, `docs/weave.md`): a weave pattern laid out on the
//! surface, a point model that shows the single thread under a shading point, and a
//! filter over the pixel footprint that turns into exactly the far-field F of
//! [`crate::Fabric`] once the footprint covers a repeat.
//!
//! `pattern` holds the weave matrix and the built-in patterns; `layout` the band widths,
//! regions and visible stretches; `curve` the tangent offset along a stretch; `face` the
//! point model of one face; `filter` the footprint filter; `cloth` the two-sided woven
//! cloth with its see-through gaps, as a renderer uses it. Everything is a pure function
//! of its inputs: the host passes (u, v), the four uv derivatives and the two
//! orientation signs.

mod cloth;
mod curve;
mod face;
mod filter;
mod layout;
mod pattern;
mod sample;

pub use cloth::{WovenCloth, WovenClothSampler};
pub use face::{PatternPoint, WovenFace};
pub use filter::{Footprint, FootprintBox};
pub use layout::{Layout, Region, Stretch, StretchKind, solve_widths};
pub use pattern::{MAX_REPEAT, SatinFace, TwillDirection, WeaveMatrix};
pub use sample::{MAX_NODES, WeaveSampler};

use crate::Rgb;

/// How shadow rays cross a see-through cloth (weave spec section 6.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShadowMode {
    /// The far field's gap fraction: noise-free.
    #[default]
    Averaged,
    /// The point model's gap at the crossing point.
    Resolved,
}

/// Colours per warp and weft thread, linear RGB (from a WIF draft, weave spec 2.4.5);
/// `None` for a thread without a colour.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ThreadColors {
    /// One entry per warp thread (N_1).
    pub warp: Vec<Option<Rgb>>,
    /// One entry per weft thread (N_2).
    pub weft: Vec<Option<Rgb>>,
}

/// A fabric's weave (the `[weave]` table of the fabric file, weave spec 8.1).
#[derive(Debug, Clone, PartialEq)]
pub struct WeaveParams {
    /// The front face's matrix W.
    pub matrix: WeaveMatrix,
    /// nu_1: warp threads per unit of v'.
    pub warp_density: f64,
    /// nu_2: weft threads per unit of u'.
    pub weft_density: f64,
    /// The across-thread highlight of weave spec 4.1.
    pub highlight: bool,
    /// sigma_h in degrees, 1..90.
    pub highlight_width: f32,
    /// K_max of weave spec 5.3, 1..8.
    pub footprint_nodes: u32,
    /// How shadow rays cross the gaps.
    pub shadows: ShadowMode,
    /// Thread colours, when the draft has them and the fabric uses them.
    pub colors: Option<ThreadColors>,
}

impl WeaveParams {
    /// A weave of `matrix` at the given densities, every other key at its default.
    pub fn new(matrix: WeaveMatrix, warp_density: f64, weft_density: f64) -> WeaveParams {
        WeaveParams {
            matrix,
            warp_density,
            weft_density,
            highlight: true,
            highlight_width: 20.0,
            footprint_nodes: 4,
            shadows: ShadowMode::Averaged,
            colors: None,
        }
    }

    /// Checks the ranges of weave spec 8.1, naming the key.
    pub fn validate(&self) -> Result<(), crate::FabricError> {
        use crate::FabricError;
        for (name, d) in [
            ("weave.warp_density", self.warp_density),
            ("weave.weft_density", self.weft_density),
        ] {
            if !(d > 0.0 && d.is_finite()) {
                return Err(FabricError::invalid(
                    name,
                    format!("expected a finite number > 0, got {d}"),
                ));
            }
        }
        if !(1.0..=90.0).contains(&self.highlight_width) {
            return Err(FabricError::invalid(
                "weave.highlight_width",
                format!(
                    "expected degrees from 1 to 90, got {}",
                    self.highlight_width
                ),
            ));
        }
        if !(1..=8).contains(&self.footprint_nodes) {
            return Err(FabricError::invalid(
                "weave.footprint_nodes",
                format!(
                    "expected an integer from 1 to 8, got {}",
                    self.footprint_nodes
                ),
            ));
        }
        if let Some(c) = &self.colors {
            if c.warp.len() != self.matrix.rows() || c.weft.len() != self.matrix.cols() {
                return Err(FabricError::invalid(
                    "weave.wif",
                    format!(
                        "thread colours for {} x {} threads on a {} x {} repeat",
                        c.warp.len(),
                        c.weft.len(),
                        self.matrix.rows(),
                        self.matrix.cols()
                    ),
                ));
            }
        }
        Ok(())
    }
}
