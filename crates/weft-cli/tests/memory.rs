//! A resolution whose film the machine cannot hold is refused up front with the figures,
//! not found by running out of memory. The render runs under a 2 GiB address-space limit,
//! which weft counts as what it has, so the test holds whatever the machine's memory.

mod common;

use std::process::Command;

use common::{binary, scratch};

fn render_limited(args: &[&str]) -> (bool, String) {
    let out = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2097152 && exec \"$0\" \"$@\"")
        .arg(binary())
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_film_larger_than_the_memory_is_refused_naming_the_resolution_and_the_figures() {
    let out = scratch("memory-huge.png");
    let out = out.to_str().unwrap();
    let start = std::time::Instant::now();
    let (ok, stderr) = render_limited(&[
        "render",
        "--spp",
        "1",
        "--resolution",
        "16384x16384",
        "-o",
        out,
    ]);
    assert!(
        !ok && stderr.contains("16384x16384 (from --resolution)")
            && stderr.contains("35.8 GiB")
            && stderr.contains("2.0 GiB"),
        "{stderr}"
    );
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    assert!(!std::path::Path::new(out).exists());

    // A 960x540 film (about 60 MB) fits, and renders.
    let (ok, stderr) =
        render_limited(&["render", "--spp", "1", "--resolution", "960x540", "-o", out]);
    assert!(ok, "{stderr}");
}
