//! `--threads` is bounded: a huge count used to keep spawning threads until it failed.

mod common;

use common::{scratch, weft};

#[test]
fn threads_beyond_the_bound_are_refused_with_the_range() {
    let out = scratch("crash-threads.png");
    let out = out.to_str().unwrap();
    for n in ["1025", "4294967296", "0"] {
        let run = weft(
            &[
                "render",
                "--threads",
                n,
                "--spp",
                "1",
                "--resolution",
                "8x8",
                "-o",
                out,
            ],
            "",
        );
        assert!(
            !run.status.success()
                && run.stderr.contains("--threads")
                && run.stderr.contains("1..=1024"),
            "--threads {n}: {}\n{}",
            run.status,
            run.stderr
        );
    }
    let run = weft(
        &[
            "render",
            "--threads",
            "3",
            "--spp",
            "1",
            "--resolution",
            "8x8",
            "-o",
            out,
        ],
        "",
    );
    assert!(run.status.success(), "--threads 3: {}", run.stderr);
}
