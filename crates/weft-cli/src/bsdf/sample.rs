//! `weft bsdf sample`: directions drawn for one `wo` with `Fabric::sample`, written with
//! their pdf and weight, for checks and teaching.

use std::io::{self, BufWriter, Write};

use anyhow::{Context, Result, bail};
use clap::Args;
use weft_bsdf::weave::Footprint;
use weft_render::SampleStream as Sampler;

use crate::bsdf::direction::{parse_number, parse_vector};
use crate::bsdf::fabric::FabricArgs;
use crate::bsdf::number::Sig9;

/// Arguments of `weft bsdf sample`.
#[derive(Args, Debug)]
#[command(
    after_help = "Output (stdout): CSV with the header wi_x,wi_y,wi_z,pdf,r,g,b, one row per \
sampler call that returned a direction: wi in the local frame (u, v, n), its density in solid \
angle (1/sr) and the weight F(wi, wo) / pdf (linear RGB), 9 significant digits. Calls that \
fail (the draw left the upper hemisphere) write no row; the number written is reported on \
stderr. For a fabric with a transmission, a sample through a gap has wi = -wo, its discrete \
probability P_T as pdf and the weight tau T / P_T. The random numbers come from a PCG32 \
stream seeded with --seed: the same arguments always give the same rows."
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
    /// For a fabric with a [weave]: the texture coordinates of the point, whose single
    /// thread is sampled (the point model). Without it, the far field.
    #[arg(long, value_name = "U,V", allow_hyphen_values = true)]
    pub uv: Option<String>,
    /// With --uv: the screen derivatives of the texture coordinates, which filter the
    /// weave over that pixel footprint.
    #[arg(
        long,
        value_name = "DUDX,DVDX,DUDY,DVDY",
        allow_hyphen_values = true,
        requires = "uv"
    )]
    pub duv: Option<String>,
}

/// `--uv` and `--duv` as a footprint: `None` without `--uv`.
fn footprint(uv: Option<&str>, duv: Option<&str>) -> Result<Option<Footprint>> {
    let Some(uv) = uv else {
        if duv.is_some() {
            bail!("--duv needs --uv: the derivatives are those of a point's texture coordinates");
        }
        return Ok(None);
    };
    let numbers = |text: &str, names: &[&str], option: &str| -> Result<Vec<f64>> {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            bail!(
                "{option} '{text}': expected {} numbers {}, got {} field(s)",
                names.len(),
                names.join(","),
                fields.len()
            );
        }
        fields
            .iter()
            .zip(names)
            .map(|(f, name)| {
                parse_number(f)
                    .map_err(|problem| anyhow::anyhow!("{option} '{text}': {name}: {problem}"))
            })
            .collect()
    };
    let p = numbers(uv, &["u", "v"], "--uv")?;
    let mut fp = Footprint::point(p[0], p[1]);
    if let Some(duv) = duv {
        let names = ["dudx", "dvdx", "dudy", "dvdy"];
        let d = numbers(duv, &names, "--duv")?;
        let d = [d[0], d[1], d[2], d[3]].map(|x| x as f32);
        if let Some(k) = d.iter().position(|x| !x.is_finite()) {
            bail!(
                "--duv '{duv}': {}: beyond the range of a 32-bit float (about 3.4e38)",
                names[k]
            );
        }
        fp.duv = Some(d);
    }
    Ok(Some(fp))
}

/// Runs `weft bsdf sample`.
pub fn run(args: &SampleArgs) -> Result<()> {
    let fp = footprint(args.uv.as_deref(), args.duv.as_deref())?;
    let model = args.fabric.model()?;
    let wo = parse_vector(&args.wo).with_context(|| format!("--wo '{}'", args.wo))?;
    if wo.z < 0.0 {
        bail!(
            "--wo '{}': the direction is below the surface (z < 0); the fabric reflects \
             only, expected z >= 0",
            args.wo
        );
    }
    let sampler = model.sampler(wo, fp.as_ref());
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
