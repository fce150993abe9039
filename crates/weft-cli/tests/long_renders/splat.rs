//! A Gaussian film (splatted): tiles and crops merge into the full render byte for byte,
//! a checkpointed render resumes to the uninterrupted image, and a checkpoint of a film
//! that was not splatted (an older weft's Gaussian) is refused with a clear error.

use super::*;

/// The Cornell box with Mitsuba's default Gaussian filter (radius 2: margin 2) in `dir`.
fn gaussian_cornell(dir: &Path) -> PathBuf {
    let xml = std::fs::read_to_string(CORNELL).unwrap();
    let original = r#"<rfilter type="box"/>"#;
    assert!(xml.contains(original), "the Cornell box's filter changed");
    let path = dir.join("cornell-gaussian.xml");
    std::fs::write(
        &path,
        xml.replace(original, r#"<rfilter type="gaussian"/>"#),
    )
    .unwrap();
    path
}

/// Renders `scene` at 40 x 32 and `spp` with `extra` flags into `out`.
fn render_gaussian(scene: &Path, spp: &str, extra: &[&str], out: &Path) -> Part {
    render_part(s(scene), "40x32", spp, extra, out)
}

#[test]
fn gaussian_tiles_and_crops_merge_into_the_full_render() {
    let dir = scratch_dir("splat-tiles");
    let scene = gaussian_cornell(&dir);
    let full_path = dir.join("full.exr");
    let full = render_gaussian(&scene, "6", &[], &full_path);
    let tiles: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("tile{i}.exr"))).collect();
    for (i, path) in tiles.iter().enumerate() {
        let tile = render_gaussian(&scene, "6", &["--tile", &format!("{i}/3")], path);
        assert_region_matches(&tile, &full, &format!("Gaussian tile {i}/3 vs full render"));
    }
    let merged = dir.join("merged.exr");
    let run = merge(&[s(&tiles[1]), s(&tiles[0]), s(&tiles[2]), "-o", s(&merged)]);
    assert_ok(&run, "merging the 3 Gaussian tiles");
    assert_same_bytes(&merged, &full_path);
    let left = dir.join("left.exr");
    let right = dir.join("right.exr");
    render_gaussian(&scene, "6", &["--crop", "0,0,17,32"], &left);
    render_gaussian(&scene, "6", &["--crop", "17,0,40,32"], &right);
    let halves = dir.join("halves.exr");
    let run = merge(&[s(&left), s(&right), "-o", s(&halves)]);
    assert_ok(&run, "merging the two Gaussian halves");
    assert_same_pixels(&read_part(&halves), &full, "merged halves vs full render");
}

/// The checkpoint `bytes` (format 3, a splatting film without channels) rewritten as
/// format 1 (a film of one pixel per sample): no channel count, 88 bytes per pixel, and
/// its checksum recomputed, so that only what it holds is wrong.
fn as_format_1(bytes: &[u8]) -> Vec<u8> {
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    assert_eq!(u32_at(8), 3, "a splatting film's checkpoint is format 3");
    let job_len = u64::from_le_bytes(bytes[28..36].try_into().unwrap()) as usize;
    let fixed = 36 + job_len + 8 + 16 + 4 + 32;
    assert_eq!(u32_at(fixed), 0, "no extra channels");
    let mut out = bytes[..fixed].to_vec();
    out[8..12].copy_from_slice(&1u32.to_le_bytes());
    let pixels = &bytes[fixed + 4..bytes.len() - 8];
    assert_eq!(pixels.len() % 96, 0);
    for record in pixels.chunks(96) {
        out.extend_from_slice(&record[..88]);
    }
    let sum = xxhash_rust::xxh3::xxh3_64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

#[test]
fn a_gaussian_render_resumes_exactly_and_an_unsplatted_checkpoint_is_refused() {
    let dir = scratch_dir("splat-resume");
    let scene = gaussian_cornell(&dir);
    let full_path = dir.join("full.exr");
    let full = render_gaussian(&scene, "6", &[], &full_path);
    // 2 spp with a checkpoint, then resumed to 6.
    let out = dir.join("part.exr");
    let ckpt = dir.join("part.ckpt");
    clean(&[&ckpt]);
    let first = render_gaussian(
        &scene,
        "2",
        &["--checkpoint", s(&ckpt), "--keep-checkpoint"],
        &out,
    );
    assert_eq!(uniform_spp(&first), 2);
    assert!(ckpt.exists(), "no checkpoint {}", ckpt.display());
    let bytes = std::fs::read(&ckpt).unwrap();
    let run = render(&["--resume", s(&ckpt), "--spp", "6", "-o", s(&out)]);
    assert_ok(&run, "resuming the Gaussian render");
    assert_same_pixels(
        &read_part(&out),
        &full,
        "resumed vs uninterrupted Gaussian render",
    );

    let old = dir.join("old.ckpt");
    std::fs::write(&old, as_format_1(&bytes)).unwrap();
    let out = dir.join("old-out.exr");
    let run = render(&["--resume", s(&old), "-o", s(&out)]);
    assert_refused(
        &run,
        "resuming a film that was not splatted",
        "splats",
        &[&old],
    );
    assert!(run.stderr.contains("render it afresh"), "{}", run.stderr);
    assert_absent(&[&out], "the refused resume's output");
}
