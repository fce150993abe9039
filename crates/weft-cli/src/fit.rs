//! `weft fit`: fit fabric parameters to BSDF measurements, or synthesise measurements
//! (the library is `weft-fit`; the guide is docs/fitting.md).

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

use crate::files::{Role, check_outputs};
use weft_fit::{Dataset, FitOptions, Loss, ParamSpace, Quantity, space};

/// Arguments of `weft fit`.
#[derive(Args, Debug)]
#[command(after_help = FIT_HELP)]
pub struct FitArgs {
    /// Measurement file: CSV with header theta_i,phi_i,theta_o,phi_o,r,g,b[,weight],
    /// angles in degrees, '#' comments.
    #[arg(value_name = "DATA.csv", required_unless_present = "synthesize")]
    data: Option<PathBuf>,
    /// Starting fabric: a preset key or a fabric file (.toml). Fixed parameters keep its values.
    #[arg(
        long,
        value_name = "KEY|FILE.toml",
        required_unless_present = "synthesize"
    )]
    init: Option<String>,
    /// Comma-separated parameters to fit (default: albedo, kd, gamma_s and gamma_v of both
    /// sets). Names: SET.eta, SET.albedo.r|g|b, SET.albedo, SET.kd, SET.gamma_s,
    /// SET.gamma_v, SET.coverage, SET.offset_scale with SET = warp|weft, a name
    /// without SET for both sets, or SET alone for all of a set.
    #[arg(long, value_name = "LIST")]
    free: Option<String>,
    /// Comma-separated parameters to hold at their starting values (removed from the free list).
    #[arg(long, value_name = "LIST")]
    fix: Option<String>,
    /// Output: the fitted fabric file (fit), or the measurement file (--synthesize).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Also draw measured against fitted values to this PNG.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Residual measure.
    #[arg(long, value_enum, default_value_t = LossArg::Relative)]
    loss: LossArg,
    /// What the values are: the conventional BSDF f in 1/sr, or the projected F = f cos(theta_i).
    #[arg(long, value_enum, default_value_t = QuantityArg::Conventional)]
    quantity: QuantityArg,
    /// Number of starts: the given one and deterministic perturbations of it.
    #[arg(long, default_value_t = 4)]
    starts: usize,
    /// Most solver iterations per start and round.
    #[arg(long, default_value_t = 100)]
    max_iterations: usize,
    /// Instead of fitting: write synthetic measurements of this fabric (KEY|FILE.toml) to -o.
    #[arg(long, value_name = "KEY|FILE.toml", conflicts_with_all = ["data", "init", "free", "fix", "plot"])]
    synthesize: Option<String>,
    /// Multiplicative noise of --synthesize: each value times 1 + noise z, z standard normal.
    #[arg(long, default_value_t = 0.05, requires = "synthesize")]
    noise: f64,
    /// Seed of the synthetic noise (--synthesize) or of the restart perturbations (fit).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Angular step of the synthetic pattern in degrees (5: 1014 points, 2.5: 2010).
    #[arg(long, default_value_t = 5.0, requires = "synthesize")]
    step: f64,
}

const FIT_HELP: &str = "\
Examples:
  weft fit --synthesize silk-shot --noise 0.05 --seed 7 -o data.csv
  weft fit data.csv --init silk-shot --fix weft.kd -o fitted.toml --plot fit.png

Parameters stay in their ranges (eta [1.01, 3], albedo and kd [0, 1], lobe widths
[0.1, 90] degrees, coverage [0, 1] with warp + weft <= 1, offset scales up to
90 / max |offset|); one that the data push out of range stops at its bound and the
report says so. See docs/fitting.md.";

#[derive(Debug, Clone, Copy, ValueEnum)]
enum LossArg {
    /// (model - measured) / measured, reweighted with the model: every point counts alike.
    Relative,
    /// model - measured: bright highlights dominate.
    Absolute,
    /// Relative, through Huber's function (threshold 10%): robust to outliers.
    Huber,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum QuantityArg {
    /// The conventional BSDF f in 1/sr (what gonioreflectometers report).
    Conventional,
    /// The projected BSDF F = f cos(theta_i).
    Projected,
}

/// Runs `weft fit`.
pub fn run(args: &FitArgs) -> Result<()> {
    let quantity = match args.quantity {
        QuantityArg::Conventional => Quantity::Conventional,
        QuantityArg::Projected => Quantity::Projected,
    };
    if let Some(key) = &args.synthesize {
        return synthesize(args, key, quantity);
    }
    let (Some(data_path), Some(init)) = (&args.data, &args.init) else {
        bail!("weft fit needs DATA.csv and --init KEY|FILE.toml (or --synthesize)");
    };
    // Every output checked against the inputs and for a place to go before the fit, which
    // can take minutes.
    let mut inputs = vec![Role::new("the measurement file", data_path.as_path())];
    inputs.extend(fabric_file("the starting fabric (--init)", init));
    let mut outputs = Vec::new();
    if let Some(path) = &args.output {
        outputs.push(Role::new("the fitted fabric (-o)", path.as_path()));
    }
    if let Some(path) = &args.plot {
        outputs.push(Role::new("the plot (--plot)", path.as_path()));
    }
    check_outputs(&inputs, &outputs)?;
    let data = Dataset::load(data_path, quantity)?;
    // A woven --init keeps its [weave] and transmission in the fitted file: the fit is of
    // the far field, which a weave leaves as it is (weave spec 0).
    let init_file = weft_fabric::resolve_file(init).context("--init")?;
    for warning in &init_file.warnings {
        say!("warning: {warning}");
    }
    if init_file.weave.as_ref().is_some_and(|w| w.colors.is_some()) {
        say!(
            "warning: --init {init}: the weave's WIF thread colours are left out of the fit, \
             which fits the threads' own albedos; the fitted file keeps the colours, so its \
             far field differs from the fitted one (set wif_colors = false to fit what renders)"
        );
    }
    let start = init_file.params.clone();
    let mut free = match &args.free {
        Some(list) => space::parse_list(list).context("--free")?,
        None => space::default_free(&start),
    };
    if let Some(list) = &args.fix {
        let fixed = space::parse_list(list).context("--fix")?;
        free.retain(|p| !fixed.contains(p));
    }
    let space = ParamSpace::new(start, free)?;
    let options = FitOptions {
        loss: match args.loss {
            LossArg::Relative => Loss::Relative,
            LossArg::Absolute => Loss::Absolute,
            LossArg::Huber => Loss::Huber,
        },
        starts: args.starts,
        seed: args.seed,
        settings: weft_fit::lm::Settings {
            max_iterations: args.max_iterations,
            ..Default::default()
        },
        ..FitOptions::default()
    };
    options.check()?;
    let report = weft_fit::fit(&data, &space, &options)
        .with_context(|| format!("fitting {}", data_path.display()))?;
    // Files first, so a closed or full stdout cannot cost the user the fitted file.
    let fitted = weft_fabric::FabricFile {
        params: report.params.clone(),
        ..init_file
    };
    if fitted.is_woven() {
        // The fitted coverages must still give the back the front's holes, and so on.
        let p = &fitted.params;
        weft_bsdf::weave::WovenCloth::new(p, p, fitted.weave.as_ref(), fitted.transmission, 0.0)
            .context("the fitted fabric with the weave of --init")?;
    }
    let toml = weft_fabric::file_to_toml(&fitted);
    if let Some(path) = &args.output {
        weft_render::write_atomic(path, toml.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        say!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        weft_fit::plot_fit(path, &data, &report.params)?;
        say!("wrote {}", path.display());
    }
    let mut text = report.to_string();
    if args.output.is_none() {
        text += &format!("\n# fitted fabric (give -o FILE.toml to write it)\n{toml}\n");
    }
    crate::stdout::print(&text)
}

/// `arg` (a preset key or a fabric file) in the role `role` when it names a file.
fn fabric_file<'a>(role: &str, arg: &'a str) -> Option<Role<'a>> {
    arg.ends_with(".toml")
        .then(|| Role::new(role, Path::new(arg)))
}

fn synthesize(args: &FitArgs, key: &str, quantity: Quantity) -> Result<()> {
    let Some(path) = &args.output else {
        bail!("--synthesize needs -o DATA.csv");
    };
    let pattern = weft_fit::gonio_pattern(args.step)?;
    let inputs: Vec<_> = fabric_file("the fabric (--synthesize)", key)
        .into_iter()
        .collect();
    check_outputs(
        &inputs,
        &[Role::new("the measurement file (-o)", path.as_path())],
    )?;
    let params = weft_fabric::resolve(key).context("--synthesize")?;
    let data = weft_fit::synthesize(&params, &pattern, quantity, args.noise, args.seed)?;
    let what = match quantity {
        Quantity::Conventional => "conventional BSDF f (1/sr)",
        Quantity::Projected => "projected BSDF F = f cos(theta_i)",
    };
    let comment = format!(
        "synthetic gonioreflectometer measurements of {key} by weft fit --synthesize\n\
         {n} direction pairs (in-plane and out-of-plane sweeps, step {step} degrees), \
         multiplicative noise {noise}, seed {seed}\nvalues: {what}",
        n = pattern.len(),
        step = args.step,
        noise = args.noise,
        seed = args.seed,
    );
    data.save(path, &comment)?;
    say!(
        "wrote {} ({} measurements)",
        path.display(),
        data.points.len()
    );
    Ok(())
}
