//! `weft merge` knows which pixels its parts must cover: each part records the region of
//! the render it belongs to, so a missing tile is refused wherever it is, naming it, and
//! batches of a crop merge into the crop.

mod common;

use std::path::{Path, PathBuf};

use common::{Run, assert_ok, assert_refused, dir, s, weft};

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.xml");

/// Renders the Cornell box at 16x12, 1 spp, with `extra` flags, to `d/name`.
fn render(d: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = d.join(name);
    let mut args = vec![
        "render",
        CORNELL,
        "--resolution",
        "16x12",
        "--spp",
        "1",
        "-o",
        s(&out),
    ];
    args.extend_from_slice(extra);
    assert_ok(&weft(&args, ""), &format!("rendering {name}"));
    out
}

/// `weft merge parts... -o out [extra]`.
fn merge(parts: &[&PathBuf], out: &Path, extra: &[&str]) -> Run {
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["-o", s(out)]);
    args.extend_from_slice(extra);
    weft(&args, "")
}

/// The file with `from` replaced by `to`, of the same length (so the EXR's offsets hold).
fn edit(path: &Path, from: &str, to: &str, out: &Path) {
    assert_eq!(from.len(), to.len());
    let bytes = std::fs::read(path).unwrap();
    let at = bytes
        .windows(from.len())
        .position(|w| w == from.as_bytes())
        .unwrap_or_else(|| panic!("{} holds no {from:?}", path.display()));
    let mut edited = bytes.clone();
    edited[at..at + from.len()].copy_from_slice(to.as_bytes());
    std::fs::write(out, edited).unwrap();
}

#[test]
fn every_missing_tile_is_refused_by_name_and_a_complete_set_merges() {
    let d = dir("coverage-tiles");
    // 12 rows in 4 tiles: rows 0-2, 3-5, 6-8, 9-11.
    let t: Vec<PathBuf> = (0..4)
        .map(|i| render(&d, &format!("t{i}.exr"), &["--tile", &format!("{i}/4")]))
        .collect();
    let full = render(&d, "full.exr", &[]);
    let out = d.join("m.exr");
    let run = merge(&t.iter().collect::<Vec<_>>(), &out, &[]);
    assert_ok(&run, "merging the four tiles");
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(&full).unwrap(),
        "the merged tiles are not the full render's bytes"
    );
    std::fs::remove_file(&out).unwrap();
    for missing in 0..4 {
        let given: Vec<&PathBuf> = (0..4).filter(|&i| i != missing).map(|i| &t[i]).collect();
        let run = merge(&given, &out, &[]);
        let rows = format!("rows {} to {}", 3 * missing, 3 * missing + 2);
        assert_refused(
            &run,
            &format!("without tile {missing}"),
            &[
                "48 pixels of the region 0,0,16,12 are not covered",
                &format!("tile {missing}/4 of 0,0,16,12 ({rows}) is missing"),
                "--allow-gaps",
            ],
        );
        assert!(
            !out.exists(),
            "without tile {missing}: {} written",
            out.display()
        );
    }
    // The first and the last tile missing at once: both named.
    let run = merge(&[&t[1], &t[2]], &out, &[]);
    assert_refused(
        &run,
        "without the edge tiles",
        &[
            "96 pixels",
            "tile 0/4 of 0,0,16,12 (rows 0 to 2) is missing, tile 3/4",
        ],
    );
    let run = merge(&[&t[1], &t[2]], &out, &["--allow-gaps"]);
    assert_ok(&run, "--allow-gaps");
    assert!(run.stderr.contains("region 0,0,16,12"), "{}", run.stderr);
}

#[test]
fn batches_of_a_full_width_crop_merge_into_the_crop() {
    let d = dir("coverage-crop");
    let a = render(&d, "a.exr", &["--crop", "0,3,16,9"]);
    let b = render(&d, "b.exr", &["--crop", "0,3,16,9", "--seed-offset", "1"]);
    let out = d.join("m.exr");
    let run = merge(&[&a, &b], &out, &[]);
    assert_ok(&run, "merging two batches of a crop");
    assert!(
        run.stderr.contains("region 0,3,16,9, 2 to 2 spp"),
        "{}",
        run.stderr
    );
    // Crops side by side make up their bounding box; with one missing in the middle, a gap.
    let left = render(&d, "left.exr", &["--crop", "0,0,5,12"]);
    let right = render(&d, "right.exr", &["--crop", "9,0,16,12"]);
    let run = merge(&[&left, &right], &out, &[]);
    assert_refused(
        &run,
        "two crops with a gap",
        &["48 pixels of the region 0,0,16,12", "the first at (5, 0)"],
    );
}

#[test]
fn parts_of_an_older_weft_fall_back_to_whole_rows_with_a_warning() {
    let d = dir("coverage-older");
    let t: Vec<PathBuf> = (0..3)
        .map(|i| render(&d, &format!("t{i}.exr"), &["--tile", &format!("{i}/3")]))
        .collect();
    // An older weft wrote no whole and no tile: renamed fields of the same length are
    // fields a reader skips, so these are parts as an older weft wrote them.
    let older: Vec<PathBuf> = (0..3)
        .map(|i| {
            let path = d.join(format!("old{i}.exr"));
            let tile = format!(";whole=0,0,16,12;tile={i}/3");
            let renamed = format!(";wxxxx=0,0,16,12;txxx={i}/3");
            edit(&t[i], &tile, &renamed, &path);
            path
        })
        .collect();
    let out = d.join("m.exr");
    for given in [[&older[0], &older[1]], [&older[1], &older[2]]] {
        let run = merge(&given, &out, &[]);
        assert_refused(
            &run,
            "older tiles without an edge one",
            &[
                "not covered",
                "does not record the region its render covers (an older weft wrote it)",
            ],
        );
        assert!(run.stderr.contains("warning"), "{}", run.stderr);
        assert!(!out.exists());
    }
    let run = merge(&older.iter().collect::<Vec<_>>(), &out, &[]);
    assert_ok(&run, "merging three older tiles");
    // Among new tiles, an older one: the new tiles say what is missing.
    let run = merge(&[&older[0], &t[1]], &out, &[]);
    assert_refused(
        &run,
        "an older tile and a new one",
        &["tile 2/3 of 0,0,16,12 (rows 8 to 11) is missing"],
    );
}

#[test]
fn a_part_whose_tile_does_not_match_its_pixels_is_not_a_part() {
    let d = dir("coverage-forged");
    let t0 = render(&d, "t0.exr", &["--tile", "0/3"]);
    let forged = d.join("forged.exr");
    edit(&t0, "tile=0/3", "tile=2/3", &forged);
    let out = d.join("m.exr");
    let run = merge(&[&forged], &out, &[]);
    assert_refused(
        &run,
        "a forged tile",
        &[
            "forged.exr: not a weft part",
            "tile 2/3 of 0,0,16,12, but its data window 0,0,16,4 is not that band",
        ],
    );
    edit(&t0, "whole=0,0,16,12", "whole=0,4,16,12", &forged);
    let run = merge(&[&forged], &out, &[]);
    assert_refused(
        &run,
        "a forged whole",
        &["does not hold its data window 0,0,16,4"],
    );
}
