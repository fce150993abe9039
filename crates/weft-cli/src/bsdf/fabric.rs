//! The fabric a `weft bsdf` (and `weft plot`, `weft gallery`) command works on:
//! `--fabric KEY|FILE.toml` and the command-line overrides of its evaluation options.

use anyhow::{Context, Result};
use clap::Args;

use crate::bsdf::model::Model;
use weft_bsdf::weave::WovenCloth;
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
    /// Builds the fabric with its weave keys (`weft bsdf eval|sample|pdf`, weave spec
    /// 8.4): the far field exactly as before the weave existed when the file has neither a
    /// `[weave]` nor a transmission, else the woven cloth; a WIF draft's warnings go to
    /// stderr.
    pub fn model(&self) -> Result<Model> {
        let mut file = weft_fabric::resolve_file(&self.fabric)?;
        for warning in &file.warnings {
            say!("warning: {warning}");
        }
        if !file.is_woven() {
            return Ok(Model::Far(Box::new(
                self.overrides.build(&self.fabric, file.params)?,
            )));
        }
        self.overrides.apply(&mut file.params);
        let p = &file.params;
        let cloth = WovenCloth::new(p, p, file.weave.as_ref(), file.transmission, 0.0)
            .with_context(|| format!("invalid fabric {}", self.fabric))?;
        Ok(Model::Woven(Box::new(cloth)))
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
