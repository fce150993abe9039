//! `weft bsdf albedo`: the directional albedo table of spec section 7.
//!
//! `rho(wo) = integral of F(wi, wo) dwi` is integrated by `weft_bsdf::directional_albedo`
//! (midpoint rule in `(cos theta_i, phi_i)`, with the difference to half the resolution as
//! the error estimate); the viewing directions are spread over the cores here, since the
//! BSDF crate has no threads.

use crate::bsdf::fabric::FabricOverrides;
use crate::bsdf::number::Sig9;
use crate::stdout;
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use std::fmt::Write as _;
use weft_bsdf::{Albedo, DEFAULT_RESOLUTION, Fabric, PRESET_KEYS, Vec3, directional_albedo};

/// Polar angles of wo from the normal, degrees.
pub const POLAR_DEG: [f32; 7] = [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0];
/// Azimuths of wo from the warp direction u, degrees.
pub const AZIMUTH_DEG: [f32; 3] = [0.0, 45.0, 90.0];

/// Arguments of `weft bsdf albedo`.
#[derive(Args, Debug)]
#[command(
    after_help = "The table has one row per viewing direction wo: polar angle theta_o \
from the normal (0, 15, 30, 45, 60, 75, 85 degrees) and azimuth phi_o from the warp \
(0, 45, 90 degrees). Each rho channel comes with its error estimate |rho - rho at half \
resolution|. Entries above 1 are flagged: the model is empirical and does not conserve \
energy."
)]
pub struct AlbedoArgs {
    /// The fabric: a preset key (see `weft bsdf presets`) or a fabric file ending in .toml.
    #[arg(
        long,
        value_name = "KEY|FILE.toml",
        required_unless_present = "all",
        conflicts_with = "all"
    )]
    pub fabric: Option<String>,
    /// One table for every preset instead of --fabric.
    #[arg(long)]
    pub all: bool,
    #[command(flatten)]
    pub overrides: FabricOverrides,
    /// Output format: markdown tables, or one CSV with a fabric column.
    #[arg(long, value_enum, default_value_t = Format::Markdown)]
    pub format: Format,
    /// Integration grid in wi: cells in cos(theta_i) and in phi_i, each at least 2.
    #[arg(long, value_name = "N_COS,N_PHI", value_parser = parse_resolution,
          default_value_t = Resolution(DEFAULT_RESOLUTION.0, DEFAULT_RESOLUTION.1))]
    pub resolution: Resolution,
}

/// `--format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A markdown section and table per fabric.
    Markdown,
    /// CSV, one row per fabric and viewing direction.
    Csv,
}

/// `--resolution N_COS,N_PHI`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resolution(pub u32, pub u32);

impl std::fmt::Display for Resolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.0, self.1)
    }
}

fn parse_resolution(s: &str) -> Result<Resolution, String> {
    let parse = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (2..=1 << 16).contains(&n))
    };
    match s.split_once(',') {
        Some((a, b)) => match (parse(a), parse(b)) {
            (Some(a), Some(b)) => Ok(Resolution(a, b)),
            _ => Err(format!("expected two integers from 2 to 65536, got '{s}'")),
        },
        None => Err(format!("expected N_COS,N_PHI such as 256,512, got '{s}'")),
    }
}

/// One fabric's table: rho at every (theta_o, phi_o) of the grid.
struct Table {
    name: String,
    entries: Vec<(f32, f32, Albedo)>,
}

/// Runs `weft bsdf albedo`.
pub fn run(args: &AlbedoArgs) -> Result<()> {
    let fabrics: Vec<(String, Fabric)> = if args.all {
        PRESET_KEYS
            .iter()
            .map(|&key| {
                let params = weft_bsdf::preset(key).with_context(|| format!("preset {key}"))?;
                Ok((key.to_owned(), args.overrides.build(key, params)?))
            })
            .collect::<Result<_>>()?
    } else {
        let Some(name) = &args.fabric else {
            bail!("give --fabric KEY|FILE.toml or --all");
        };
        let params = weft_fabric::resolve(name)?;
        vec![(name.clone(), args.overrides.build(name, params)?)]
    };
    let tables: Vec<Table> = fabrics
        .iter()
        .map(|(name, fabric)| Table {
            name: name.clone(),
            entries: albedo_grid(fabric, args.resolution),
        })
        .collect();
    stdout::print(&match args.format {
        Format::Markdown => markdown(&tables, args.resolution),
        Format::Csv => csv(&tables),
    })
}

/// rho on the grid of viewing directions, in parallel over the directions.
fn albedo_grid(fabric: &Fabric, resolution: Resolution) -> Vec<(f32, f32, Albedo)> {
    let grid: Vec<(f32, f32)> = POLAR_DEG
        .iter()
        .flat_map(|&t| AZIMUTH_DEG.iter().map(move |&p| (t, p)))
        .collect();
    // At theta_o = 0 every azimuth is the same direction (the normal): integrate it once.
    let normal = Vec3::Z;
    let at_normal = directional_albedo(fabric, normal, (resolution.0, resolution.1));
    grid.par_iter()
        .map(|&(theta, phi)| {
            if theta == 0.0 {
                return (theta, phi, at_normal);
            }
            let (st, ct) = theta.to_radians().sin_cos();
            let (sp, cp) = phi.to_radians().sin_cos();
            let wo = Vec3::new(st * cp, st * sp, ct);
            (
                theta,
                phi,
                directional_albedo(fabric, wo, (resolution.0, resolution.1)),
            )
        })
        .collect()
}

fn above_one(a: &Albedo) -> bool {
    a.value.max_element() > 1.0
}

fn markdown(tables: &[Table], resolution: Resolution) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Directional albedo rho(wo) = integral of F(wi, wo) dwi over the upper hemisphere \
         (spec section 7), midpoint rule on {} x {} cells in (cos theta_i, phi_i); each value \
         is followed by its error estimate |rho - rho at half resolution|. theta_o is from the \
         normal, phi_o from the warp, in degrees.\n",
        resolution.0, resolution.1
    );
    for table in tables {
        let _ = writeln!(out, "## {}\n", table.name);
        let _ = writeln!(out, "| theta_o | phi_o | rho r | rho g | rho b | above 1 |");
        let _ = writeln!(out, "|---:|---:|---:|---:|---:|:---:|");
        for (theta, phi, a) in &table.entries {
            let cell = |c: usize| format!("{:.5} ± {:.1e}", a.value[c], a.error[c]);
            let _ = writeln!(
                out,
                "| {theta} | {phi} | {} | {} | {} | {} |",
                cell(0),
                cell(1),
                cell(2),
                if above_one(a) { "**yes**" } else { "" }
            );
        }
        let flagged = table
            .entries
            .iter()
            .filter(|(_, _, a)| above_one(a))
            .count();
        if flagged > 0 {
            let _ = writeln!(
                out,
                "\n{flagged} of {} entries exceed 1: the model is empirical and does not \
                 conserve energy there.\n",
                table.entries.len()
            );
        } else {
            let _ = writeln!(out, "\nNo entry exceeds 1.\n");
        }
    }
    out
}

fn csv(tables: &[Table]) -> String {
    let mut out =
        String::from("fabric,theta_o,phi_o,rho_r,rho_g,rho_b,error_r,error_g,error_b,above_1\n");
    for table in tables {
        for (theta, phi, a) in &table.entries {
            let _ = writeln!(
                out,
                "{},{theta},{phi},{},{},{},{},{},{},{}",
                table.name,
                Sig9(a.value.x),
                Sig9(a.value.y),
                Sig9(a.value.z),
                Sig9(a.error.x),
                Sig9(a.error.y),
                Sig9(a.error.z),
                above_one(a)
            );
        }
    }
    out
}
