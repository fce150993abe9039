//! `weft weave matrix|show`: the weave matrix of a fabric or a WIF draft, and its layout.

use anyhow::{Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use weft_bsdf::weave::{StretchKind, WeaveMatrix, WeaveParams, WovenFace};
use weft_fabric::{FabricFile, read_wif};

/// `weft weave` subcommands.
#[derive(Subcommand, Debug)]
pub enum WeaveCommand {
    /// Print a weave matrix: N_1 (warp threads, rows), N_2 (weft threads, columns), the
    /// rows (1 = warp over), then any warnings of its WIF draft on stderr.
    Matrix(SourceArgs),
    /// Print the matrix, the warp-over share c, the band widths, each thread set's
    /// visible stretches and the thread colours.
    Show(SourceArgs),
}

/// Which face of a fabric.
#[derive(ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Face {
    /// The front: the matrix W.
    #[default]
    Front,
    /// The back: the complement 1 - W.
    Back,
}

/// Where the matrix comes from: a fabric file with a `[weave]`, or a WIF draft.
#[derive(Args, Debug)]
pub struct SourceArgs {
    /// A fabric file ending in .toml with a [weave] table (docs/weave.md).
    #[arg(
        long,
        value_name = "FILE.toml",
        conflicts_with = "wif",
        required_unless_present = "wif"
    )]
    pub fabric: Option<String>,
    /// A WIF weaving draft (its colours are always read and checked).
    #[arg(long, value_name = "FILE.wif")]
    pub wif: Option<String>,
    /// The face of the fabric: the back sees the complement 1 - W.
    #[arg(long, value_enum, default_value_t = Face::Front, requires = "fabric")]
    pub face: Face,
}

/// Runs a `weft weave` subcommand.
pub fn run(command: WeaveCommand) -> Result<()> {
    let (args, show) = match &command {
        WeaveCommand::Matrix(a) => (a, false),
        WeaveCommand::Show(a) => (a, true),
    };
    let mut out = String::new();
    if let Some(path) = &args.wif {
        let bytes = weft_fabric::read_bytes(
            std::path::Path::new(path),
            weft_fabric::MAX_WIF_BYTES as u64,
            "a WIF draft",
        )
        .map_err(|problem| anyhow::anyhow!("the draft {path} {problem}"))?;
        let draft = read_wif(&bytes, path, true)?;
        print_matrix(&mut out, &draft.matrix);
        if show {
            out += &format!("c = {:.9}\n", draft.matrix.warp_share());
            if let Some(colors) = &draft.colors {
                for (name, list) in ["warp", "weft"].iter().zip(colors) {
                    out += &format!("{name} colours (sRGB-encoded):\n");
                    for (t, c) in list.iter().enumerate() {
                        match c {
                            Some(c) => {
                                out +=
                                    &format!("  {}: {:.7}, {:.7}, {:.7}\n", t + 1, c[0], c[1], c[2])
                            }
                            None => out += &format!("  {}: none\n", t + 1),
                        }
                    }
                }
            }
        }
        print!("{out}");
        for w in &draft.warnings {
            eprintln!("{w}");
        }
        return Ok(());
    }
    let Some(path) = &args.fabric else {
        bail!("give --fabric FILE.toml or --wif FILE.wif");
    };
    if !path.ends_with(".toml") {
        bail!(
            "--fabric takes a fabric file ending in .toml with a [weave] table; the presets have no weave"
        );
    }
    let file: FabricFile = weft_fabric::load_file(path)?;
    let Some(weave) = &file.weave else {
        bail!("{path}: the fabric has no [weave] table");
    };
    let back = args.face == Face::Back;
    let matrix = if back {
        weave.matrix.complement()
    } else {
        weave.matrix.clone()
    };
    print_matrix(&mut out, &matrix);
    if show {
        show_layout(&mut out, &file, weave, back)?;
    }
    print!("{out}");
    for w in &file.warnings {
        eprintln!("{w}");
    }
    Ok(())
}

fn print_matrix(out: &mut String, m: &WeaveMatrix) {
    *out += &format!("N_1 = {}\nN_2 = {}\n", m.rows(), m.cols());
    for row in m.row_strings() {
        *out += &row;
        out.push('\n');
    }
}

fn show_layout(out: &mut String, file: &FabricFile, weave: &WeaveParams, back: bool) -> Result<()> {
    let face = WovenFace::new(&file.params, weave, back, None)?;
    let layout = face.layout();
    *out += &format!("c = {:.9}\n", layout.c);
    *out += &format!(
        "widths = {:.9}, {:.9}\n",
        layout.lambda[0], layout.lambda[1]
    );
    for (set, name) in ["warp", "weft"].iter().enumerate() {
        let stretches = &layout.stretches[set];
        *out += &format!("{name} stretches: {}\n", stretches.len());
        for s in stretches {
            let kind = match s.kind {
                StretchKind::Over => "over",
                StretchKind::Under => "under",
                StretchKind::Closed => "closed",
            };
            *out += &format!(
                "  thread {} {kind} from {:.6} length {:.6}\n",
                s.thread, s.start, s.length
            );
        }
    }
    if weave.colors.is_some() {
        for (set, name) in ["warp", "weft"].iter().enumerate() {
            *out += &format!("{name} albedos (linear):\n");
            for t in 0..layout.n[set] {
                let a = face.thread_albedo(set, t);
                *out += &format!("  {}: {:.7}, {:.7}, {:.7}\n", t + 1, a.x, a.y, a.z);
            }
        }
    }
    Ok(())
}
