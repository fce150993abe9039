//! The fabric a `weft bsdf` (and `weft plot`, `weft gallery`) command works on:
//! `--fabric KEY|FILE.toml` and the command-line overrides of its evaluation options.

use anyhow::{Context, Result};
use clap::Args;
use weft_bsdf::{Fabric, FabricParams, FresnelMode, Quadrature};
use weft_fabric::MAX_TANGENT_SAMPLES;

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
    pub quadrature: Option<Quadrature>,
    /// Fresnel reflectance: exact dielectric, or Schlick's approximation. Default: the fabric's.
    #[arg(long, value_enum, value_name = "MODE")]
    pub fresnel: Option<FresnelMode>,
}

impl FabricOverrides {
    /// Replaces the options this override sets.
    pub fn apply(&self, params: &mut FabricParams) {
        if let Some(n) = self.tangent_samples {
            params.tangent_samples = Some(n);
        }
        if let Some(q) = self.quadrature {
            params.quadrature = q;
        }
        if let Some(f) = self.fresnel {
            params.fresnel = f;
        }
    }

    /// Applies the overrides to `params` and builds the fabric; `name` says which fabric
    /// in an error.
    pub fn build(&self, name: &str, mut params: FabricParams) -> Result<Fabric> {
        self.apply(&mut params);
        Fabric::new(params).with_context(|| format!("invalid fabric {name}"))
    }
}
