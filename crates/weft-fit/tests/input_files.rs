//! Measurement files that are not what they should be: a directory, a device, a huge
//! file, an empty or truncated one, another text encoding. Each is an error naming the
//! file (and the line where there is one) and what was expected; none reads without
//! bound, none panics.

use std::error::Error as _;
use std::path::{Path, PathBuf};
use weft_fit::{Dataset, FitError, Quantity};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("weft-fit-input");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn load(path: &Path) -> Result<Dataset, FitError> {
    Dataset::load(path, Quantity::Conventional)
}

/// The message as `anyhow` prints it with `{:#}`: the error and its sources, joined by ": ".
fn chain(e: &FitError) -> String {
    let mut out = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        out.push_str(": ");
        out.push_str(&s.to_string());
        source = s.source();
    }
    out
}

const HEADER: &str = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";

#[test]
fn a_device_is_refused_without_reading_it() {
    // Before: /dev/zero was read until memory ran out.
    for device in ["/dev/null", "/dev/zero", "/dev/urandom"] {
        let m = chain(&load(Path::new(device)).unwrap_err());
        assert!(
            m.starts_with(&format!("{device}: ")) && m.contains("character device"),
            "{m}"
        );
        assert!(m.contains("expected a regular file"), "{m}");
    }
}

#[test]
fn a_directory_is_refused_and_the_os_text_is_not_repeated() {
    let dir = scratch("a-directory.csv");
    std::fs::create_dir_all(&dir).unwrap();
    let m = chain(&load(&dir).unwrap_err());
    assert!(m.starts_with(&format!("{}: ", dir.display())), "{m}");
    assert!(
        m.contains("is a directory") && m.contains("expected a regular file"),
        "{m}"
    );
    // A missing file: the OS reason once, not twice.
    let m = chain(&load(&scratch("missing.csv")).unwrap_err());
    assert_eq!(m.matches("os error 2").count(), 1, "{m}");
}

#[test]
fn a_huge_file_is_refused_by_its_size() {
    // A sparse file of 1 GiB: no disk space, and far beyond any measurement file.
    // Before: read whole into memory, and its first line echoed in full.
    let path = scratch("huge.csv");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(1 << 30).unwrap();
    drop(f);
    let m = chain(&load(&path).unwrap_err());
    std::fs::remove_file(&path).unwrap();
    assert!(m.starts_with(&format!("{}: ", path.display())), "{m}");
    assert!(
        m.contains("1073741824 bytes") && m.contains("at most"),
        "{m}"
    );
    assert!(m.len() < 400, "{} bytes of message", m.len());
}

#[test]
fn an_empty_file_says_so() {
    let path = scratch("empty.csv");
    std::fs::write(&path, "").unwrap();
    let m = chain(&load(&path).unwrap_err());
    let prefix = format!("{}:0: ", path.display());
    let problem = m.strip_prefix(&prefix).unwrap_or_else(|| panic!("{m}"));
    assert!(problem.contains("the file is empty"), "{m}");
    assert!(problem.contains("theta_i,phi_i,theta_o,phi_o,r,g,b"), "{m}");
}

#[test]
fn a_truncated_file_says_where_and_that_it_may_be_truncated() {
    let path = scratch("truncated.csv");
    std::fs::write(&path, format!("{HEADER}30,0,30,180,1,1,1\n30,0,3")).unwrap();
    let m = chain(&load(&path).unwrap_err());
    let prefix = format!("{}:3: ", path.display());
    let problem = m.strip_prefix(&prefix).unwrap_or_else(|| panic!("{m}"));
    assert!(
        problem.contains("expected 7 comma-separated values") && problem.contains("got 3"),
        "{m}"
    );
    assert!(problem.contains("is the file truncated?"), "{m}");
    // A complete last line without a line end is fine.
    std::fs::write(&path, format!("{HEADER}30,0,30,180,1,1,1")).unwrap();
    assert_eq!(load(&path).unwrap().points.len(), 1);
}

#[test]
fn utf16_and_binary_files_name_the_encoding_and_the_line() {
    // What a spreadsheet's "Unicode text" export writes: UTF-16 LE with a byte order mark.
    let path = scratch("utf16.csv");
    let mut bytes = vec![0xff, 0xfe];
    for unit in format!("{HEADER}30,0,30,180,1,1,1\n").encode_utf16() {
        bytes.extend(unit.to_le_bytes());
    }
    std::fs::write(&path, &bytes).unwrap();
    let m = chain(&load(&path).unwrap_err());
    assert!(
        m.starts_with(&format!("{}:1: ", path.display())) && m.contains("UTF-16"),
        "{m}"
    );
    assert!(m.contains("UTF-8"), "{m}");

    // Latin-1 in a comment on line 3: the line and the byte.
    let path = scratch("latin1.csv");
    let mut bytes = format!("{HEADER}30,0,30,180,1,1,1\n# mesur").into_bytes();
    bytes.extend([0xe9, b'\n']);
    std::fs::write(&path, &bytes).unwrap();
    let m = chain(&load(&path).unwrap_err());
    assert!(
        m.starts_with(&format!("{}:3: ", path.display())) && m.contains("UTF-8"),
        "{m}"
    );
    assert!(m.contains("0xe9"), "{m}");
}

#[test]
fn a_file_of_zeros_stops_at_the_line_length_limit() {
    // 8 MiB of NUL bytes, no line end: refused at the first line, with a short message.
    // Before: one 8 MiB "header" echoed in full.
    let path = scratch("zeros.csv");
    std::fs::write(&path, vec![0u8; 8 << 20]).unwrap();
    let m = chain(&load(&path).unwrap_err());
    std::fs::remove_file(&path).unwrap();
    assert!(
        m.starts_with(&format!("{}:1: ", path.display())) && m.contains("longer than"),
        "{m}"
    );
    assert!(m.len() < 400, "{} bytes of message", m.len());
}

#[cfg(unix)]
#[test]
fn a_pipe_is_read_as_a_bounded_stream() {
    // What a shell's `<(gunzip -c data.csv.gz)` gives: a named pipe.
    let fifo = scratch("pipe.csv");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            std::fs::write(fifo, format!("{HEADER}30,0,30,180,1,1,1\n")).unwrap();
        })
    };
    let data = load(&fifo).unwrap();
    writer.join().unwrap();
    std::fs::remove_file(&fifo).unwrap();
    assert_eq!(data.points.len(), 1);
}
