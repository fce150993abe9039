//! A closed or full stderr used to make `weft` panic (`eprintln!` panics when it cannot
//! write), ending a render before it wrote its images; and an error's OS text was printed
//! twice.

mod common;

use std::process::{Command, Stdio};

use common::{binary, scratch, weft};

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.xml");

/// Runs `weft args...` with `stderr` as its standard error (none: a pipe whose reader is
/// gone before weft starts, so every message fails with a broken pipe); the exit status.
fn weft_with_stderr(args: &[&str], stderr: Option<std::fs::File>) -> std::process::ExitStatus {
    // A shell waits a moment before it becomes weft, so the reader is gone by then.
    let mut command = Command::new("sh");
    command
        .arg("-c")
        .arg("sleep 0.3; exec \"$0\" \"$@\"")
        .arg(binary())
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::null());
    let closed = stderr.is_none();
    command.stderr(match stderr {
        Some(file) => Stdio::from(file),
        None => Stdio::piped(),
    });
    let mut child = command.spawn().unwrap();
    if closed {
        drop(child.stderr.take());
    }
    child.wait().unwrap()
}

#[test]
fn a_closed_or_full_stderr_does_not_stop_a_render() {
    for (name, stderr) in [
        ("closed", None),
        (
            "full",
            std::fs::File::options().write(true).open("/dev/full").ok(),
        ),
    ] {
        if name == "full" && stderr.is_none() {
            continue; // no /dev/full on this system
        }
        let out = scratch(&format!("stderr-{name}.png"));
        let args = ["render", CORNELL, "--resolution", "8x6", "--spp", "1"];
        let status = weft_with_stderr(
            &[&args[..], &["-o", out.to_str().unwrap()]].concat(),
            stderr,
        );
        assert!(status.success(), "{name} stderr: {status}");
        assert!(out.is_file(), "{name} stderr: the PNG was not written");
        // An error with nowhere to be shown still gives the failing exit status.
        let status = weft_with_stderr(&["render", "/no/such/scene.xml"], None);
        assert_eq!(status.code(), Some(1), "{name} stderr");
    }
}

#[cfg(unix)]
#[test]
fn an_error_shows_the_os_words_once() {
    let args = ["render", CORNELL, "--resolution", "8x6", "--spp", "1"];
    let run = weft(&[&args[..], &["-o", "/dev/full"]].concat(), "");
    assert_eq!(run.status.code(), Some(1), "{}", run.stderr);
    let error = run.stderr.lines().last().unwrap_or_default();
    let words = "No space left on device";
    assert_eq!(error.matches(words).count(), 1, "{error}");
    assert!(!error.contains("os error"), "{error}");
}
