//! Reading measurement files: regular files only, bounded in size and line length,
//! streamed line by line, every problem named with the file, the line and the field.
//!
//! What is accepted (docs/fitting.md): UTF-8 text with an optional byte order mark at
//! the very start, `\n` or `\r\n` line ends, a last line with or without its line end,
//! blank lines and `#` comments anywhere, then the header and one row per measurement.
//! A file larger than [`MAX_FILE_BYTES`] or a line longer than [`MAX_LINE_BYTES`] is
//! refused before more of it is read, so a device, a binary file or an endless stream
//! costs at most one line of memory.

use crate::FitError;
use crate::data::{COLUMNS, Dataset, FIELDS, Measurement, Quantity, check_row};
use crate::quote::{has_invisible, quote};
use std::fs::{File, Metadata};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// The largest measurement file read, in bytes: 128 MiB, about 2 million rows of 60
/// bytes. A fit of that many rows with 12 free parameters holds a Jacobian of about
/// 600 MB; anything larger is more likely a wrong file than a measurement.
pub const MAX_FILE_BYTES: u64 = 128 << 20;

/// The longest line read, in bytes, its line end included: 64 KiB. A row of eight
/// numbers is under 200 bytes; the rest is room for long comment lines.
pub const MAX_LINE_BYTES: usize = 64 << 10;

const READ: &str = "read the measurement file";

impl Dataset {
    /// Reads a measurement file.
    ///
    /// `path` must be a regular file (or a pipe, such as a shell's `<(...)`) of at most
    /// [`MAX_FILE_BYTES`]; a directory or a device is refused without being read.
    pub fn load(path: &Path, quantity: Quantity) -> Result<Dataset, FitError> {
        let io = |source| FitError::Io {
            path: path.to_owned(),
            action: READ,
            source,
        };
        // Look before opening (opening a device can have effects), and check again on the
        // open file, which is the one read.
        check_kind(path, &std::fs::metadata(path).map_err(io)?)?;
        let file = File::open(path).map_err(io)?;
        let meta = file.metadata().map_err(io)?;
        check_kind(path, &meta)?;
        if meta.is_file() && meta.len() > MAX_FILE_BYTES {
            return Err(FitError::TooLarge {
                path: path.to_owned(),
                size: Some(meta.len()),
            });
        }
        // The stream is bounded again while read: a file may grow, and a pipe has no size.
        Dataset::read(BufReader::new(file), path, quantity)
    }

    /// Parses the text of a measurement file; `path` only names it in errors.
    pub fn parse(text: &str, path: &Path, quantity: Quantity) -> Result<Dataset, FitError> {
        Dataset::read(text.as_bytes(), path, quantity)
    }

    /// Reads measurements from a stream (a file, standard input), line by line: at most
    /// [`MAX_LINE_BYTES`] per line and [`MAX_FILE_BYTES`] in all. `path` only names it in
    /// errors (`<stdin>`, say).
    pub fn read(
        mut reader: impl BufRead,
        path: &Path,
        quantity: Quantity,
    ) -> Result<Dataset, FitError> {
        let mut parser = Parser {
            path,
            quantity,
            header: None,
            points: Vec::new(),
        };
        let mut buf = Vec::with_capacity(256);
        let mut total = 0u64;
        let mut number = 0;
        loop {
            buf.clear();
            let n = (&mut reader)
                .take(MAX_LINE_BYTES as u64 + 1)
                .read_until(b'\n', &mut buf)
                .map_err(|source| FitError::Io {
                    path: path.to_owned(),
                    action: READ,
                    source,
                })?;
            if n == 0 {
                break;
            }
            total += n as u64;
            if total > MAX_FILE_BYTES {
                return Err(FitError::TooLarge {
                    path: path.to_owned(),
                    size: None,
                });
            }
            number += 1;
            let ended = buf.last() == Some(&b'\n');
            if !ended && buf.len() > MAX_LINE_BYTES {
                return Err(parser.error(
                    number,
                    format!(
                        "the line is longer than {MAX_LINE_BYTES} bytes; expected lines of \
                         CSV text (is this a binary file?)"
                    ),
                ));
            }
            let bytes = buf.strip_suffix(b"\n").unwrap_or(&buf);
            let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
            let text = decode(bytes, number).map_err(|p| parser.error(number, p))?;
            parser.line(number, text, ended)?;
        }
        parser.finish(total)
    }
}

/// Refuses what is not a regular file or a pipe.
fn check_kind(path: &Path, meta: &Metadata) -> Result<(), FitError> {
    let kind = meta.file_type();
    let found = if kind.is_file() {
        return Ok(());
    } else if kind.is_dir() {
        "a directory"
    } else {
        special_kind(&kind)
    };
    if found.is_empty() {
        return Ok(());
    }
    Err(FitError::NotAFile {
        path: path.to_owned(),
        found,
    })
}

/// What a special file is; empty for a pipe (read as a stream, within the limits).
#[cfg(unix)]
fn special_kind(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_fifo() {
        ""
    } else if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> &'static str {
    "not a regular file"
}

/// The line as UTF-8, or what it is instead.
fn decode(bytes: &[u8], number: usize) -> Result<&str, String> {
    if number == 1 && (bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff])) {
        let order = if bytes[0] == 0xff { "FF FE" } else { "FE FF" };
        return Err(format!(
            "the file is UTF-16 text (byte order mark {order}); expected UTF-8: save it as \
             'CSV UTF-8' or convert it (iconv -f UTF-16 -t UTF-8)"
        ));
    }
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let column = String::from_utf8_lossy(&bytes[..at]).chars().count() + 1;
        format!(
            "byte 0x{:02x} at column {column} is not UTF-8 text; expected UTF-8 (convert the \
             file, e.g. iconv -f LATIN1 -t UTF-8)",
            bytes[at]
        )
    })
}

struct Parser<'a> {
    path: &'a Path,
    quantity: Quantity,
    /// The header's line and whether it has the weight column, once read.
    header: Option<(usize, bool)>,
    points: Vec<Measurement>,
}

impl Parser<'_> {
    fn error(&self, line: usize, problem: String) -> FitError {
        FitError::Data {
            path: self.path.to_owned(),
            line,
            field: None,
            column: None,
            problem,
        }
    }

    fn line(&mut self, number: usize, text: &str, ended: bool) -> Result<(), FitError> {
        // A spreadsheet's UTF-8 byte order mark is not part of the header.
        let text = match number {
            1 => text.strip_prefix('\u{feff}').unwrap_or(text),
            _ => text,
        };
        let content = text.trim();
        if content.is_empty() || content.starts_with('#') {
            return Ok(());
        }
        let Some((_, has_weight)) = self.header else {
            let has_weight = header(content).map_err(|p| self.error(number, p))?;
            self.header = Some((number, has_weight));
            return Ok(());
        };
        let point = self.row(number, text, has_weight).map_err(|mut e| {
            if let (false, FitError::Data { problem, .. }) = (ended, &mut e) {
                problem.push_str(
                    "; the file ends inside this line, without a line end: is the file truncated?",
                );
            }
            e
        })?;
        self.points.push(point);
        Ok(())
    }

    fn row(&self, number: usize, text: &str, has_weight: bool) -> Result<Measurement, FitError> {
        let columns = if has_weight { 8 } else { 7 };
        let count = text.split(',').count();
        if count != columns {
            let names = &FIELDS[..columns];
            return Err(self.error(
                number,
                format!(
                    "expected {columns} comma-separated values, got {count} in {}; the \
                     columns are {}",
                    quote(text.trim()),
                    names.join(",")
                ),
            ));
        }
        // Each field with the byte offset of its first non-blank character.
        let mut at = 0;
        let fields: Vec<(usize, &str)> = text
            .split(',')
            .map(|f| {
                let start = at + (f.len() - f.trim_start().len());
                at += f.len() + 1;
                (start, f.trim())
            })
            .collect();
        let field_error = |k: usize, problem: String| FitError::Data {
            path: self.path.to_owned(),
            line: number,
            field: Some(k + 1),
            column: Some(text[..fields[k].0].chars().count() + 1),
            problem,
        };
        let mut v = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        for (k, &(_, field)) in fields.iter().enumerate() {
            let name = FIELDS[k];
            if field.is_empty() {
                return Err(field_error(
                    k,
                    format!("{name}: expected a number, got an empty field"),
                ));
            }
            let x: f64 = field.parse().map_err(|_| {
                field_error(
                    k,
                    format!("{name}: expected a number, got {}", quote(field)),
                )
            })?;
            if !x.is_finite() {
                return Err(field_error(
                    k,
                    format!("{name}: expected a finite number, got {}", quote(field)),
                ));
            }
            v[k] = x;
        }
        check_row(&v, self.quantity).map_err(|(k, problem)| field_error(k, problem))?;
        let mut m = Measurement::new([v[0], v[1], v[2], v[3]], [v[4], v[5], v[6]]);
        m.weight = v[7];
        Ok(m)
    }

    fn finish(self, total: u64) -> Result<Dataset, FitError> {
        let Some((header_line, _)) = self.header else {
            let what = if total == 0 {
                "the file is empty (0 bytes): no header and no data"
            } else {
                "the file has no header and no data, only blank and comment lines"
            };
            return Err(self.error(0, format!("{what}; {}", expected_header())));
        };
        if self.points.is_empty() {
            return Err(self.error(
                header_line,
                "the file has a header but no measurements".to_owned(),
            ));
        }
        if self.points.iter().all(|p| p.weight == 0.0) {
            return Err(self.error(0, "every row has weight 0; nothing to fit".to_owned()));
        }
        Ok(Dataset {
            points: self.points,
            quantity: self.quantity,
        })
    }
}

fn expected_header() -> String {
    format!(
        "expected the header '{}' with an optional ',weight'",
        COLUMNS.join(",")
    )
}

/// Whether the header (trimmed, not a comment) has the weight column, or what is wrong.
fn header(text: &str) -> Result<bool, String> {
    let matches = |separator: char| {
        let names: Vec<&str> = text.split(separator).map(str::trim).collect();
        match names.as_slice() {
            n if n == COLUMNS => Some(false),
            [head @ .., "weight"] if head == COLUMNS => Some(true),
            _ => None,
        }
    };
    if let Some(has_weight) = matches(',') {
        return Ok(has_weight);
    }
    let mut problem = format!("{}, got {}", expected_header(), quote(text));
    if matches(';').is_some() {
        problem.push_str(
            "; the values are separated by ';' (a spreadsheet in a locale with decimal \
             commas?): expected ',' and decimal points",
        );
    } else if matches('\t').is_some() {
        problem.push_str("; the values are separated by tabs: expected ','");
    } else if text.split(',').all(|f| f.trim().parse::<f64>().is_ok()) {
        problem.push_str("; the file has no header line: the header must come before the rows");
    }
    if has_invisible(text) {
        problem.push_str("; the header holds invisible characters, shown escaped");
        if text.contains('\u{feff}') {
            problem.push_str(
                " (\\u{feff} is a byte order mark, which belongs only at the very start \
                 of the file)",
            );
        }
    }
    Err(problem)
}
