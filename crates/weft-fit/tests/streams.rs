//! Streams (standard input, a pipe) are read line by line within
//! [`weft_fit::MAX_LINE_BYTES`] per line and [`weft_fit::MAX_FILE_BYTES`] in all, so an
//! endless source costs bounded memory and ends in a clear error.

use std::path::Path;
use weft_fit::{Dataset, FitError, Quantity};

const HEADER: &str = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";

/// An endless source of `line`, repeated.
struct Endless(&'static [u8], usize);

impl std::io::Read for Endless {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let mut n = 0;
        while n < buf.len() {
            buf[n] = self.0[self.1 % self.0.len()];
            self.1 += 1;
            n += 1;
        }
        Ok(n)
    }
}

#[test]
fn streams_are_bounded_in_line_length_and_in_total() {
    let stdin = Path::new("<stdin>");
    let read = |source: Endless| {
        Dataset::read(
            std::io::BufReader::new(source),
            stdin,
            Quantity::Conventional,
        )
        .unwrap_err()
    };
    // One endless line (`/dev/zero` through a pipe): refused after MAX_LINE_BYTES.
    let m = read(Endless(b"\0", 0)).to_string();
    assert!(
        m.starts_with("<stdin>:1: the line is longer than 65536 bytes"),
        "{m}"
    );
    // Endless comment lines of 60 kB: refused after MAX_FILE_BYTES in all.
    static LONG_COMMENT: [u8; 60_000] = {
        let mut line = [b'#'; 60_000];
        line[59_999] = b'\n';
        line
    };
    let e = read(Endless(&LONG_COMMENT, 0));
    assert!(matches!(e, FitError::TooLarge { size: None, .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.starts_with("<stdin>: more than 134217728 bytes") && m.contains("at most"),
        "{m}"
    );
    assert_eq!(weft_fit::MAX_FILE_BYTES, 134_217_728);
    assert_eq!(weft_fit::MAX_LINE_BYTES, 65_536);
}

#[test]
fn a_line_at_the_limit_is_read() {
    let comment = format!("#{}\n", "x".repeat(weft_fit::MAX_LINE_BYTES - 2));
    assert_eq!(comment.len(), weft_fit::MAX_LINE_BYTES);
    let text = format!("{comment}{HEADER}30,0,30,180,1,1,1\n");
    Dataset::parse(&text, Path::new("x.csv"), Quantity::Conventional).unwrap();
    let text = format!("#x{comment}{HEADER}30,0,30,180,1,1,1\n");
    let m = Dataset::parse(&text, Path::new("x.csv"), Quantity::Conventional)
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("x.csv:1: the line is longer than"), "{m}");
}
