//! Standard input read line by line with a bound on the line length: `/dev/zero` or any
//! stream without line ends would otherwise grow one line until memory runs out.

use std::io::{self, BufRead, Read};

/// The longest line the `bsdf` commands read from stdin, in bytes (a row of six numbers
/// takes well under a hundred).
pub const MAX_LINE: usize = 1 << 16;

/// A [`BufRead`] that fails with [`io::ErrorKind::InvalidData`] once a line grows beyond
/// `limit` bytes, naming the line, instead of handing out more of it.
pub struct LineLimited<R> {
    inner: R,
    limit: usize,
    /// Bytes of the current line consumed so far.
    run: usize,
    /// The current line, 1-based.
    line: u64,
}

impl<R: BufRead> LineLimited<R> {
    /// `inner` with lines of at most [`MAX_LINE`] bytes.
    pub fn new(inner: R) -> Self {
        Self::with_limit(inner, MAX_LINE)
    }

    /// `inner` with lines of at most `limit` bytes.
    pub fn with_limit(inner: R, limit: usize) -> Self {
        LineLimited {
            inner,
            limit,
            run: 0,
            line: 1,
        }
    }
}

impl<R: BufRead> Read for LineLimited<R> {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        let n = {
            let buf = self.fill_buf()?;
            let n = buf.len().min(out.len());
            out[..n].copy_from_slice(&buf[..n]);
            n
        };
        self.consume(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for LineLimited<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.run > self.limit {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "line {} is longer than {} bytes: is this the CSV it should be?",
                    self.line, self.limit
                ),
            ));
        }
        let limit = self.limit - self.run;
        let buf = self.inner.fill_buf()?;
        // A line that ends within the limit goes out whole; of a longer one, at most one
        // byte past the limit, so that the next call fails.
        match buf.iter().position(|&b| b == b'\n') {
            Some(end) if end <= limit => Ok(buf),
            _ => Ok(&buf[..buf.len().min(limit + 1)]),
        }
    }

    fn consume(&mut self, n: usize) {
        // The bytes consumed are the first n of the inner buffer, which fill_buf has
        // filled: asking for it again does not read.
        if let Ok(buf) = self.inner.fill_buf() {
            let taken = &buf[..n.min(buf.len())];
            match taken.iter().rposition(|&b| b == b'\n') {
                Some(last) => {
                    self.line += taken.iter().filter(|&&b| b == b'\n').count() as u64;
                    self.run = taken.len() - last - 1;
                }
                None => self.run += taken.len(),
            }
        }
        self.inner.consume(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_up_to_the_limit_pass_and_a_longer_one_is_named() {
        let text = format!("{}\n{}\n", "a".repeat(10), "b".repeat(10));
        let lines: Vec<String> = LineLimited::with_limit(text.as_bytes(), 10)
            .lines()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(lines, ["a".repeat(10), "b".repeat(10)]);
        let text = format!("ok\n{}\n", "c".repeat(11));
        let mut lines = LineLimited::with_limit(text.as_bytes(), 10).lines();
        assert_eq!(lines.next().unwrap().unwrap(), "ok");
        let e = lines.next().unwrap().unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        assert!(
            e.to_string().starts_with("line 2 is longer than 10 bytes"),
            "{e}"
        );
    }

    #[test]
    fn an_endless_stream_without_line_ends_stops_at_the_limit() {
        // An endless reader of zeros, through a small buffer: the error comes after about
        // the limit, not when memory runs out.
        let zeros = io::BufReader::with_capacity(7, io::repeat(0));
        let mut buffer = Vec::new();
        let e = LineLimited::with_limit(zeros, 1000)
            .read_until(b'\n', &mut buffer)
            .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("line 1 is longer than 1000 bytes"),
            "{e}"
        );
        assert!(buffer.len() <= 1001, "{}", buffer.len());
    }
}
