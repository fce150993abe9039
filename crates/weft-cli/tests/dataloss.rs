//! Bad outputs never cost a user their files (issue 16, findings 1-4): devices are
//! written through, not replaced; an output that is an input is refused before any work;
//! an interrupt before the first pass ends leaves earlier images alone; a merge missing
//! an edge tile is refused like one missing a middle tile.

mod common;

use std::path::{Path, PathBuf};

use common::{Run, scratch, weft};

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.xml");

fn s(p: &Path) -> &str {
    p.to_str().expect("scratch paths are UTF-8")
}

fn dir(name: &str) -> PathBuf {
    let d = scratch(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[track_caller]
fn assert_ok(run: &Run, what: &str) {
    assert!(
        run.status.success(),
        "{what}: expected success, got {}; stderr:\n{}",
        run.status,
        run.stderr
    );
}

#[cfg(unix)]
fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}

#[cfg(unix)]
#[test]
fn dev_null_as_the_image_or_the_checkpoint_stays_a_device() {
    let d = dir("devnull");
    let small = ["render", CORNELL, "--resolution", "8x6", "--spp", "1"];
    let run = weft(&[&small[..], &["--no-exr", "-o", "/dev/null"]].concat(), "");
    assert_ok(&run, "render -o /dev/null");
    assert!(
        is_char_device(Path::new("/dev/null")),
        "-o /dev/null replaced the device"
    );
    // A completed render removes its checkpoint: never a device.
    let out = d.join("a.png");
    let args = ["--checkpoint", "/dev/null", "-o", s(&out)];
    let run = weft(&[&small[..], &args].concat(), "");
    assert_ok(&run, "render --checkpoint /dev/null");
    assert!(
        is_char_device(Path::new("/dev/null")),
        "--checkpoint /dev/null removed the device"
    );
    let run = weft(&[&small[..], &["--keep-checkpoint"], &args].concat(), "");
    assert_ok(&run, "render --checkpoint /dev/null --keep-checkpoint");
    assert!(
        is_char_device(Path::new("/dev/null")),
        "a kept checkpoint replaced /dev/null"
    );
}
