//! `weft bsdf eval`: F(wi, wo) for direction pairs streamed as CSV.
//!
//! Lines are read in blocks of [`BLOCK`]; each block is parsed, evaluated and formatted in
//! parallel chunks and written in input order, so memory stays bounded for any input
//! length. Only splitting the input into lines is sequential.

use std::io::{self, BufRead, BufWriter, Read, Write};
use std::ops::Range;

use anyhow::{Context, Result, bail};
use clap::Args;
use rayon::prelude::*;
use weft_bsdf::{Fabric, Rgb, Vec3};

use crate::bsdf::direction::normalise;
use crate::bsdf::fabric::FabricArgs;
use crate::bsdf::line_limit::LineLimited;
use crate::bsdf::number::Sig9;

/// Arguments of `weft bsdf eval`.
#[derive(Args, Debug)]
#[command(
    after_help = "Input (stdin): CSV with the header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z, one \
direction pair per row in the local frame (u, v, n) = (warp, weft, normal); wi points to the \
light, wo to the viewer; vectors are normalised on read; a line may hold at most 65536 \
bytes.\n\
Output (stdout): CSV with the header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b: the normalised \
vectors and F (linear RGB, the projected BSDF, which already contains the cosine), each with \
9 significant digits.\n\
A malformed row (wrong column count, not a number, NaN or infinite, a zero vector) stops \
the run with an error naming its line; the rows before it are written, it is not, and the \
exit code is non-zero."
)]
pub struct EvalArgs {
    #[command(flatten)]
    pub fabric: FabricArgs,
}

/// The input header, and the names of its columns in errors.
pub const INPUT_COLUMNS: [&str; 6] = ["wi_x", "wi_y", "wi_z", "wo_x", "wo_y", "wo_z"];

/// The output header.
pub const OUTPUT_HEADER: &str = "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b";

/// Rows read, then evaluated and written together: large enough to spread over the
/// cores, small enough to keep memory flat (a few hundred bytes a row).
const BLOCK: usize = 8192;

/// Rows one task evaluates and formats.
const CHUNK: usize = 512;

/// Runs `weft bsdf eval` on stdin and stdout.
pub fn run(args: &EvalArgs) -> Result<()> {
    let fabric = args.fabric.build()?;
    let stdout = io::stdout().lock();
    let output = BufWriter::with_capacity(1 << 16, stdout);
    match eval_csv(&fabric, io::stdin().lock(), output) {
        Ok(_) => Ok(()),
        // The reader went away (`weft bsdf eval ... | head`): nobody wants the rest.
        Err(e) if is_broken_pipe(&e) => Ok(()),
        Err(e) => Err(e),
    }
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .filter_map(|cause| cause.downcast_ref::<io::Error>())
        .any(|e| e.kind() == io::ErrorKind::BrokenPipe)
}

/// Reads direction pairs as CSV from `input` and writes them with F to `output`; returns
/// the number of rows. On a malformed row the rows before it are written and flushed and
/// the error names the row's line.
///
/// The input is plain CSV of numbers: fields are split at commas and trimmed, blank lines
/// are skipped (and counted), `\r\n` line ends are accepted; quoted fields are not.
pub fn eval_csv(fabric: &Fabric, input: impl Read, mut output: impl Write) -> Result<u64> {
    let mut lines = Lines::new(input);

    // The header.
    let Some((line, header)) = lines.next_line().context("reading stdin")? else {
        bail!(
            "stdin is empty: expected CSV with the header {}",
            INPUT_COLUMNS.join(",")
        );
    };
    let names: Vec<&[u8]> = fields(header).collect();
    if names != INPUT_COLUMNS.map(str::as_bytes) {
        bail!(
            "stdin line {line}: expected the header {}, got '{}'",
            INPUT_COLUMNS.join(","),
            String::from_utf8_lossy(header).trim(),
        );
    }
    writeln!(output, "{OUTPUT_HEADER}").context("writing stdout")?;

    // A block of raw lines (their bytes, and each line's number and range), parsed,
    // evaluated and formatted in parallel chunks, then written in order.
    let mut bytes: Vec<u8> = Vec::with_capacity(BLOCK * 64);
    let mut rows_of_block: Vec<(u64, Range<usize>)> = Vec::with_capacity(BLOCK);
    let mut chunks: Vec<Chunk> = Vec::with_capacity(BLOCK / CHUNK + 1);
    let mut rows = 0u64;
    loop {
        bytes.clear();
        rows_of_block.clear();
        let mut read_error = None;
        let mut at_end = false;
        while rows_of_block.len() < BLOCK {
            match lines.next_line() {
                Ok(Some((line, text))) => {
                    let start = bytes.len();
                    bytes.extend_from_slice(text);
                    rows_of_block.push((line, start..bytes.len()));
                }
                Ok(None) => {
                    at_end = true;
                    break;
                }
                Err(e) => {
                    read_error = Some(anyhow::Error::new(e).context("reading stdin"));
                    break;
                }
            }
        }
        rows_of_block
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut out = Chunk {
                    text: Vec::with_capacity(chunk.len() * 112),
                    rows: 0,
                    error: None,
                };
                for (line, range) in chunk {
                    match parse_row(&bytes[range.clone()]) {
                        Ok((wi, wo)) => {
                            write_row(&mut out.text, wi, wo, fabric.eval(wi, wo));
                            out.rows += 1;
                        }
                        Err(message) => {
                            out.error = Some(format!("stdin line {line}: {message}"));
                            break;
                        }
                    }
                }
                out
            })
            .collect_into_vec(&mut chunks);
        // Write in order up to the first malformed row.
        for chunk in &chunks {
            output.write_all(&chunk.text).context("writing stdout")?;
            rows += chunk.rows;
            if let Some(error) = &chunk.error {
                output.flush().context("writing stdout")?;
                bail!("{error}");
            }
        }
        if let Some(error) = read_error {
            output.flush().context("writing stdout")?;
            return Err(error);
        }
        if at_end {
            output.flush().context("writing stdout")?;
            return Ok(rows);
        }
    }
}

/// The output of one chunk of rows: their text up to the first malformed row, and its error.
struct Chunk {
    text: Vec<u8>,
    rows: u64,
    error: Option<String>,
}

/// One output row.
fn write_row(text: &mut Vec<u8>, wi: Vec3, wo: Vec3, f: Rgb) {
    // Writing to a Vec cannot fail.
    let _ = writeln!(
        text,
        "{},{},{},{},{},{},{},{},{}",
        Sig9(wi.x),
        Sig9(wi.y),
        Sig9(wi.z),
        Sig9(wo.x),
        Sig9(wo.y),
        Sig9(wo.z),
        Sig9(f.x),
        Sig9(f.y),
        Sig9(f.z)
    );
}

/// The non-blank lines of a byte stream with their 1-based line numbers, read into one
/// reused buffer.
struct Lines<R> {
    reader: LineLimited<io::BufReader<R>>,
    buffer: Vec<u8>,
    line: u64,
}

impl<R: Read> Lines<R> {
    fn new(input: R) -> Self {
        Lines {
            reader: LineLimited::new(io::BufReader::with_capacity(1 << 16, input)),
            buffer: Vec::with_capacity(256),
            line: 0,
        }
    }

    /// The next line that is not blank, without its line end.
    fn next_line(&mut self) -> io::Result<Option<(u64, &[u8])>> {
        loop {
            self.buffer.clear();
            if self.reader.read_until(b'\n', &mut self.buffer)? == 0 {
                return Ok(None);
            }
            self.line += 1;
            if !self.buffer.trim_ascii().is_empty() {
                let text = self.buffer.trim_ascii_end();
                return Ok(Some((self.line, text)));
            }
        }
    }
}

/// The comma-separated fields of a line, trimmed.
fn fields(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| b == b',').map(<[u8]>::trim_ascii)
}

/// Six finite numbers making two non-zero vectors, normalised.
fn parse_row(line: &[u8]) -> Result<(Vec3, Vec3), String> {
    let count = fields(line).count();
    if count != 6 {
        return Err(format!(
            "expected 6 columns ({}), got {count}",
            INPUT_COLUMNS.join(","),
        ));
    }
    let mut x = [0.0f64; 6];
    for (k, field) in fields(line).enumerate() {
        let text = std::str::from_utf8(field).unwrap_or("");
        let value: f64 = text.parse().map_err(|_| {
            format!(
                "column {} ({}): '{}' is not a number",
                k + 1,
                INPUT_COLUMNS[k],
                String::from_utf8_lossy(field)
            )
        })?;
        if !value.is_finite() {
            return Err(format!(
                "column {} ({}): '{}' is not finite; expected a finite number",
                k + 1,
                INPUT_COLUMNS[k],
                text
            ));
        }
        x[k] = value;
    }
    let wi = normalise([x[0], x[1], x[2]]).ok_or("wi is the zero vector; expected a direction")?;
    let wo = normalise([x[3], x[4], x[5]]).ok_or("wo is the zero vector; expected a direction")?;
    Ok((wi, wo))
}
