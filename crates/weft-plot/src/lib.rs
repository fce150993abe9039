//! Plots of the microcylinder cloth BSDF of `weft-bsdf`, as PNG or SVG.
//!
//! Six kinds of plot, each a struct that computes its data (so tests and documents can
//! check the numbers behind a picture) and implements [`Plot`] to draw it:
//!
//! - [`Inplane`]: the projected BSDF F (or the conventional f) against the outgoing polar
//!   angle in the plane of incidence, one panel per incidence azimuth and RGB channel.
//! - [`Lobe`]: F over a whole hemisphere, for a fixed incident direction (over `wo`, the
//!   default: how the highlight looks from every viewpoint) or a fixed outgoing direction
//!   (over `wi`: its integral is the directional albedo), in an equal-area or polar
//!   projection with a colour bar, optionally beside or minus a second fabric.
//! - [`AlbedoPlot`]: the directional albedo against the outgoing polar angle.
//! - [`CurvePlot`]: each thread set's tangent curve with its quadrature nodes marked.
//! - [`TermsPlot`] and [`FresnelPlot`]: the terms F is made of, and its Fresnel factors
//!   (the figures of `docs/model.md`).
//!
//! And [`render_tiles`] / [`sheet_png`]: the gallery, each fabric rendered by `weft-render`
//! on the same draped cloth under the same lights, as a labelled contact sheet.
//!
//! Text is drawn with DejaVu Sans shipped in the `dejavu` crate, so nothing but the Rust
//! toolchain is needed: no system fonts.
//!
//! ```
//! use weft_bsdf::Fabric;
//! use weft_plot::{CurvePlot, Format, Size, render};
//!
//! let linen = Fabric::preset("linen-plain")?;
//! let plot = CurvePlot::new(&linen, "linen-plain");
//! let png = render(&plot, Format::Png, Size::new(320, 200)?)?;
//! assert_eq!(&png[1..4], b"PNG");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod albedo;
mod canvas;
mod colormap;
mod curve;
mod error;
mod gallery;
mod inplane;
mod lobe;
mod terms;

pub use albedo::{AlbedoCurve, AlbedoPlot};
pub use canvas::{Format, Plot, Size, render, save};
pub use colormap::{diverging, sequential};
pub use curve::{CurvePlot, curve_pieces, node_positions};
pub use error::PlotError;
pub use gallery::{GallerySettings, render_tile, render_tiles, sheet_linear, sheet_png};
pub use inplane::{Inplane, InplaneCurve, inplane_directions};
pub use lobe::{
    Channel, Fixed, Lobe, LobeImage, Projection, Scale, direction_from_angles, parse_direction,
};
pub use terms::{FresnelPlot, TERM_NAMES, TermsPlot, exit_transmittance, terms};
