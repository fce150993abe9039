//! `weft bsdf material` (hidden): eval and pdf of a scene material, given as a Mitsuba
//! `<bsdf>` element, for direction pairs on stdin, or with `--sample` its samples for
//! given random numbers (delta lobes included). It is the weft side of
//! `scripts/compare-bsdf-mitsuba.py`, which gives Mitsuba 3 the same element and inputs.

use std::io::{self, BufRead, BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result, bail};
use clap::Args;
use weft_bsdf::{Vec2, Vec3};
use weft_render::TextureContext;

use crate::bsdf::line_limit::LineLimited;

/// Arguments of `weft bsdf material`.
#[derive(Args, Debug)]
#[command(
    after_help = "Input (stdin): one pair a line, `wi_x wi_y wi_z wo_x wo_y wo_z` (local frame, \
z the normal; wi towards the light, wo towards the viewer), then optionally `u v` (the \
surface point's uv as Mitsuba gives it, v down the image, default 0 0).\n\
Output (stdout): one line a pair, `r g b pdf`: eval (the BSDF times |cos theta_i|) and the \
sampling density (1/sr), 9 significant digits.\n\
With --sample: input `wo_x wo_y wo_z u_lobe u1 u2`, then optionally `u v` (Mitsuba's \
`sample1` and `sample2`); output `wi_x wi_y wi_z r g b pdf delta` (the sample's weight, \
eval over pdf, and 1 for a delta lobe), or `none` where no direction is sampled."
)]
pub struct MaterialArgs {
    /// The material: a Mitsuba `<bsdf>` element (textures nested in it are allowed).
    #[arg(long, value_name = "XML")]
    pub bsdf: String,
    /// Sample the material instead of evaluating it.
    #[arg(long)]
    pub sample: bool,
}

/// Runs `weft bsdf material` on stdin and stdout.
pub fn run(args: &MaterialArgs) -> Result<()> {
    let text = format!(
        "<scene version=\"3.0.0\"><shape type=\"rectangle\">{}</shape></scene>",
        args.bsdf
    );
    let loaded = weft_scene::load_str(&text, "--bsdf", Path::new("."), &Default::default())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let scene = &loaded.scene;
    let object = scene.objects.first().context("the scene has no object")?;
    let material = &scene.materials[object.material as usize];
    let mut out = BufWriter::new(io::stdout().lock());
    for (n, line) in LineLimited::new(io::stdin().lock()).lines().enumerate() {
        let line = line.context("reading stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let x: Vec<f32> = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .with_context(|| format!("stdin line {}: expected numbers", n + 1))?;
        if x.len() != 6 && x.len() != 8 {
            bail!(
                "stdin line {}: expected 6 or 8 numbers, got {}",
                n + 1,
                x.len()
            );
        }
        // Mitsuba's uv (v down the image) in weft's (v up), as the scene loader maps it.
        let uv = if x.len() == 8 {
            Vec2::new(x[6], 1.0 - x[7])
        } else {
            Vec2::new(0.0, 1.0)
        };
        let ctx = TextureContext::at_uv(uv);
        if args.sample {
            let wo = Vec3::new(x[0], x[1], x[2]).normalize();
            match material.sample_local(&ctx, wo, x[3], Vec2::new(x[4], x[5])) {
                Some(s) => writeln!(
                    out,
                    "{:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {}",
                    s.wi.x,
                    s.wi.y,
                    s.wi.z,
                    s.weight.x,
                    s.weight.y,
                    s.weight.z,
                    s.pdf,
                    u8::from(s.specular)
                )?,
                None => writeln!(out, "none")?,
            }
            continue;
        }
        let wi = Vec3::new(x[0], x[1], x[2]).normalize();
        let wo = Vec3::new(x[3], x[4], x[5]).normalize();
        let (f, pdf) = material.eval_pdf_local(&ctx, wi, wo);
        writeln!(out, "{:.9e} {:.9e} {:.9e} {:.9e}", f.x, f.y, f.z, pdf)?;
    }
    out.flush()?;
    Ok(())
}
