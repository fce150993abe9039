//! A closed or full stdout used to make `weft` panic (and `fit -o` lose its file).

mod common;

use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::{scratch, weft};

/// What a run with an unusual stdout gave.
struct Ended {
    status: std::process::ExitStatus,
    stderr: String,
}

/// Runs `weft args...` with `stdout` as its standard output (none: a pipe whose reader is
/// dropped before weft starts, so every write fails with a broken pipe), killing it after a
/// minute.
fn weft_with_stdout(args: &[&str], stdout: Option<std::fs::File>) -> Ended {
    // One file per run: the tests run in parallel in one process.
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let err = scratch(&format!(
        "stderr-{}.txt",
        RUNS.fetch_add(1, Ordering::Relaxed)
    ));
    // A shell waits a moment before it becomes weft, so the reader is gone by then.
    let mut command = Command::new("sh");
    command
        .arg("-c")
        .arg("sleep 0.3; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_weft"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stderr(std::fs::File::create(&err).unwrap());
    let closed = stdout.is_none();
    command.stdout(match stdout {
        Some(file) => Stdio::from(file),
        None => Stdio::piped(),
    });
    let mut child = command.spawn().expect("the weft binary runs");
    if closed {
        drop(child.stdout.take());
    }
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("weft {args:?} still ran after a minute");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ended {
        status,
        stderr: std::fs::read_to_string(&err).unwrap(),
    }
}

fn small_fit_data() -> std::path::PathBuf {
    let data = scratch("crash-fit.csv");
    let data_s = data.to_str().unwrap();
    let run = weft(
        &[
            "fit",
            "--synthesize",
            "linen-plain",
            "--step",
            "15",
            "-o",
            data_s,
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    data
}

#[test]
fn a_closed_stdout_is_a_clean_exit_and_files_are_still_written() {
    let data = small_fit_data();
    let fitted = scratch("crash-fitted.toml");
    let _ = std::fs::remove_file(&fitted);
    let fit = [
        "fit",
        data.to_str().unwrap(),
        "--init",
        "linen-plain",
        "--free",
        "gamma_s",
        "-o",
        fitted.to_str().unwrap(),
    ];
    let cases: [&[&str]; 5] = [
        &["bsdf", "presets"],
        &["bsdf", "show", "velvet"],
        &["bsdf", "albedo", "--fabric", "velvet"],
        &[
            "fit",
            data.to_str().unwrap(),
            "--init",
            "linen-plain",
            "--free",
            "gamma_s",
        ],
        &fit,
    ];
    for args in cases {
        let end = weft_with_stdout(args, None);
        assert!(
            end.status.success() && !end.stderr.contains("panicked"),
            "weft {args:?} with a closed stdout: {}\n{}",
            end.status,
            end.stderr
        );
    }
    let toml = std::fs::read_to_string(&fitted).expect("fit -o wrote the fitted fabric");
    assert!(toml.contains("gamma_s"), "{toml}");
}

#[test]
fn a_full_stdout_is_an_error_not_a_panic() {
    for args in [&["bsdf", "presets"][..], &["bsdf", "show", "velvet"]] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let end = weft_with_stdout(args, Some(full));
        assert!(
            !end.status.success()
                && !end.stderr.contains("panicked")
                && end.stderr.contains("writing to standard output"),
            "weft {args:?} with a full stdout: {}\n{}",
            end.status,
            end.stderr
        );
    }
}
