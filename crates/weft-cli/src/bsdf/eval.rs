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
use weft_bsdf::Rgb;

use crate::bsdf::columns::{Columns, Row, parse_row};
use crate::bsdf::fabric::FabricArgs;
use crate::bsdf::line_limit::LineLimited;
use crate::bsdf::model::Model;
use crate::bsdf::number::Sig9;

/// Arguments of `weft bsdf eval`.
#[derive(Args, Debug)]
#[command(
    after_help = "Input (stdin): CSV with the header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z, one \
direction pair per row in the local frame (u, v, n) = (warp, weft, normal); wi points to the \
light, wo to the viewer; vectors are normalised on read; a line may hold at most 65536 \
bytes. For a fabric with a [weave] (docs/weave.md) the header may go on with u,v (texture \
coordinates: the point model, the single thread at that point) and then with \
dudx,dvdx,dudy,dvdy (their screen derivatives: the model filtered over that pixel \
footprint); without them it is the far field. A fabric without a weave gives the far field \
whatever the columns.\n\
Output (stdout): CSV with the input's header and r,g,b: the normalised vectors, the other \
columns as read, and F (linear RGB, the projected BSDF, which already contains the cosine, \
of the front face: 0 when wi or wo is below the surface), each with 9 significant digits. \
A fabric with a transmission adds t_r,t_g,t_b: the colour tau T of light passing straight \
through the gaps along the line through wo.\n\
A malformed row (wrong column count, not a number, NaN or infinite, a zero vector) stops \
the run with an error naming its line and column; the rows before it are written, it is \
not, and the exit code is non-zero."
)]
pub struct EvalArgs {
    #[command(flatten)]
    pub fabric: FabricArgs,
}

/// Rows read, then evaluated and written together: large enough to spread over the
/// cores, small enough to keep memory flat (a few hundred bytes a row).
const BLOCK: usize = 8192;

/// Rows one task evaluates and formats.
const CHUNK: usize = 512;

/// Runs `weft bsdf eval` on stdin and stdout.
pub fn run(args: &EvalArgs) -> Result<()> {
    let model = args.fabric.model()?;
    let stdout = io::stdout().lock();
    let output = BufWriter::with_capacity(1 << 16, stdout);
    match eval_csv(&model, io::stdin().lock(), output) {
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
pub fn eval_csv(model: &Model, input: impl Read, mut output: impl Write) -> Result<u64> {
    let mut lines = Lines::new(input);

    // The header.
    let Some((line, header)) = lines.next_line().context("reading stdin")? else {
        bail!(
            "stdin is empty: expected CSV with the header {}",
            Columns::Directions.header()
        );
    };
    let columns =
        Columns::from_header(header).map_err(|e| anyhow::anyhow!("stdin line {line}: {e}"))?;
    let see_through = model.is_see_through();
    let mut output_header = columns.header() + ",r,g,b";
    if see_through {
        output_header += ",t_r,t_g,t_b";
    }
    writeln!(output, "{output_header}").context("writing stdout")?;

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
                    match parse_row(&bytes[range.clone()], columns) {
                        Ok(row) => {
                            let fp = row.footprint.as_ref();
                            let f = model.eval(row.wi, row.wo, fp);
                            let t = see_through.then(|| model.transmission(row.wo, fp));
                            write_row(&mut out.text, &row, columns, f, t);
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

/// One output row: the directions, the footprint columns of the input, F and, for a
/// see-through fabric, tau T.
fn write_row(text: &mut Vec<u8>, row: &Row, columns: Columns, f: Rgb, t: Option<Rgb>) {
    let (wi, wo) = (row.wi, row.wo);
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
    write_footprint(text, row, columns);
    let _ = write!(text, ",{},{},{}", Sig9(f.x), Sig9(f.y), Sig9(f.z));
    if let Some(t) = t {
        let _ = write!(text, ",{},{},{}", Sig9(t.x), Sig9(t.y), Sig9(t.z));
    }
    text.push(b'\n');
}

/// The footprint columns of a row as read: u and v (f64, shortest form that reads back
/// to them), the derivatives (f32, 9 significant digits).
pub fn write_footprint(text: &mut Vec<u8>, row: &Row, columns: Columns) {
    let Some(fp) = &row.footprint else {
        return;
    };
    let _ = write!(text, ",{},{}", fp.u, fp.v);
    if let (Columns::Filtered, Some(d)) = (columns, fp.duv) {
        let _ = write!(
            text,
            ",{},{},{},{}",
            Sig9(d[0]),
            Sig9(d[1]),
            Sig9(d[2]),
            Sig9(d[3])
        );
    }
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
