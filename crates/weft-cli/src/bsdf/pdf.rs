//! `weft bsdf pdf`: the sampler's density `Fabric::pdf` for direction pairs read in the
//! format of `weft bsdf eval`.

use std::io::{self, BufRead, BufWriter, Write};

use crate::bsdf::columns::{Columns, Row, parse_row};
use crate::bsdf::eval::write_footprint;
use crate::bsdf::fabric::FabricArgs;
use crate::bsdf::line_limit::LineLimited;
use crate::bsdf::number::Sig9;
use anyhow::{Context, Result, bail};
use clap::Args;

/// Arguments of `weft bsdf pdf`.
#[derive(Args, Debug)]
#[command(
    after_help = "Input (stdin): CSV with the header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z, as for \
`weft bsdf eval`, optionally followed by u,v and then dudx,dvdx,dudy,dvdy for a fabric \
with a [weave]; vectors are normalised on read.\n\
Output (stdout): CSV with the input's header and pdf: the normalised vectors, the other \
columns as read, and the density in solid angle (1/sr) with which `weft bsdf sample` draws \
wi for wo (0 when either is below the surface; for a fabric with a transmission, the \
density of reflection samples, which is 1 - P_T times the reflection sampler's).\n\
A malformed row stops the run with an error naming its line; the rows before it are written."
)]
pub struct PdfArgs {
    #[command(flatten)]
    pub fabric: FabricArgs,
}

/// Runs `weft bsdf pdf` on stdin and stdout.
pub fn run(args: &PdfArgs) -> Result<()> {
    let model = args.fabric.model()?;
    let out = BufWriter::with_capacity(1 << 16, io::stdout().lock());
    pdf_csv(LineLimited::new(io::stdin().lock()), out, |row| {
        model.pdf(row.wi, row.wo, row.footprint.as_ref())
    })?;
    Ok(())
}

/// Reads direction pairs from `input`, writes them with `pdf(wi, wo)`; returns the row
/// count. A malformed row: the rows before it are written and the error names its line.
fn pdf_csv(input: impl BufRead, mut output: impl Write, pdf: impl Fn(&Row) -> f32) -> Result<u64> {
    let mut lines = input.lines().enumerate().filter(|(_, l)| {
        // Blank lines are skipped (and counted); read errors are kept.
        l.as_ref().map_or(true, |l| !l.trim().is_empty())
    });
    let Some((index, header)) = lines.next() else {
        bail!(
            "stdin is empty: expected CSV with the header {}",
            Columns::Directions.header()
        );
    };
    let header = header.context("reading stdin")?;
    let columns = Columns::from_header(header.trim_end().as_bytes())
        .map_err(|e| anyhow::anyhow!("stdin line {}: {e}", index + 1))?;
    writeln!(output, "{},pdf", columns.header()).context("writing stdout")?;
    let mut text = Vec::with_capacity(256);
    let mut rows = 0u64;
    for (index, line) in lines {
        let line = line.context("reading stdin")?;
        let row = parse_row(line.trim_end().as_bytes(), columns).map_err(|message| {
            // Keep what was written so far.
            let _ = output.flush();
            anyhow::anyhow!("stdin line {}: {message}", index + 1)
        })?;
        let (wi, wo) = (row.wi, row.wo);
        text.clear();
        // Writing to a Vec cannot fail.
        let _ = write!(
            text,
            "{},{},{},{},{},{}",
            Sig9(wi.x),
            Sig9(wi.y),
            Sig9(wi.z),
            Sig9(wo.x),
            Sig9(wo.y),
            Sig9(wo.z),
        );
        write_footprint(&mut text, &row, columns);
        let _ = writeln!(text, ",{}", Sig9(pdf(&row)));
        output.write_all(&text).context("writing stdout")?;
        rows += 1;
    }
    output.flush().context("writing stdout")?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(input: &str) -> (Result<u64>, String) {
        let mut out = Vec::new();
        let result = pdf_csv(input.as_bytes(), &mut out, |r| r.wi.z + 10.0 * r.wo.z);
        (result, String::from_utf8(out).unwrap())
    }

    #[test]
    fn pdf_csv_writes_a_row_per_pair() {
        let (result, out) = run("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z\n0,0,2,0,0,1\n\n3,0,4,0,1,0\n");
        assert_eq!(result.unwrap(), 2);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines[0], "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,pdf");
        assert!(
            lines[1].starts_with("0.00000000,0.00000000,1.00000000,"),
            "{}",
            lines[1]
        );
        assert!(lines[1].ends_with(",11.0000000"), "{}", lines[1]);
        assert!(lines[2].ends_with(",0.800000012"), "{}", lines[2]);
    }

    #[test]
    fn pdf_csv_errors_name_the_line() {
        let (result, out) = run("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z\n0,0,1,0,0,1\n0,0,1,0,x,1\n");
        let message = format!("{:#}", result.unwrap_err());
        assert!(
            message.contains("stdin line 3") && message.contains("column 5 (wo_y)"),
            "{message}"
        );
        assert_eq!(out.lines().count(), 2, "the good row is written: {out}");
        let (result, _) = run("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z\n\n0,0,1,0,0\n");
        let message = format!("{:#}", result.unwrap_err());
        assert!(
            message.contains("stdin line 3") && message.contains("6 columns"),
            "{message}"
        );
        let (result, _) = run("a,b\n");
        assert!(format!("{:#}", result.unwrap_err()).contains("stdin line 1: expected the header"));
        let (result, _) = run("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z\n0,0,0,0,0,1\n");
        assert!(format!("{:#}", result.unwrap_err()).contains("wi is the zero vector"));
        let (result, _) = run("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z\n0,0,1,0,0,inf\n");
        assert!(format!("{:#}", result.unwrap_err()).contains("not finite"));
        assert!(run("").0.is_err());
    }
}
