//! `weft plot`: BSDF plots as PNG or SVG (the library is `weft-plot`).

use crate::bsdf::{FabricArgs, FabricOverrides};
use crate::files::{Role, check_outputs};
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use weft_bsdf::{Fabric, PRESET_KEYS};
use weft_plot::{
    AlbedoPlot, Channel, CurvePlot, Fixed, FresnelPlot, Inplane, Lobe, Plot, Projection, Scale,
    Size, TermsPlot, direction_from_angles, parse_direction,
};

/// Arguments of `weft plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    #[command(subcommand)]
    kind: PlotKind,
}

#[derive(Subcommand, Debug)]
enum PlotKind {
    /// F (or f) against the outgoing polar angle in the plane of incidence, per RGB
    /// channel, one panel per incidence azimuth relative to the warp.
    Inplane(InplaneArgs),
    /// F over the whole hemisphere for a fixed wi (image over wo, the default) or a fixed
    /// wo (image over wi, whose integral is the directional albedo).
    Lobe(LobeArgs),
    /// Directional albedo against the outgoing polar angle, one panel per fabric.
    Albedo(AlbedoArgs),
    /// Each thread set's tangent curve (offset against arc length) with its quadrature nodes.
    Curve(CurveArgs),
    /// The terms of F (surface and volume of each thread set, gap) in the plane of incidence.
    Terms(TermsArgs),
    /// The Fresnel factors: reflectance exact and Schlick, and the exit transmittance.
    Fresnel(FresnelArgs),
}

/// Output options shared by every plot.
#[derive(Args, Debug)]
struct Output {
    /// Output file; the extension (.png or .svg) picks the format.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
}

impl Output {
    fn path(&self, default_name: &str) -> PathBuf {
        self.output
            .clone()
            .unwrap_or_else(|| PathBuf::from(default_name))
    }

    /// Before any work: an error when the output is one of the fabric files read, or has
    /// no place to go.
    fn check(&self, default_name: &str, fabrics: &[&str]) -> Result<()> {
        let path = self.path(default_name);
        let inputs: Vec<Role<'_>> = fabrics
            .iter()
            .filter(|f| f.ends_with(".toml"))
            .map(|f| Role::new("a fabric file", Path::new(f)))
            .collect();
        check_outputs(&inputs, &[Role::new("the plot (-o)", &path)])
    }

    fn write(&self, plot: &impl Plot, default_name: &str, default_size: &str) -> Result<()> {
        let path = self.path(default_name);
        let size = Size::parse(self.size.as_deref().unwrap_or(default_size))?;
        weft_plot::save(plot, &path, size)?;
        say!("wrote {}", path.display());
        Ok(())
    }
}

#[derive(Args, Debug)]
struct InplaneArgs {
    #[command(flatten)]
    fabric: FabricArgs,
    /// Incident polar angles, degrees.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,30,60,75",
        allow_negative_numbers = true
    )]
    theta_i: Vec<f32>,
    /// Azimuths of the plane of incidence from the warp, degrees: one panel column each.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,45,90",
        allow_negative_numbers = true
    )]
    azimuths: Vec<f32>,
    /// Plot the conventional BSDF f = F / cos(theta_i) instead of the projected F.
    #[arg(long)]
    conventional: bool,
    /// Outgoing angles from -90 to 90 degrees.
    #[arg(long, default_value_t = 361)]
    samples: u32,
    #[command(flatten)]
    out: Output,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ProjectionArg {
    /// Lambert azimuthal equal-area: equal pixels, equal solid angles.
    EqualArea,
    /// Polar: radius proportional to the polar angle.
    Polar,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ChannelArg {
    Luminance,
    Red,
    Green,
    Blue,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ScaleArg {
    Linear,
    Log,
}

#[derive(Args, Debug)]
struct LobeArgs {
    #[command(flatten)]
    fabric: FabricArgs,
    /// Fixed incident direction x,y,z in the local frame (u = warp, v = weft, n); the
    /// image is over wo. This is the default view (theta-i 30, phi-i 0 if nothing is given).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true,
          conflicts_with_all = ["theta_i", "phi_i", "wo", "theta_o", "phi_o"])]
    wi: Option<String>,
    /// Fixed incident polar angle, degrees.
    #[arg(long, conflicts_with_all = ["wo", "theta_o", "phi_o"])]
    theta_i: Option<f64>,
    /// Fixed incident azimuth from the warp, degrees.
    #[arg(long, allow_negative_numbers = true, requires = "theta_i")]
    phi_i: Option<f64>,
    /// Fixed outgoing direction x,y,z instead: the image is over wi and its integral is
    /// the directional albedo.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, conflicts_with_all = ["theta_o", "phi_o"])]
    wo: Option<String>,
    /// Fixed outgoing polar angle, degrees (image over wi).
    #[arg(long)]
    theta_o: Option<f64>,
    /// Fixed outgoing azimuth from the warp, degrees.
    #[arg(long, allow_negative_numbers = true, requires = "theta_o")]
    phi_o: Option<f64>,
    /// How the hemisphere is mapped onto the disc.
    #[arg(long, value_enum, default_value = "equal-area")]
    projection: ProjectionArg,
    /// Cells across the image.
    #[arg(long, default_value_t = 128)]
    resolution: u32,
    /// The channel shown.
    #[arg(long, value_enum, default_value = "luminance")]
    channel: ChannelArg,
    /// Colour scale: log over three decades below the maximum (the default: grazing views
    /// are many times brighter than the rest), or linear from 0.
    #[arg(long, value_enum, default_value = "log")]
    scale: ScaleArg,
    /// Top of the colour scale, 1/sr (default: the maximum of the image).
    #[arg(long)]
    max: Option<f64>,
    /// A second fabric, drawn beside the first on the same colour scale.
    #[arg(long, value_name = "KEY|FILE.toml")]
    compare: Option<String>,
    /// With --compare: draw FABRIC minus the second fabric instead.
    #[arg(long, requires = "compare")]
    difference: bool,
    #[command(flatten)]
    out: Output,
}

#[derive(Args, Debug)]
struct AlbedoArgs {
    /// The fabrics: preset keys or fabric files (.toml); repeat the option. Default:
    /// every preset.
    #[arg(long, value_name = "KEY|FILE.toml")]
    fabric: Vec<String>,
    #[command(flatten)]
    overrides: FabricOverrides,
    /// Outgoing azimuths from the warp, degrees (1 to 3).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,90",
        allow_negative_numbers = true
    )]
    azimuths: Vec<f32>,
    /// Outgoing polar angles from 0 to --max-theta.
    #[arg(long, default_value_t = 18)]
    samples: u32,
    /// The largest outgoing polar angle, degrees.
    #[arg(long, default_value_t = 85.0)]
    max_theta: f32,
    /// Integration cells in cos(theta_i); twice as many in phi_i.
    #[arg(long, default_value_t = 128)]
    resolution: u32,
    #[command(flatten)]
    out: Output,
}

#[derive(Args, Debug)]
struct CurveArgs {
    #[command(flatten)]
    fabric: FabricArgs,
    #[command(flatten)]
    out: Output,
}

#[derive(Args, Debug)]
struct TermsArgs {
    #[command(flatten)]
    fabric: FabricArgs,
    /// Incident polar angle, degrees.
    #[arg(long, default_value_t = 30.0)]
    theta_i: f32,
    /// Azimuths of the plane of incidence from the warp, degrees: one panel each.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,90",
        allow_negative_numbers = true
    )]
    azimuths: Vec<f32>,
    /// The channel of the volume and gap terms.
    #[arg(long, value_enum, default_value = "luminance")]
    channel: ChannelArg,
    #[command(flatten)]
    out: Output,
}

#[derive(Args, Debug)]
struct FresnelArgs {
    /// Indices of refraction (default: those of the presets).
    #[arg(long, value_delimiter = ',', default_value = "1.345,1.46,1.539")]
    eta: Vec<f32>,
    #[command(flatten)]
    out: Output,
}

fn channel(c: ChannelArg) -> Channel {
    match c {
        ChannelArg::Luminance => Channel::Luminance,
        ChannelArg::Red => Channel::Red,
        ChannelArg::Green => Channel::Green,
        ChannelArg::Blue => Channel::Blue,
    }
}

/// A fabric from a `KEY|FILE.toml` argument with the overrides applied, and the name its
/// plots show (the key, or the file's stem).
fn load_fabric(arg: &str, overrides: &FabricOverrides) -> Result<(Fabric, String)> {
    let params = weft_fabric::resolve(arg)?;
    let fabric = overrides.build(arg, params)?;
    let name = if arg.ends_with(".toml") {
        Path::new(arg)
            .file_stem()
            .map_or(arg.to_owned(), |s| s.to_string_lossy().into_owned())
    } else {
        arg.to_owned()
    };
    Ok((fabric, name))
}

fn load(args: &FabricArgs) -> Result<(Fabric, String)> {
    load_fabric(&args.fabric, &args.overrides)
}

/// Runs `weft plot`.
pub fn run(args: &PlotArgs) -> Result<()> {
    match &args.kind {
        PlotKind::Inplane(a) => {
            a.out.check("inplane.png", &[&a.fabric.fabric])?;
            let (fabric, name) = load(&a.fabric)?;
            let plot = Inplane {
                fabric: &fabric,
                name,
                theta_i: a.theta_i.clone(),
                azimuths: a.azimuths.clone(),
                conventional: a.conventional,
                samples: a.samples,
            };
            plot.validate()?;
            a.out.write(&plot, "inplane.png", "1200x900")
        }
        PlotKind::Lobe(a) => {
            let compare = a.compare.as_deref().unwrap_or("");
            a.out.check("lobe.png", &[&a.fabric.fabric, compare])?;
            let (fabric, name) = load(&a.fabric)?;
            let second = a
                .compare
                .as_deref()
                .map(|c| load_fabric(c, &a.fabric.overrides))
                .transpose()?;
            let fixed = lobe_direction(a)?;
            let plot = Lobe {
                fabric: (&fabric, name),
                compare: second.as_ref().map(|(f, n)| (f, n.clone())),
                difference: a.difference,
                fixed,
                projection: match a.projection {
                    ProjectionArg::EqualArea => Projection::EqualArea,
                    ProjectionArg::Polar => Projection::Polar,
                },
                resolution: a.resolution,
                channel: channel(a.channel),
                scale: match a.scale {
                    ScaleArg::Linear => Scale::Linear,
                    ScaleArg::Log => Scale::Log,
                },
                max: a.max,
            };
            plot.validate()?;
            let size = if second.is_some() && !a.difference {
                "1100x520"
            } else {
                "640x560"
            };
            a.out.write(&plot, "lobe.png", size)
        }
        PlotKind::Albedo(a) => {
            let files: Vec<&str> = a.fabric.iter().map(String::as_str).collect();
            a.out.check("albedo.png", &files)?;
            let keys: Vec<String> = if a.fabric.is_empty() {
                PRESET_KEYS.iter().map(|k| k.to_string()).collect()
            } else {
                a.fabric.clone()
            };
            let fabrics = keys
                .iter()
                .map(|k| load_fabric(k, &a.overrides))
                .collect::<Result<Vec<_>>>()?;
            let mut plot = AlbedoPlot::new(fabrics.iter().map(|(f, n)| (f, n.clone())).collect());
            plot.azimuths = a.azimuths.clone();
            plot.samples = a.samples;
            plot.max_theta = a.max_theta;
            plot.resolution = (a.resolution, a.resolution.saturating_mul(2));
            plot.validate()?;
            a.out.write(&plot, "albedo.png", "1200x800")
        }
        PlotKind::Curve(a) => {
            a.out.check("curve.png", &[&a.fabric.fabric])?;
            let (fabric, name) = load(&a.fabric)?;
            let plot = CurvePlot::new(&fabric, name);
            a.out.write(&plot, "curve.png", "900x400")
        }
        PlotKind::Terms(a) => {
            a.out.check("terms.png", &[&a.fabric.fabric])?;
            let (fabric, name) = load(&a.fabric)?;
            let mut plot = TermsPlot::new(&fabric, name);
            plot.theta_i = a.theta_i;
            plot.azimuths = a.azimuths.clone();
            plot.channel = channel(a.channel);
            plot.validate()?;
            a.out.write(&plot, "terms.png", "1000x450")
        }
        PlotKind::Fresnel(a) => {
            a.out.check("fresnel.png", &[])?;
            let plot = FresnelPlot {
                etas: a.eta.clone(),
                ..FresnelPlot::default()
            };
            a.out.write(&plot, "fresnel.png", "1000x420")
        }
    }
}

/// The fixed direction of a lobe plot from its options (clap rules out conflicting ones).
fn lobe_direction(a: &LobeArgs) -> Result<Fixed> {
    if let Some(text) = &a.wi {
        return Ok(Fixed::Wi(parse_direction("--wi", text)?));
    }
    if let Some(text) = &a.wo {
        return Ok(Fixed::Wo(parse_direction("--wo", text)?));
    }
    if let Some(theta) = a.theta_o {
        let w =
            direction_from_angles(theta, a.phi_o.unwrap_or(0.0)).context("--theta-o/--phi-o")?;
        return Ok(Fixed::Wo(w));
    }
    if a.phi_o.is_some() {
        bail!("--phi-o needs --theta-o");
    }
    let theta = a.theta_i.unwrap_or(30.0);
    let w = direction_from_angles(theta, a.phi_i.unwrap_or(0.0)).context("--theta-i/--phi-i")?;
    Ok(Fixed::Wi(w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// `weft plot` on its own, for parsing test command lines.
    #[derive(Parser, Debug)]
    struct PlotCli {
        #[command(subcommand)]
        kind: PlotKind,
    }

    fn plot(args: &[&str]) -> Result<()> {
        let cli = PlotCli::try_parse_from(std::iter::once("plot").chain(args.iter().copied()))?;
        run(&PlotArgs { kind: cli.kind })
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("weft-plot-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn path(p: &Path) -> &str {
        p.to_str().unwrap()
    }

    #[test]
    fn every_subcommand_writes_png_and_svg() {
        let small = ["--size", "200x150"];
        let runs: [(&str, Vec<&str>); 7] = [
            (
                "terms",
                vec![
                    "terms",
                    "--fabric",
                    "silk-crepe-de-chine",
                    "--theta-i",
                    "45",
                ],
            ),
            ("fresnel", vec!["fresnel"]),
            (
                "inplane",
                vec!["inplane", "--fabric", "silk-shot", "--samples", "19"],
            ),
            (
                "lobe",
                vec![
                    "lobe",
                    "--fabric",
                    "velvet",
                    "--resolution",
                    "16",
                    "--wi",
                    "0.5,0,0.866",
                ],
            ),
            (
                "compare",
                vec![
                    "lobe",
                    "--fabric",
                    "velvet",
                    "--resolution",
                    "16",
                    "--theta-o",
                    "60",
                    "--compare",
                    "linen-plain",
                    "--difference",
                    "--scale",
                    "linear",
                ],
            ),
            (
                "albedo",
                vec![
                    "albedo",
                    "--fabric",
                    "linen-plain",
                    "--fabric",
                    "velvet",
                    "--resolution",
                    "4",
                    "--samples",
                    "3",
                    "--tangent-samples",
                    "2",
                ],
            ),
            (
                "curve",
                vec!["curve", "--fabric", "polyester-satin-charmeuse-back"],
            ),
        ];
        for (name, args) in runs {
            for ext in ["png", "svg"] {
                let out = scratch(&format!("{name}.{ext}"));
                let mut a = args.clone();
                a.extend(small);
                a.extend(["-o", path(&out)]);
                plot(&a).unwrap_or_else(|e| panic!("{a:?}: {e:#}"));
                let bytes = std::fs::read(&out).unwrap();
                if ext == "png" {
                    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
                } else {
                    let text = String::from_utf8(bytes).unwrap();
                    assert!(
                        text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
                        "{name}"
                    );
                }
            }
        }
    }

    fn error_of(args: &[&str]) -> String {
        match plot(args) {
            Ok(()) => panic!("{args:?} should fail"),
            Err(e) => format!("{e:#}"),
        }
    }

    #[test]
    fn bad_arguments_are_clear_errors() {
        let out = scratch("never.png");
        let o = path(&out);
        let e = error_of(&["curve", "--fabric", "linnen", "-o", o]);
        assert!(
            e.contains("unknown fabric 'linnen'") && e.contains("linen-plain"),
            "{e}"
        );
        let e = error_of(&["lobe", "--fabric", "velvet", "--wi", "1,2", "-o", o]);
        assert!(e.starts_with("--wi: expected a direction x,y,z"), "{e}");
        let e = error_of(&["lobe", "--fabric", "velvet", "--wo", "0,0,-1", "-o", o]);
        assert!(e.contains("below the surface"), "{e}");
        let e = error_of(&["lobe", "--fabric", "velvet", "--theta-i", "100", "-o", o]);
        assert!(e.contains("outside [0, 90] degrees"), "{e}");
        let e = error_of(&["lobe", "--fabric", "velvet", "--resolution", "0", "-o", o]);
        assert!(e.starts_with("resolution: expected 1 to 4096 cells"), "{e}");
        let e = error_of(&["albedo", "--fabric", "velvet", "--resolution", "0", "-o", o]);
        assert!(e.starts_with("resolution:"), "{e}");
        let e = error_of(&["curve", "--fabric", "velvet", "--size", "0x100", "-o", o]);
        assert!(e.starts_with("size: width must be between"), "{e}");
        let e = error_of(&["curve", "--fabric", "velvet", "-o", "plot.jpg"]);
        assert!(
            e.contains("expected a file name ending in .png or .svg"),
            "{e}"
        );
        let e = error_of(&[
            "inplane",
            "--fabric",
            "velvet",
            "--theta-i",
            "30,x",
            "-o",
            o,
        ]);
        assert!(e.contains("invalid value 'x'"), "{e}");
        let e = error_of(&[
            "lobe",
            "--fabric",
            "velvet",
            "--wi",
            "0,0,1",
            "--theta-o",
            "3",
        ]);
        assert!(e.contains("cannot be used with"), "{e}");
        assert!(!out.exists(), "a failed plot wrote a file");
    }
}
