//! `weft fit` checks its outputs before the fit: an output that is an input is refused
//! naming both, and an output with no place to go (a missing folder, a folder, a folder
//! that takes no files) is refused before minutes of fitting, not after. Its work is
//! bounded: `--starts`, `--max-iterations` and `--step` have ranges.

mod common;

use std::path::Path;

use common::{Run, s, scratch, weft};

/// Panics unless `run` failed before fitting, with an error naming every one of `words`.
#[track_caller]
fn assert_refused_early(run: &Run, words: &[&str]) {
    assert_eq!(run.status.code(), Some(1), "stderr:\n{}", run.stderr);
    assert!(
        !run.stdout.contains("iterations"),
        "the fit ran before the refusal:\n{}",
        run.stdout
    );
    for w in words {
        assert!(
            run.stderr.contains(w),
            "the error should contain '{w}'; stderr:\n{}",
            run.stderr
        );
    }
}

/// A small measurement file (30-degree steps), written by `weft fit --synthesize`.
fn data(name: &str) -> std::path::PathBuf {
    let path = scratch(name);
    let run = weft(
        &[
            "fit",
            "--synthesize",
            "linen-plain",
            "--step",
            "30",
            "-o",
            s(&path),
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    path
}

#[test]
fn an_output_that_is_an_input_is_refused_naming_both() {
    let csv = data("paths-same.csv");
    let before = std::fs::read(&csv).unwrap();
    let fit = ["fit", s(&csv), "--init", "linen-plain", "--starts", "1"];
    let run = weft(&[&fit[..], &["-o", s(&csv)]].concat(), "");
    assert_refused_early(&run, &["the fitted fabric (-o)", "the measurement file"]);
    let run = weft(&[&fit[..], &["--plot", s(&csv)]].concat(), "");
    assert_refused_early(&run, &["the plot (--plot)", "the measurement file"]);
    let out = scratch("paths-same-out.toml");
    let run = weft(
        &[&fit[..], &["-o", s(&out), "--plot", s(&out)]].concat(),
        "",
    );
    assert_refused_early(&run, &["the plot (--plot)", "the fitted fabric (-o)"]);
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        before,
        "the data were overwritten"
    );

    // The starting fabric file, and the fabric --synthesize reads.
    let init = scratch("paths-init.toml");
    let fabric_text = weft_fabric::to_toml(&weft_bsdf::preset("velvet").unwrap());
    std::fs::write(&init, &fabric_text).unwrap();
    let run = weft(&["fit", s(&csv), "--init", s(&init), "-o", s(&init)], "");
    assert_refused_early(
        &run,
        &["the fitted fabric (-o)", "the starting fabric (--init)"],
    );
    let run = weft(&["fit", "--synthesize", s(&init), "-o", s(&init)], "");
    assert_refused_early(
        &run,
        &["the measurement file (-o)", "the fabric (--synthesize)"],
    );
    assert_eq!(
        std::fs::read_to_string(&init).unwrap(),
        fabric_text,
        "the fabric was overwritten"
    );
}

#[test]
fn an_output_with_no_place_to_go_is_refused_before_the_fit() {
    let csv = data("paths-place.csv");
    let fit = ["fit", s(&csv), "--init", "linen-plain", "--starts", "1"];
    let missing = scratch("paths-no-such-dir").join("fit.toml");
    let run = weft(&[&fit[..], &["-o", s(&missing)]].concat(), "");
    assert_refused_early(&run, &["the fitted fabric (-o)", "does not exist"]);
    let missing_png = scratch("paths-no-such-dir").join("fit.png");
    let run = weft(&[&fit[..], &["--plot", s(&missing_png)]].concat(), "");
    assert_refused_early(&run, &["the plot (--plot)", "does not exist"]);
    let folder = scratch("paths-a-folder");
    std::fs::create_dir_all(&folder).unwrap();
    let run = weft(&[&fit[..], &["-o", s(&folder)]].concat(), "");
    assert_refused_early(&run, &["the fitted fabric (-o)", "is a directory"]);
    let run = weft(&["fit", "--synthesize", "velvet", "-o", s(&folder)], "");
    assert_refused_early(&run, &["the measurement file (-o)", "is a directory"]);
    // A folder no one may create files in, even root: /sys.
    if Path::new("/sys/kernel").is_dir() {
        let run = weft(&[&fit[..], &["--plot", "/sys/weft-fit.png"]].concat(), "");
        assert_refused_early(&run, &["the plot (--plot)", "cannot be written"]);
        assert!(!Path::new("/sys/weft-fit.png").exists());
    }
}

#[test]
fn the_work_of_a_fit_is_bounded() {
    let csv = data("paths-bounds.csv");
    let fit = ["fit", s(&csv), "--init", "linen-plain"];
    for (flag, value, words) in [
        ("--starts", "1000000000", &["--starts", "1 to 256"][..]),
        ("--starts", "0", &["--starts", "1 to 256"][..]),
        (
            "--max-iterations",
            "100000000",
            &["--max-iterations", "1 to 10000"][..],
        ),
    ] {
        let run = weft(&[&fit[..], &[flag, value]].concat(), "");
        assert_refused_early(&run, words);
    }
    // The synthetic pattern grows as 1 / step: a tiny step was an endless allocation.
    for step in ["1e-300", "0.01", "90"] {
        let out = scratch("paths-tiny-step.csv");
        let run = weft(
            &[
                "fit",
                "--synthesize",
                "velvet",
                "--step",
                step,
                "-o",
                s(&out),
            ],
            "",
        );
        assert_refused_early(&run, &["--step", "[0.1, 45] degrees"]);
        assert!(!out.exists());
    }
}

/// `fit -o` writes a new file and renames it over the old one, as the render outputs are
/// written, so a reader never sees half a fabric file: a hard link to the old file keeps
/// the old text (an in-place rewrite would change both).
#[test]
fn the_fitted_fabric_replaces_the_old_file_whole() {
    let csv = data("paths-atomic.csv");
    let out = scratch("paths-atomic.toml");
    let link = scratch("paths-atomic-link.toml");
    std::fs::write(&out, "old\n").unwrap();
    let _ = std::fs::remove_file(&link);
    std::fs::hard_link(&out, &link).unwrap();
    let fit = ["fit", s(&csv), "--init", "linen-plain", "--starts", "1"];
    let run = weft(&[&fit[..], &["-o", s(&out)]].concat(), "");
    assert!(run.status.success(), "{}", run.stderr);
    assert!(std::fs::read_to_string(&out).unwrap().contains("[warp]"));
    assert_eq!(std::fs::read_to_string(&link).unwrap(), "old\n");
}
