//! `weft merge`: assemble tiles and combine batches of samples rendered apart.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use weft_render::{Part, ToneMap, merge};

use crate::files::{Role, check_readable, refuse_clashes};

/// Arguments of `weft merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Parts: EXR files written by `weft render` (tiles, crops, batches of one scene).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged EXR.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write a PNG of the merged image.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Merge even if some pixels are covered by no part (they stay black with 0 samples).
    #[arg(long)]
    pub allow_gaps: bool,
    /// Exposure of the PNG in stops (-64 to 64).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true,
          value_parser = crate::exposure::parse_exposure)]
    pub exposure: f32,
    /// Tone map of the PNG: clamp, reinhard or aces.
    #[arg(long, default_value = "aces")]
    pub tonemap: ToneMap,
}

/// Run `weft merge`.
pub fn run(args: &MergeArgs) -> Result<()> {
    if !args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"))
    {
        bail!(
            "the merged image {} must be an .exr (use --png for a PNG too)",
            args.output.display()
        );
    }
    if let Some(png) = args.png.as_ref().filter(|p| !is_png_or_device(p)) {
        bail!(
            "--png {}: the name must end in .png, the format written",
            png.display()
        );
    }
    let inputs: Vec<Role<'_>> = args.parts.iter().map(|p| Role::new("a part", p)).collect();
    let mut outputs = vec![Role::new("the merged image (-o)", &args.output)];
    if let Some(png) = &args.png {
        outputs.push(Role::new("the PNG (--png)", png));
    }
    refuse_clashes(&inputs, &outputs)?;
    for part in &args.parts {
        check_readable("the part", part)?;
    }
    let mut parts = Vec::with_capacity(args.parts.len());
    for path in &args.parts {
        let part = Part::read_exr(path).context("reading a part")?;
        parts.push((path.display().to_string(), part));
    }
    if let Some((name, _)) = parts.iter().find(|(_, p)| p.info.whole.is_none()) {
        say!(
            "weft: warning: {name} was written by an older weft, which does not record the region its render covers: a missing tile at an edge is found only when every part spans the image's width"
        );
    }
    let merged = merge(&parts, args.allow_gaps)?;
    merged
        .write_exr(&args.output)
        .context("writing the merged image")?;
    let (lo, hi) = merged
        .spp
        .iter()
        .fold((u32::MAX, 0), |(lo, hi), &k| (lo.min(k), hi.max(k)));
    say!(
        "weft: merged {} parts into {} ({}x{}, region {}, {lo} to {hi} spp)",
        parts.len(),
        args.output.display(),
        merged.resolution.0,
        merged.resolution.1,
        merged.region
    );
    if let Some(png) = &args.png {
        merged
            .image()
            .write_png(png, args.exposure, args.tonemap)
            .with_context(|| format!("writing {}", png.display()))?;
        say!("weft: wrote {}", png.display());
    }
    Ok(())
}

/// Whether `path` ends in .png or is a device (which has no extension to go by).
fn is_png_or_device(path: &std::path::Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
        || std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}
