//! `weft bsdf`: inspect and evaluate the microcylinder cloth BSDF.
//!
//! Every subcommand that needs a fabric takes [`FabricArgs`] (`--fabric KEY|FILE.toml`
//! with the `--tangent-samples`, `--quadrature` and `--fresnel` overrides) and builds it
//! with [`FabricArgs::build`]. A new subcommand in its own module (say
//! `crate::bsdf_sample`) is added with one variant in [`BsdfCommand`] and one arm in
//! [`run`]:
//!
//! ```text
//!     /// Draw directions from the sampler.
//!     Sample(crate::bsdf_sample::SampleArgs),
//!     ...
//!     BsdfCommand::Sample(args) => crate::bsdf_sample::run(&args),
//! ```

mod albedo;
pub(crate) mod eval;
mod number;

use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use weft_bsdf::{Fabric, FabricParams, FresnelMode, PRESET_KEYS, Quadrature, Vec3};
use weft_fabric::MAX_TANGENT_SAMPLES;

pub use albedo::AlbedoArgs;
pub use eval::EvalArgs;
pub use number::Sig9;

/// The subcommands of `weft bsdf`.
#[derive(Subcommand, Debug)]
pub enum BsdfCommand {
    /// List the fabric presets, each with a one-line description.
    Presets,
    /// Print a fabric (a preset key, or a .toml file) as a fabric file with every
    /// parameter written out; save it, edit it, pass it to --fabric.
    Show {
        /// The preset key (see `weft bsdf presets`) or a fabric file ending in .toml.
        #[arg(value_name = "KEY|FILE.toml")]
        fabric: String,
    },
    /// Evaluate the projected BSDF F(wi, wo) for direction pairs read as CSV on stdin
    /// (header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z, local frame (u, v, n)); writes CSV with r,g,b.
    Eval(EvalArgs),
    /// Print the directional albedo rho(wo) = integral of F(wi, wo) dwi on a grid of
    /// viewing directions (spec section 7), with its integration error estimate.
    Albedo(AlbedoArgs),
    /// Draw incident directions for one wo from the importance sampler; writes CSV
    /// wi_x,wi_y,wi_z,pdf,r,g,b (r,g,b = F / pdf).
    Sample(crate::bsdf_sample::SampleArgs),
    /// The sampler's density pdf(wi, wo) for direction pairs read as CSV on stdin (the
    /// format of `weft bsdf eval`); writes CSV with pdf.
    Pdf(crate::bsdf_sample::PdfArgs),
}

/// Runs one `weft bsdf` subcommand.
pub fn run(command: BsdfCommand) -> Result<()> {
    match command {
        BsdfCommand::Presets => {
            print!("{}", presets_list());
            Ok(())
        }
        BsdfCommand::Show { fabric } => show(&fabric),
        BsdfCommand::Eval(args) => eval::run(&args),
        BsdfCommand::Albedo(args) => albedo::run(&args),
        BsdfCommand::Sample(args) => crate::bsdf_sample::run_sample(&args),
        BsdfCommand::Pdf(args) => crate::bsdf_sample::run_pdf(&args),
    }
}

/// The fabric a subcommand works on: `--fabric KEY|FILE.toml` and the overrides.
#[derive(Args, Debug, Clone)]
pub struct FabricArgs {
    /// The fabric: a preset key (see `weft bsdf presets`) or a fabric file ending in
    /// .toml (see docs/fabric-format.md).
    #[arg(long, value_name = "KEY|FILE.toml")]
    pub fabric: String,
    #[command(flatten)]
    pub overrides: FabricOverrides,
}

impl FabricArgs {
    /// The fabric's parameters with the overrides applied (not yet validated).
    pub fn params(&self) -> Result<FabricParams> {
        // The error names the file and line, or lists the presets: no context needed.
        let mut params = weft_fabric::resolve(&self.fabric)?;
        self.overrides.apply(&mut params);
        Ok(params)
    }

    /// Builds the fabric, ready to evaluate.
    pub fn build(&self) -> Result<Fabric> {
        self.overrides.build(&self.fabric, self.params()?)
    }
}

/// Command-line overrides of a fabric's evaluation options; each replaces what the
/// fabric (preset or file) says.
#[derive(Args, Debug, Clone, Default)]
pub struct FabricOverrides {
    /// Node count n of every sloped tangent-curve segment of both thread sets (spec
    /// section 3). Default: the fabric's tangent_samples, else the default node rule.
    #[arg(long, value_name = "N",
          value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_TANGENT_SAMPLES)))]
    pub tangent_samples: Option<u32>,
    /// Tangent-curve quadrature: per-segment midpoint rule, or the control points with
    /// equal weights (as several public implementations read the paper). Default: the fabric's.
    #[arg(long, value_enum, value_name = "RULE")]
    pub quadrature: Option<QuadratureArg>,
    /// Fresnel reflectance: exact dielectric, or Schlick's approximation. Default: the fabric's.
    #[arg(long, value_enum, value_name = "MODE")]
    pub fresnel: Option<FresnelArg>,
}

impl FabricOverrides {
    /// Replaces the options this override sets.
    pub fn apply(&self, params: &mut FabricParams) {
        if let Some(n) = self.tangent_samples {
            params.tangent_samples = Some(n);
        }
        if let Some(q) = self.quadrature {
            params.quadrature = q.into();
        }
        if let Some(f) = self.fresnel {
            params.fresnel = f.into();
        }
    }

    /// Applies the overrides to `params` and builds the fabric; `name` says which fabric
    /// in an error.
    pub fn build(&self, name: &str, mut params: FabricParams) -> Result<Fabric> {
        self.apply(&mut params);
        Fabric::new(params).with_context(|| format!("invalid fabric {name}"))
    }
}

/// `--quadrature` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum QuadratureArg {
    /// Per-segment midpoint rule (the default of spec section 3).
    Midpoint,
    /// The control points themselves, equal weights, lengths ignored.
    ControlPoints,
}

impl From<QuadratureArg> for Quadrature {
    fn from(q: QuadratureArg) -> Quadrature {
        match q {
            QuadratureArg::Midpoint => Quadrature::Midpoint,
            QuadratureArg::ControlPoints => Quadrature::ControlPoints,
        }
    }
}

/// `--fresnel` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FresnelArg {
    /// Exact unpolarised dielectric Fresnel reflectance.
    Exact,
    /// Schlick's approximation.
    Schlick,
}

impl From<FresnelArg> for FresnelMode {
    fn from(f: FresnelArg) -> FresnelMode {
        match f {
            FresnelArg::Exact => FresnelMode::Exact,
            FresnelArg::Schlick => FresnelMode::Schlick,
        }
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

/// `weft bsdf show`: the fabric as a file, with the preset named in a comment.
fn show(fabric: &str) -> Result<()> {
    let params = weft_fabric::resolve(fabric).with_context(|| format!("cannot show {fabric}"))?;
    if let Some(description) = weft_fabric::preset_description(fabric) {
        println!("# Preset {fabric}: {description}.");
    }
    print!("{}", weft_fabric::to_toml(&params));
    Ok(())
}

/// What `weft` did without arguments before the renderer's default scene took over:
/// the preset list and F of every preset at one pair of directions. Unused now; kept
/// for its owner to remove or move under `weft bsdf`.
#[allow(dead_code)]
pub fn demo() -> Result<()> {
    println!("weft: woven cloth with the microcylinder model. Presets:\n");
    print!("{}", presets_list());
    // An in-plane specular pair along the warp, 30 degrees from the normal.
    let (s, c) = 30f32.to_radians().sin_cos();
    let wi = Vec3::new(s, 0.0, c);
    let wo = Vec3::new(-s, 0.0, c);
    println!(
        "\nF(wi, wo) at wi = ({:.4}, 0, {:.4}), wo = ({:.4}, 0, {:.4}) (linear RGB, projected BSDF):\n",
        wi.x, wi.z, wo.x, wo.z
    );
    let width = PRESET_KEYS.iter().map(|k| k.len()).max().unwrap_or(0);
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).with_context(|| format!("preset {key}"))?;
        let f = fabric.eval(wi, wo);
        println!(
            "  {key:width$}  r = {}  g = {}  b = {}",
            Sig9(f.x),
            Sig9(f.y),
            Sig9(f.z)
        );
    }
    println!("\nMore: weft --help, weft bsdf eval --help, weft bsdf albedo --help.");
    Ok(())
}
