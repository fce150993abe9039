//! `weft plot -o` and `weft gallery -o` check their outputs before any work, as `render`
//! and `fit` do: an output that is a fabric file read is refused naming both, and so is
//! an output with no place to go.

mod common;

use std::path::Path;

use common::{dir, s, scratch, weft};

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

/// The names in `d`, sorted (hidden temporaries included).
fn names(d: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn plot_and_gallery_replace_their_files_whole_by_rename() {
    let d = dir("plot-paths-atomic");
    let gallery = [
        "gallery",
        "--spp",
        "1",
        "--tile",
        "16x16",
        "--fabrics",
        "velvet",
    ];
    for (what, out, args) in [
        ("plot", d.join("f.png"), vec!["plot", "fresnel"]),
        (
            "plot svg",
            d.join("f.svg"),
            vec!["plot", "curve", "--fabric", "velvet"],
        ),
        ("gallery", d.join("g.png"), gallery.to_vec()),
        ("gallery exr", d.join("g.exr"), gallery.to_vec()),
    ] {
        // A hard link shares the file's bytes: written in place, it would change too.
        std::fs::write(&out, "the earlier file").unwrap();
        let link = d.join(format!(
            "link-{}",
            out.file_name().unwrap().to_string_lossy()
        ));
        std::fs::hard_link(&out, &link).unwrap();
        let run = weft(&[&args[..], &["-o", s(&out)]].concat(), "");
        assert!(run.status.success(), "{what}: {}", run.stderr);
        assert_ne!(std::fs::read(&out).unwrap(), b"the earlier file", "{what}");
        assert_eq!(
            std::fs::read(&link).unwrap(),
            b"the earlier file",
            "{what}: the file was rewritten in place, not replaced"
        );
    }
    let left: Vec<String> = names(&d)
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "temporaries left: {left:?}");
}

#[test]
fn a_gallery_whose_sheet_cannot_be_written_keeps_the_earlier_png() {
    // /dev/full takes no bytes: the sheet fails, and the PNG, written as a pair with it,
    // must stay as it was.
    if !Path::new("/dev/full").exists() {
        return;
    }
    let d = dir("plot-paths-full");
    let png = d.join("g.png");
    std::fs::write(&png, "the earlier png").unwrap();
    let exr = d.join("sheet.exr");
    std::os::unix::fs::symlink("/dev/full", &exr).unwrap();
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
            s(&png),
            "--exr",
            s(&exr),
        ],
        "",
    );
    assert!(!run.status.success(), "{}", run.stderr);
    assert!(run.stderr.contains("sheet.exr"), "{}", run.stderr);
    assert_eq!(std::fs::read(&png).unwrap(), b"the earlier png");
    assert_eq!(names(&d), ["g.png", "sheet.exr"], "temporaries left");
}

#[test]
fn a_plot_to_a_fifo_is_written_through_and_the_fifo_stays() {
    use std::os::unix::fs::FileTypeExt;
    let d = dir("plot-paths-fifo");
    let fifo = d.join("pipe.png");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success(), "mkfifo failed");
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let run = weft(&["plot", "fresnel", "-o", s(&fifo)], "");
    assert!(run.status.success(), "{}", run.stderr);
    assert_eq!(&reader.join().unwrap()[..4], b"\x89PNG");
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "the FIFO was replaced by {kind:?}");
    assert_eq!(names(&d), ["pipe.png"]);
}

#[test]
fn a_plot_onto_the_fabric_file_it_reads_is_refused() {
    let d = dir("plot-paths-input");
    let fabric = d.join("f.toml");
    let text = weft_fabric::to_toml(&weft_bsdf::preset("velvet").unwrap());
    std::fs::write(&fabric, &text).unwrap();
    // The same file under another name: a hard link is caught as well.
    let png = d.join("f.png");
    std::fs::hard_link(&fabric, &png).unwrap();
    let run = weft(
        &["plot", "curve", "--fabric", s(&fabric), "-o", s(&png)],
        "",
    );
    assert_refused(&run, &["the plot (-o)", "a fabric file"]);
    assert_eq!(std::fs::read_to_string(&fabric).unwrap(), text);
}
