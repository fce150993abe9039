//! `weft bsdf`: inspect and evaluate the microcylinder cloth BSDF.
//!
//! Every subcommand that needs a fabric takes [`FabricArgs`] (`--fabric KEY|FILE.toml`
//! with the `--tangent-samples`, `--quadrature` and `--fresnel` overrides) and builds it
//! with [`FabricArgs::build`]. A subcommand lives in a module of its own here (`eval`,
//! `albedo`, `sample`, `pdf`) and is added with one variant in [`BsdfCommand`] and one
//! arm in [`run`]:
//!
//! ```text
//!     /// Draw directions from the sampler.
//!     Sample(sample::SampleArgs),
//!     ...
//!     BsdfCommand::Sample(args) => sample::run(&args),
//! ```

mod albedo;
mod columns;
mod direction;
mod eval;
mod fabric;
mod line_limit;
mod material;
mod model;
mod number;
mod pdf;
mod sample;

use crate::stdout;
use anyhow::{Context, Result};
use clap::Subcommand;
use weft_bsdf::PRESET_KEYS;

pub use fabric::{FabricArgs, FabricOverrides};

/// The subcommands of `weft bsdf`.
#[derive(Subcommand, Debug)]
pub enum BsdfCommand {
    /// List the fabric presets, each with a one-line description.
    Presets,
    /// Print a fabric (a preset key, or a .toml file) as a fabric file with every
    /// parameter written out, its transmission and [weave] too; save it, edit it, pass it
    /// to --fabric.
    Show {
        /// The preset key (see `weft bsdf presets`) or a fabric file ending in .toml.
        #[arg(value_name = "KEY|FILE.toml")]
        fabric: String,
    },
    /// Evaluate the projected BSDF F(wi, wo) for direction pairs read as CSV on stdin
    /// (header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z, local frame (u, v, n), then optionally u,v
    /// and dudx,dvdx,dudy,dvdy for a woven fabric); writes CSV with r,g,b.
    Eval(eval::EvalArgs),
    /// Print the directional albedo rho(wo) = integral of F(wi, wo) dwi on a grid of
    /// viewing directions (spec section 7), with its integration error estimate.
    Albedo(albedo::AlbedoArgs),
    /// Draw incident directions for one wo from the importance sampler; writes CSV
    /// wi_x,wi_y,wi_z,pdf,r,g,b (r,g,b = F / pdf).
    Sample(sample::SampleArgs),
    /// The sampler's density pdf(wi, wo) for direction pairs read as CSV on stdin (the
    /// format of `weft bsdf eval`); writes CSV with pdf.
    Pdf(pdf::PdfArgs),
    /// eval and pdf of a scene material (a Mitsuba `<bsdf>`) for direction pairs on
    /// stdin: the weft side of scripts/compare-bsdf-mitsuba.py.
    #[command(hide = true)]
    Material(material::MaterialArgs),
}

/// Runs one `weft bsdf` subcommand.
pub fn run(command: BsdfCommand) -> Result<()> {
    match command {
        BsdfCommand::Presets => stdout::print(&presets_list()),
        BsdfCommand::Show { fabric } => show(&fabric),
        BsdfCommand::Eval(args) => eval::run(&args),
        BsdfCommand::Albedo(args) => albedo::run(&args),
        BsdfCommand::Sample(args) => sample::run(&args),
        BsdfCommand::Pdf(args) => pdf::run(&args),
        BsdfCommand::Material(args) => material::run(&args),
    }
}

/// One line per preset: the key, padded, and its description.
fn presets_list() -> String {
    let width = PRESET_KEYS.iter().map(|k| k.len()).max().unwrap_or(0);
    PRESET_KEYS
        .iter()
        .map(|key| {
            let description = weft_fabric::preset_description(key).unwrap_or("");
            format!("{key:width$}  {description}\n")
        })
        .collect()
}

/// `weft bsdf show`: the fabric as a file, with the preset named in a comment; a woven
/// fabric with its `transmission` and `[weave]` (weave spec 8.1).
fn show(fabric: &str) -> Result<()> {
    let file = weft_fabric::resolve_file(fabric).context("cannot show the fabric")?;
    for warning in &file.warnings {
        say!("warning: {warning}");
    }
    let mut text = String::new();
    if let Some(description) = weft_fabric::preset_description(fabric) {
        text = format!("# Preset {fabric}: {description}.\n");
    }
    text += &weft_fabric::file_to_toml(&file);
    stdout::print(&text)
}
