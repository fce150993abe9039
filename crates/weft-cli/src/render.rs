//! `weft render`: render a scene file or the built-in default scene to PNG and EXR.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use weft_render::default_scene::{default_scene, default_settings};
use weft_render::{Output, Strategy, ToneMap, render};

/// Arguments of `weft render`.
#[derive(Args, Debug, Default)]
pub struct RenderArgs {
    /// Scene file (Mitsuba 3 XML subset, docs/scene-format.md); without it the built-in scene of the six presets is rendered.
    pub scene: Option<PathBuf>,
    /// Set a scene parameter `$NAME` (overrides the file's <default>); repeatable.
    #[arg(short = 'D', value_name = "NAME=VALUE", value_parser = weft_scene::parse_define)]
    pub define: Vec<(String, String)>,
    /// Output PNG path; the linear EXR goes next to it with the extension .exr.
    #[arg(short, long, default_value = "weft.png")]
    pub output: PathBuf,
    /// Samples per pixel.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed of the random streams (default: the scene file's sampler seed, else 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// Longest path in bounces.
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// Exposure of the PNG in stops.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Tone map of the PNG: clamp, reinhard or aces.
    #[arg(long, default_value = "aces")]
    pub tonemap: ToneMap,
    /// What to render (default: the scene file's integrator, else radiance).
    #[arg(long, value_enum)]
    pub output_kind: Option<OutputKind>,
    /// Direct-light estimator.
    #[arg(long, value_enum, default_value_t = StrategyKind::Mis)]
    pub strategy: StrategyKind,
    /// Write only the PNG.
    #[arg(long)]
    pub no_exr: bool,
}

/// Render output selectable on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Default)]
pub enum OutputKind {
    /// Radiance.
    #[default]
    Radiance,
    /// First-hit albedo.
    Albedo,
    /// Shading normals.
    Normal,
    /// Thread direction u.
    Thread,
    /// Texture coordinates.
    Uv,
}

/// Direct-light strategy selectable on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Default)]
pub enum StrategyKind {
    /// Multiple importance sampling.
    #[default]
    Mis,
    /// BSDF sampling only.
    Bsdf,
    /// Light sampling only.
    Light,
}

fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in '{s}'"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in '{s}'"))?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!(
            "resolution '{s}' must be between 1x1 and 16384x16384"
        ));
    }
    Ok((w, h))
}

/// Run `weft render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    // A scene file brings its own settings; the flags below override them.
    let loaded = args
        .scene
        .as_deref()
        .map(|p| load_scene_file(p, args))
        .transpose()?;
    let mut settings = loaded
        .as_ref()
        .map_or_else(default_settings, |l| l.settings.clone());
    if let Some(spp) = args.spp {
        if spp == 0 {
            bail!("--spp must be at least 1");
        }
        settings.spp = spp;
    }
    if let Some(r) = args.resolution {
        settings.resolution = r;
    }
    if let Some(d) = args.max_depth {
        settings.max_depth = d;
    }
    if let Some(t) = args.threads {
        if t == 0 {
            bail!("--threads must be at least 1");
        }
        settings.threads = Some(t);
    }
    if let Some(seed) = args.seed {
        settings.seed = seed;
    }
    if let Some(kind) = args.output_kind {
        settings.output = match kind {
            OutputKind::Radiance => Output::Radiance,
            OutputKind::Albedo => Output::Albedo,
            OutputKind::Normal => Output::Normal,
            OutputKind::Thread => Output::ThreadDirection,
            OutputKind::Uv => Output::Uv,
        };
    }
    settings.strategy = match args.strategy {
        StrategyKind::Mis => Strategy::Mis,
        StrategyKind::Bsdf => Strategy::BsdfOnly,
        StrategyKind::Light => Strategy::LightOnly,
    };

    let t0 = std::time::Instant::now();
    let scene = match loaded {
        Some(l) => l.scene,
        None => default_scene().context("building the default scene")?,
    };
    let build = t0.elapsed();
    let (w, h) = settings.resolution;
    let name = args.scene.as_deref().map_or_else(
        || "the default scene".to_owned(),
        |p| p.display().to_string(),
    );
    eprintln!(
        "weft: {name}, {} triangles (BVH {:.2?}, scene {:.2?}), {w}x{h}, {} spp",
        scene.triangle_count(),
        scene.bvh.build_time,
        build,
        settings.spp
    );

    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {percent:>3}% tiles {pos}/{len} {elapsed} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    let (image, stats) = render(&scene, &settings, &|done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })
    .context("rendering")?;
    bar.finish_and_clear();

    write_outputs(&image, args)?;
    let secs = stats.time.as_secs_f64();
    eprintln!(
        "weft: {:.2} s, {:.3} M samples/s, {:.2} M rays/s, {} rays, {} dropped samples",
        secs,
        stats.samples_per_second() / 1e6,
        stats.rays_per_second() / 1e6,
        stats.rays,
        stats.dropped
    );
    Ok(())
}

/// Load a scene file, print its warnings, and apply `--resolution` to its camera.
fn load_scene_file(path: &Path, args: &RenderArgs) -> Result<weft_scene::LoadedScene> {
    let options = weft_scene::LoadOptions {
        defines: args.define.clone(),
    };
    let mut loaded = weft_scene::load_file(path, &options)
        .with_context(|| format!("loading the scene {}", path.display()))?;
    for w in &loaded.warnings {
        eprintln!("weft: warning: {w}");
    }
    if let Some(r) = args.resolution {
        loaded.set_resolution(r);
    }
    Ok(loaded)
}

fn write_outputs(image: &weft_render::Image, args: &RenderArgs) -> Result<()> {
    let out = &args.output;
    let is_exr = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    let png: PathBuf = if is_exr {
        out.with_extension("png")
    } else {
        out.clone()
    };
    let exr: PathBuf = out.with_extension("exr");
    if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !Path::new(dir).is_dir() {
            bail!("output directory {} does not exist", dir.display());
        }
    }
    image
        .write_png(&png, args.exposure, args.tonemap)
        .with_context(|| format!("writing {}", png.display()))?;
    eprintln!("weft: wrote {}", png.display());
    if !args.no_exr {
        image
            .write_exr(&exr)
            .with_context(|| format!("writing {}", exr.display()))?;
        eprintln!("weft: wrote {}", exr.display());
    }
    Ok(())
}

impl RenderArgs {
    /// The arguments `weft render` gets with no flags.
    pub fn default_cli() -> RenderArgs {
        RenderArgs {
            output: PathBuf::from("weft.png"),
            tonemap: ToneMap::Aces,
            ..Default::default()
        }
    }
}
