//! `weft bsdf sample`: directions drawn for one `wo` with `Fabric::sample`, written with
//! their pdf and weight, for checks and teaching.

use std::io::{self, BufWriter, Write};

use anyhow::{Context, Result, bail};
use clap::Args;
use weft_render::SampleStream as Sampler;

use crate::bsdf::direction::parse_vector;
use crate::bsdf::fabric::FabricArgs;
use crate::bsdf::number::Sig9;

/// Arguments of `weft bsdf sample`.
#[derive(Args, Debug)]
#[command(
    after_help = "Output (stdout): CSV with the header wi_x,wi_y,wi_z,pdf,r,g,b, one row per \
sampler call that returned a direction: wi in the local frame (u, v, n), its density in solid \
angle (1/sr) and the weight F(wi, wo) / pdf (linear RGB), 9 significant digits. Calls that \
fail (the draw left the upper hemisphere) write no row; the number written is reported on \
stderr. The random numbers come from a PCG32 stream seeded with --seed: the same arguments \
always give the same rows."
)]
pub struct SampleArgs {
    #[command(flatten)]
    pub fabric: FabricArgs,
    /// The outgoing direction (towards the viewer), `x,y,z` in the local frame (u, v, n);
    /// normalised on read, z >= 0.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub wo: String,
    /// Number of sampler calls.
    #[arg(long, value_name = "N")]
    pub count: u64,
    /// Seed of the random number stream.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
}

/// Runs `weft bsdf sample`.
pub fn run(args: &SampleArgs) -> Result<()> {
    let fabric = args.fabric.build()?;
    let wo = parse_vector(&args.wo).with_context(|| format!("--wo '{}'", args.wo))?;
    if wo.z < 0.0 {
        bail!(
            "--wo '{}': the direction is below the surface (z < 0); the fabric reflects \
             only, expected z >= 0",
            args.wo
        );
    }
    let sampler = fabric.sampler(wo);
    let mut rng = Sampler::from_seed(args.seed, 0);
    let mut out = BufWriter::with_capacity(1 << 16, io::stdout().lock());
    writeln!(out, "wi_x,wi_y,wi_z,pdf,r,g,b").context("writing stdout")?;
    let mut written = 0u64;
    for _ in 0..args.count {
        let u = rng.next_1d();
        let v = rng.next_2d();
        if let Some(s) = sampler.sample(u, v) {
            writeln!(
                out,
                "{},{},{},{},{},{},{}",
                Sig9(s.wi.x),
                Sig9(s.wi.y),
                Sig9(s.wi.z),
                Sig9(s.pdf),
                Sig9(s.weight.x),
                Sig9(s.weight.y),
                Sig9(s.weight.z)
            )
            .context("writing stdout")?;
            written += 1;
        }
    }
    out.flush().context("writing stdout")?;
    say!(
        "{written} of {} sampler calls returned a direction",
        args.count
    );
    Ok(())
}
