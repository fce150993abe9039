//! Running the built `weft` binary in tests.

#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// What a run of `weft` gave.
pub struct Run {
    /// The exit status.
    pub status: std::process::ExitStatus,
    /// Everything written to stdout.
    pub stdout: String,
    /// Everything written to stderr.
    pub stderr: String,
}

/// The binary under test: this build's, or `$WEFT_BIN` (to check that a new test fails
/// against an older binary).
pub fn binary() -> String {
    std::env::var("WEFT_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_weft").to_owned())
}

/// Runs `weft args...` with `stdin` as its standard input.
pub fn weft(args: &[&str], stdin: &str) -> Run {
    let mut child = Command::new(binary())
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the weft binary runs");
    // Write stdin from a thread so a large input cannot deadlock against a full stdout.
    let mut input = child.stdin.take().unwrap();
    let text = stdin.to_owned();
    let writer = std::thread::spawn(move || {
        // The binary may stop reading early (on a bad row): a broken pipe is expected then.
        let _ = input.write_all(text.as_bytes());
    });
    let output = child.wait_with_output().unwrap();
    writer.join().unwrap();
    Run {
        status: output.status,
        stdout: String::from_utf8(output.stdout).unwrap(),
        stderr: String::from_utf8(output.stderr).unwrap(),
    }
}

/// A fresh path in the test's scratch directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("weft-cli-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{}-{name}", std::process::id()))
}

/// A `weft` process started by [`spawn_weft`] and not waited for yet.
///
/// Its stdout and stderr go to files, not pipes, so a chatty process cannot block on a full
/// pipe while the test polls it. Dropping it kills the process if it still runs, so a failing
/// test leaves no render behind.
pub struct Running {
    child: std::process::Child,
    stdout: PathBuf,
    stderr: PathBuf,
    command: String,
}

/// Starts `weft args...` without waiting for it; `name` names its output files in scratch.
pub fn spawn_weft(args: &[&str], name: &str) -> Running {
    let stdout = scratch(&format!("{name}.stdout"));
    let stderr = scratch(&format!("{name}.stderr"));
    let child = Command::new(binary())
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout).unwrap())
        .stderr(std::fs::File::create(&stderr).unwrap())
        .spawn()
        .expect("the weft binary runs");
    Running {
        child,
        stdout,
        stderr,
        command: format!("weft {}", args.join(" ")),
    }
}

impl Running {
    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The command line, for messages.
    pub fn command(&self) -> &str {
        &self.command
    }

    /// What the process wrote to stderr so far.
    pub fn stderr_so_far(&self) -> String {
        std::fs::read_to_string(&self.stderr).unwrap_or_default()
    }

    /// Sends signal `name` (`INT`, `TERM`, `KILL`) with the `kill` command.
    pub fn signal(&self, name: &str) {
        let status = Command::new("kill")
            .arg(format!("-{name}"))
            .arg(self.pid().to_string())
            .status()
            .expect("the kill command runs");
        assert!(status.success(), "kill -{name} {} failed", self.pid());
    }

    /// The exit status if the process has ended.
    pub fn try_status(&mut self) -> Option<std::process::ExitStatus> {
        self.child.try_wait().unwrap()
    }

    /// Polls until `path` exists. Panics, with the process's stderr, if the process ends
    /// first or `timeout` passes.
    pub fn wait_for_file(&mut self, path: &std::path::Path, timeout: std::time::Duration) {
        let start = std::time::Instant::now();
        while !path.exists() {
            if let Some(status) = self.try_status() {
                panic!(
                    "`{}` ended ({status}) before {} appeared; stderr:\n{}",
                    self.command,
                    path.display(),
                    self.stderr_so_far()
                );
            }
            if start.elapsed() > timeout {
                panic!(
                    "{} did not appear within {timeout:?} of `{}`; stderr so far:\n{}",
                    path.display(),
                    self.command,
                    self.stderr_so_far()
                );
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }

    /// Waits for the process to end; panics (after killing it) if it runs longer than
    /// `timeout`.
    pub fn wait_timeout(&mut self, timeout: std::time::Duration) -> Run {
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(status) = self.try_status() {
                break status;
            }
            if start.elapsed() > timeout {
                panic!(
                    "`{}` still runs after {timeout:?}; stderr so far:\n{}",
                    self.command,
                    self.stderr_so_far()
                );
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        Run {
            status,
            stdout: std::fs::read_to_string(&self.stdout).unwrap_or_default(),
            stderr: self.stderr_so_far(),
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// `p` as the `&str` an argument list takes (scratch paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("scratch paths are UTF-8")
}

/// A scratch directory of its own, empty.
pub fn dir(name: &str) -> PathBuf {
    let d = scratch(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Panics unless `run` succeeded.
#[track_caller]
pub fn assert_ok(run: &Run, what: &str) {
    assert!(
        run.status.success(),
        "{what}: expected success, got {}; stderr:\n{}",
        run.status,
        run.stderr
    );
}

/// Panics unless `run` failed (exit 1) with an error naming every one of `words`.
#[track_caller]
pub fn assert_refused(run: &Run, what: &str, words: &[&str]) {
    assert_eq!(
        run.status.code(),
        Some(1),
        "{what}: stderr:\n{}",
        run.stderr
    );
    for w in words {
        assert!(
            run.stderr.contains(w),
            "{what}: the error should contain '{w}'; stderr:\n{}",
            run.stderr
        );
    }
}
