//! The `weft` command line.

/// `eprintln!` that never panics (see [`stderr`]): a closed or full stderr loses the
/// message, not the run.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::stderr::line(&format!($($arg)*))
    };
}

mod bsdf;
mod exposure;
mod files;
mod fit;
mod gallery;
mod help;
mod merge;
mod plot;
mod render;
mod stderr;
mod stdout;
mod weave;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// weft: render woven cloth with the microcylinder model.
#[derive(Parser, Debug)]
#[command(name = "weft", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inspect and evaluate the cloth BSDF: presets, fabric files, F(wi, wo), albedo.
    #[command(subcommand)]
    Bsdf(bsdf::BsdfCommand),
    /// Render a scene (default: the built-in scene of the six fabric presets).
    Render(render::RenderArgs),
    /// Plot the BSDF: in-plane slices, lobe images, albedo, tangent curves (PNG or SVG).
    Plot(plot::PlotArgs),
    /// Render each fabric on the same cloth under the same lights: a labelled contact sheet.
    Gallery(gallery::GalleryArgs),
    /// Merge parts rendered apart (tiles, crops, batches of samples) into one EXR.
    Merge(merge::MergeArgs),
    /// Fit fabric parameters to BSDF measurements (CSV), or synthesise measurements.
    Fit(fit::FitArgs),
    /// Inspect a fabric's weave: its matrix (from a fabric file or a WIF draft) and layout.
    #[command(subcommand)]
    Weave(weave::WeaveCommand),
}

/// Runs the command; an error is printed with its chain of causes and exits with 1.
fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader of stdout went away (`weft bsdf presets | head -1`): nobody wants the rest.
        Err(error) if stdout::is_broken_pipe(&error) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            say!("error: {}", stderr::report(&error));
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    let matches = help::with_command_list(Cli::command()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match cli.command {
        Some(Command::Bsdf(command)) => bsdf::run(command),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Plot(args)) => plot::run(&args),
        Some(Command::Gallery(args)) => gallery::run(&args),
        Some(Command::Fit(args)) => fit::run(&args),
        Some(Command::Merge(args)) => merge::run(&args),
        Some(Command::Weave(command)) => weave::run(command),
        // No subcommand: render the default scene.
        None => render::run(&render::RenderArgs::default_cli()),
    }
}
