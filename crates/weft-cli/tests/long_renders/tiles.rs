//! Tiles and crops merge back into the full render.

use super::*;

/// Height 32 in 3 tiles: rows [0, 10), [10, 21), [21, 32) (floor(i * 32 / 3); a ceil or round
/// would give other bands).
const TILE_W: usize = 40;
const TILE_H: usize = 32;
const TILE_RES: &str = "40x32";
const TILE_SPP: &str = "16";

fn tile_rows(i: usize, n: usize) -> (usize, usize) {
    (i * TILE_H / n, (i + 1) * TILE_H / n)
}

/// Renders the tiles test's image (optionally of `scene`) with `extra` flags into `out`.
fn render_tile_image(scene: &str, res: &str, extra: &[&str], out: &Path) -> Part {
    render_part(scene, res, TILE_SPP, extra, out)
}

#[test]
fn tiles_and_crops_merge_into_the_full_render() {
    let dir = scratch_dir("tiles");
    let full_path = dir.join("full.exr");
    let full = render_tile_image(CORNELL, TILE_RES, &[], &full_path);
    assert_eq!(
        full.display,
        ((0, 0), (TILE_W, TILE_H)),
        "full display window"
    );
    assert_eq!(
        (full.origin, full.size),
        ((0, 0), (TILE_W, TILE_H)),
        "full data window"
    );
    let hash = full.meta("sceneHash");
    assert!(
        !hash.is_empty() && hash.chars().all(|c| c.is_ascii_hexdigit()),
        "the scene hash should be hex: {hash:?}"
    );
    assert_eq!(
        full.meta("seedOffset"),
        "0",
        "the full render's seed offset"
    );
    assert!(
        full.meta("seed").parse::<u64>().is_ok(),
        "the seed is a u64"
    );
    assert!(!full.meta("version").is_empty(), "the weft version");

    let tiles: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("tile{i}.exr"))).collect();
    for (i, path) in tiles.iter().enumerate() {
        let tile = render_tile_image(CORNELL, TILE_RES, &["--tile", &format!("{i}/3")], path);
        let (y0, y1) = tile_rows(i, 3);
        assert_eq!(
            tile.display, full.display,
            "tile {i}: display window is the full image"
        );
        assert_eq!(
            (tile.origin, tile.size),
            ((0, y0 as i32), (TILE_W, y1 - y0)),
            "tile {i}/3: data window should be rows [{y0}, {y1}), all columns"
        );
        assert_eq!(
            tile.meta("sceneHash"),
            full.meta("sceneHash"),
            "tile {i}: scene hash"
        );
        assert_region_matches(&tile, &full, &format!("tile {i}/3 vs full render"));
        assert_eq!(
            png_size(&path.with_extension("png")),
            (TILE_W as u32, (y1 - y0) as u32),
            "tile {i}: the PNG shows only the band"
        );
    }

    // The merged tiles are the full render, pixels and bytes, in any order.
    let merged = dir.join("merged.exr");
    let run = merge(&[s(&tiles[0]), s(&tiles[1]), s(&tiles[2]), "-o", s(&merged)]);
    assert_ok(&run, "merging the 3 tiles");
    assert_same_pixels(&read_part(&merged), &full, "merged tiles vs full render");
    assert_same_bytes(&merged, &full_path);
    let shuffled = dir.join("merged-shuffled.exr");
    let run = merge(&[s(&tiles[2]), s(&tiles[0]), s(&tiles[1]), "-o", s(&shuffled)]);
    assert_ok(&run, "merging the 3 tiles in another order");
    assert_same_bytes(&shuffled, &full_path);

    // Crops: an inner one, and a left and a right half that merge into the full image.
    let inner_path = dir.join("inner.exr");
    let inner = render_tile_image(CORNELL, TILE_RES, &["--crop", "5,3,29,17"], &inner_path);
    assert_eq!(
        (inner.display, inner.origin, inner.size),
        (full.display, (5, 3), (24, 14)),
        "--crop 5,3,29,17: display window, data origin and size"
    );
    assert_region_matches(&inner, &full, "crop 5,3,29,17 vs full render");
    assert_eq!(
        png_size(&inner_path.with_extension("png")),
        (24, 14),
        "the crop's PNG shows only the crop"
    );
    let left = dir.join("left.exr");
    let right = dir.join("right.exr");
    let l = render_tile_image(CORNELL, TILE_RES, &["--crop", "0,0,17,32"], &left);
    let r = render_tile_image(CORNELL, TILE_RES, &["--crop", "17,0,40,32"], &right);
    assert_eq!((l.origin, l.size), ((0, 0), (17, 32)), "left crop window");
    assert_eq!((r.origin, r.size), ((17, 0), (23, 32)), "right crop window");
    let halves = dir.join("halves.exr");
    let run = merge(&[s(&left), s(&right), "-o", s(&halves)]);
    assert_ok(&run, "merging the two halves");
    assert_same_pixels(&read_part(&halves), &full, "merged halves vs full render");

    // --crop and --tile together are an error.
    let both = dir.join("both.exr");
    let run = render(&[
        CORNELL,
        "--resolution",
        TILE_RES,
        "--spp",
        "1",
        "--tile",
        "0/3",
        "--crop",
        "0,0,4,4",
        "-o",
        s(&both),
    ]);
    assert!(!run.status.success(), "--crop with --tile was accepted");
    assert_absent(&[&both], "--crop with --tile");

    // Refusals. Each writes to its own output, which must not appear.
    let refused = |name: &str, parts: &[&Path], keyword: &str, names: &[&Path]| {
        let out = dir.join(format!("refused-{name}.exr"));
        let mut args: Vec<&str> = parts.iter().map(|p| s(p)).collect();
        args.extend(["-o", s(&out)]);
        let run = merge(&args);
        assert_refused(&run, &format!("merge {name}"), keyword, names);
        assert_absent(&[&out], &format!("merge {name}"));
    };

    // A missing tile, refused and then accepted with --allow-gaps.
    refused("gap", &[&tiles[0], &tiles[2]], "not covered", &[]);
    let gaps = dir.join("gaps.exr");
    let run = merge(&[s(&tiles[0]), s(&tiles[2]), "--allow-gaps", "-o", s(&gaps)]);
    assert_ok(&run, "merging tiles 0 and 2 with --allow-gaps");
    let gapped = read_part(&gaps);
    let (g0, g1) = tile_rows(1, 3);
    for y in 0..TILE_H as i32 {
        for x in 0..TILE_W as i32 {
            let j = full.index(x, y).unwrap();
            let in_gap = (g0 as i32..g1 as i32).contains(&y);
            match gapped.index(x, y) {
                Some(i) if in_gap => assert_eq!(
                    gapped.spp[i], 0,
                    "--allow-gaps: uncovered pixel ({x}, {y}) should have spp 0"
                ),
                Some(i) => assert!(
                    gapped.same_pixel(i, &full, j),
                    "--allow-gaps: pixel ({x}, {y}) has {}, the full render {}",
                    gapped.pixel(i),
                    full.pixel(j)
                ),
                None => assert!(
                    in_gap,
                    "--allow-gaps: covered pixel ({x}, {y}) is outside the data window"
                ),
            }
        }
    }

    // The same tile twice (a copy, so either name may be reported), and a crop overlapping
    // the halves: the same samples twice.
    let copy = dir.join("tile0-copy.exr");
    std::fs::copy(&tiles[0], &copy).unwrap();
    refused(
        "twice",
        &[&tiles[0], &copy, &tiles[1], &tiles[2]],
        "overlap",
        &[&tiles[0], &copy],
    );
    refused(
        "crop-overlap",
        &[&left, &right, &inner_path],
        "overlap",
        &[&left, &right, &inner_path],
    );

    // A tile of another scene (the light changed) and of another image size.
    let other_dir = scratch_dir("tiles-other-scene");
    let other_scene = cornell_copy(&other_dir, "17, 12, 5");
    let other = dir.join("other-scene-tile1.exr");
    render_tile_image(s(&other_scene), TILE_RES, &["--tile", "1/3"], &other);
    refused(
        "other-scene",
        &[&tiles[0], &other, &tiles[2]],
        "different scene",
        &[&other],
    );
    // 41x32: tile 1/3 has the same rows, only the image width differs.
    let wider = dir.join("wider-tile1.exr");
    render_tile_image(CORNELL, "41x32", &["--tile", "1/3"], &wider);
    refused(
        "other-size",
        &[&tiles[0], &wider, &tiles[2]],
        "different image sizes",
        &[&wider],
    );

    // Not a part: not an EXR at all, and an EXR without weft's attributes.
    let junk = dir.join("junk.exr");
    std::fs::write(&junk, "this is not an EXR file\n").unwrap();
    refused(
        "junk",
        &[&tiles[0], &tiles[1], &tiles[2], &junk],
        "",
        &[&junk],
    );
    let plain = dir.join("plain.exr");
    exr::prelude::write_rgb_file(&plain, TILE_W, TILE_H, |_, _| (0.5f32, 0.5f32, 0.5f32)).unwrap();
    refused("plain-exr", &[&plain], "", &[&plain]);
}

// ---------------------------------------------------------------------------------------------
