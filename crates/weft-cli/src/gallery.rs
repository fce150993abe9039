//! `weft gallery`: a contact sheet of fabrics rendered on the same cloth under the same
//! lights (the library is `weft_plot::render_tiles` and `sheet_png`).

use crate::bsdf::FabricOverrides;
use crate::files::{Role, check_outputs};
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::{Path, PathBuf};
use weft_bsdf::{Fabric, PRESET_KEYS};
use weft_plot::{GallerySettings, render_tiles, sheet_linear, sheet_png};

/// Arguments of `weft gallery`.
#[derive(Args, Debug)]
pub struct GalleryArgs {
    /// Output: .png (labelled with each fabric's name) or .exr (linear, unlabelled).
    #[arg(short, long, default_value = "gallery.png")]
    output: PathBuf,
    /// Also write the unlabelled linear sheet to this .exr file.
    #[arg(long, value_name = "FILE.exr")]
    exr: Option<PathBuf>,
    /// Preset keys (or fabric files), comma-separated; default: every preset unless
    /// --fabric is given.
    #[arg(long, value_delimiter = ',', value_name = "KEY,...")]
    fabrics: Vec<String>,
    /// A fabric file (or preset key) to add; repeat the option.
    #[arg(long, value_name = "FILE.toml|KEY")]
    fabric: Vec<String>,
    #[command(flatten)]
    overrides: FabricOverrides,
    /// Samples per pixel.
    #[arg(long, default_value_t = 64)]
    spp: u32,
    /// Size of one tile, WIDTHxHEIGHT pixels.
    #[arg(long, default_value = "320x240", value_name = "WxH")]
    tile: String,
    /// Tiles per row.
    #[arg(long, default_value_t = 3)]
    columns: u32,
}

fn parse_tile(text: &str) -> Result<(u32, u32)> {
    let bad = || format!("--tile: expected WIDTHxHEIGHT in pixels, e.g. 320x240, got '{text}'");
    let (w, h) = text.split_once(['x', 'X']).with_context(bad)?;
    let w = w.trim().parse().ok().with_context(bad)?;
    let h = h.trim().parse().ok().with_context(bad)?;
    Ok((w, h))
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// Runs `weft gallery`.
pub fn run(args: &GalleryArgs) -> Result<()> {
    let settings = GallerySettings {
        tile: parse_tile(&args.tile)?,
        spp: args.spp,
        columns: args.columns,
        threads: None,
    };
    settings.validate()?;
    let out_ext = extension(&args.output);
    if !matches!(out_ext.as_deref(), Some("png" | "exr")) {
        bail!(
            "cannot tell the format of '{}': expected a file name ending in .png or .exr",
            args.output.display()
        );
    }
    if let Some(exr) = &args.exr {
        if extension(exr).as_deref() != Some("exr") {
            bail!(
                "--exr: expected a file name ending in .exr, got '{}'",
                exr.display()
            );
        }
    }
    let mut keys: Vec<String> = args.fabrics.clone();
    keys.extend(args.fabric.iter().cloned());
    if keys.is_empty() {
        keys = PRESET_KEYS.iter().map(|k| k.to_string()).collect();
    }
    let inputs: Vec<Role<'_>> = keys
        .iter()
        .filter(|k| k.ends_with(".toml"))
        .map(|k| Role::new("a fabric file", Path::new(k)))
        .collect();
    let mut outputs = vec![Role::new("the gallery (-o)", &args.output)];
    if let Some(exr) = &args.exr {
        outputs.push(Role::new("the sheet (--exr)", exr));
    }
    check_outputs(&inputs, &outputs)?;
    let fabrics = keys
        .iter()
        .map(|k| {
            let params = weft_fabric::resolve(k)?;
            let fabric: Fabric = args.overrides.build(k, params)?;
            let name = if k.ends_with(".toml") {
                Path::new(k)
                    .file_stem()
                    .map_or(k.clone(), |s| s.to_string_lossy().into_owned())
            } else {
                k.clone()
            };
            Ok((fabric, name))
        })
        .collect::<Result<Vec<_>>>()?;
    let named: Vec<(&Fabric, String)> = fabrics.iter().map(|(f, n)| (f, n.clone())).collect();
    let tiles = render_tiles(&named, &settings)?;
    let linear = || {
        let path = &args.output;
        sheet_linear(&tiles, &settings)
            .exr_bytes()
            .with_context(|| format!("encoding {}", path.display()))
    };
    let main = if out_ext.as_deref() == Some("exr") {
        linear()?
    } else {
        let names: Vec<String> = named.iter().map(|(_, n)| n.clone()).collect();
        sheet_png(&tiles, &names, &settings)?
    };
    let mut files = vec![(args.output.as_path(), main.as_slice())];
    let sheet;
    if let Some(exr) = &args.exr {
        sheet = linear()?;
        files.push((exr.as_path(), sheet.as_slice()));
    }
    // Both files or neither, each atomically, as `weft render` writes its PNG and EXR: a
    // failed write leaves the earlier files as they were, and a device is written through.
    weft_render::write_all_atomic(&files).map_err(|(path, e)| {
        anyhow::Error::new(e).context(format!("cannot write {}", path.display()))
    })?;
    for (path, _) in &files {
        say!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser, Debug)]
    struct GalleryCli {
        #[command(flatten)]
        args: GalleryArgs,
    }

    fn gallery(args: &[&str]) -> Result<()> {
        let cli =
            GalleryCli::try_parse_from(std::iter::once("gallery").chain(args.iter().copied()))?;
        run(&cli.args)
    }

    #[test]
    fn writes_png_and_exr() {
        let dir = std::env::temp_dir().join(format!("weft-gallery-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("g.png");
        let exr = dir.join("g.exr");
        gallery(&[
            "-o",
            png.to_str().unwrap(),
            "--exr",
            exr.to_str().unwrap(),
            "--fabrics",
            "velvet,silk-shot",
            "--spp",
            "1",
            "--tile",
            "32x24",
        ])
        .unwrap();
        assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
        // OpenEXR magic number 20000630, little-endian.
        assert_eq!(
            &std::fs::read(&exr).unwrap()[..4],
            &[0x76, 0x2f, 0x31, 0x01]
        );
    }

    #[test]
    fn bad_arguments_are_clear_errors() {
        let err = |a: &[&str]| format!("{:#}", gallery(a).unwrap_err());
        let e = err(&["--fabrics", "linen-plain,nope", "-o", "never.png"]);
        assert!(e.contains("unknown fabric 'nope'"), "{e}");
        let e = err(&["--spp", "0", "-o", "never.png"]);
        assert!(e.starts_with("spp:"), "{e}");
        let e = err(&["--tile", "0x0", "-o", "never.png"]);
        assert!(e.starts_with("tile:"), "{e}");
        let e = err(&["--tile", "big", "-o", "never.png"]);
        assert!(e.starts_with("--tile: expected WIDTHxHEIGHT"), "{e}");
        let e = err(&["-o", "never.jpg"]);
        assert!(e.contains(".png or .exr"), "{e}");
        assert!(!Path::new("never.png").exists());
    }
}
