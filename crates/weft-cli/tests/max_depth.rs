//! `--max-depth` takes what a scene file can say: 0 to 1024 bounces (the XML's 1 to 1024,
//! or -1 for 1024, minus the camera segment). 100000 used to be accepted.

mod common;

use common::{scratch, weft};

#[test]
fn max_depth_beyond_a_scene_files_range_is_refused() {
    let out = scratch("max-depth.png");
    let out = out.to_str().unwrap();
    let render = |depth: &str| {
        weft(
            &[
                "render",
                "--spp",
                "1",
                "--resolution",
                "8x8",
                "--max-depth",
                depth,
                "-o",
                out,
            ],
            "",
        )
    };
    for depth in ["1025", "100000"] {
        let run = render(depth);
        assert!(
            !run.status.success()
                && run.stderr.contains("--max-depth")
                && run.stderr.contains("0..=1024"),
            "--max-depth {depth}: {}\n{}",
            run.status,
            run.stderr
        );
    }
    for depth in ["0", "1024"] {
        let run = render(depth);
        assert!(run.status.success(), "--max-depth {depth}: {}", run.stderr);
    }
}
