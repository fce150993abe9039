//! `weft plot -o` and `weft gallery -o` check their outputs before any work, as `render`
//! and `fit` do: an output that is a fabric file read is refused naming both, and so is
//! an output with no place to go.

mod common;

use std::path::Path;

use common::{scratch, weft};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn assert_refused(run: &common::Run, words: &[&str]) {
    assert!(!run.status.success(), "{}", run.stderr);
    for w in words {
        assert!(run.stderr.contains(w), "no '{w}' in: {}", run.stderr);
    }
    assert!(!run.stderr.contains("wrote"), "{}", run.stderr);
}

#[test]
fn a_gallery_whose_two_outputs_are_one_file_is_refused_naming_both() {
    let fabric = scratch("plot-paths-fabric.toml");
    let text = weft_fabric::to_toml(&weft_bsdf::preset("velvet").unwrap());
    std::fs::write(&fabric, &text).unwrap();
    let f = s(&fabric);
    let gallery = ["gallery", "--spp", "1", "--tile", "16x16", "--fabric", f];
    let out = scratch("plot-paths-sheet.exr");
    let run = weft(
        &[&gallery[..], &["-o", s(&out), "--exr", s(&out)]].concat(),
        "",
    );
    assert_refused(&run, &["the sheet (--exr)", "the gallery (-o)"]);
    assert_eq!(std::fs::read_to_string(&fabric).unwrap(), text);
}

#[test]
fn a_plot_or_gallery_with_no_place_to_go_is_refused() {
    let missing = scratch("plot-paths-no-such-dir").join("x.png");
    let dir = scratch("plot-paths-dir.png");
    std::fs::create_dir_all(&dir).unwrap();
    for out in [s(&missing), s(&dir)] {
        let run = weft(&["plot", "curve", "--fabric", "velvet", "-o", out], "");
        assert_refused(&run, &["the plot (-o)"]);
        let run = weft(
            &[
                "gallery",
                "--spp",
                "1",
                "--tile",
                "16x16",
                "--fabrics",
                "velvet",
                "-o",
                out,
            ],
            "",
        );
        assert_refused(&run, &["the gallery (-o)"]);
    }
    if Path::new("/sys/kernel").is_dir() {
        let run = weft(&["plot", "fresnel", "-o", "/sys/weft-plot.png"], "");
        assert_refused(&run, &["the plot (-o)"]);
        assert!(!Path::new("/sys/weft-plot.png").exists());
    }
}
