//! Long renders, end to end, as docs/long-renders.md describes them:
//! interrupt and resume (SIGINT, SIGKILL), refused checkpoints, tiles and crops merged back,
//! seed-offset batches merged, and `--time` budgets.
//!
//! Every image is read back from its EXR "part" (R, G, B as f32, `spp` as u32) and compared
//! bit for bit where docs/long-renders.md promises bit-identity. Images are small so the whole file runs
//! in seconds in release on two cores; every test writes its own scratch files.

mod common;

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::{Run, scratch, spawn_weft};

/// The Cornell box: no assets, cheap, and noisy enough (diffuse walls, a glass ball) that
/// different samples give different pixels.
const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.xml");

/// Generous bound on how long one step of a test may wait for a process.
const PATIENCE: Duration = Duration::from_secs(120);

// ---------------------------------------------------------------------------------------------
// Reading parts.

/// One EXR written by `weft render` or `weft merge`.
#[derive(Debug)]
struct Part {
    path: PathBuf,
    /// Display window: origin and size (the full image).
    display: ((i32, i32), (usize, usize)),
    /// Data window origin (the rendered region).
    origin: (i32, i32),
    /// Data window size.
    size: (usize, usize),
    r: Vec<f32>,
    g: Vec<f32>,
    b: Vec<f32>,
    spp: Vec<u32>,
    /// Text attributes of the header (image and layer level).
    text: BTreeMap<String, String>,
}

impl Part {
    /// Index into the channel vectors of absolute pixel (x, y), if inside the data window.
    fn index(&self, x: i32, y: i32) -> Option<usize> {
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        if dx < 0 || dy < 0 || dx as usize >= self.size.0 || dy as usize >= self.size.1 {
            return None;
        }
        Some(dy as usize * self.size.0 + dx as usize)
    }

    /// Absolute coordinates of channel index `i`.
    fn coords(&self, i: usize) -> (i32, i32) {
        (
            self.origin.0 + (i % self.size.0) as i32,
            self.origin.1 + (i / self.size.0) as i32,
        )
    }

    fn pixel(&self, i: usize) -> String {
        format!(
            "RGB ({:e}, {:e}, {:e}) spp {}",
            self.r[i], self.g[i], self.b[i], self.spp[i]
        )
    }

    fn same_pixel(&self, i: usize, other: &Part, j: usize) -> bool {
        self.r[i].to_bits() == other.r[j].to_bits()
            && self.g[i].to_bits() == other.g[j].to_bits()
            && self.b[i].to_bits() == other.b[j].to_bits()
            && self.spp[i] == other.spp[j]
    }

    /// The header field `key` (`version`, `sceneHash`, `seed`, `seedOffset`), from the one
    /// text attribute `weft.part` = `version=..;sceneHash=..;batches=seed:offset,..` (one
    /// attribute, because the EXR writer orders several unpredictably and a merge of tiles
    /// must give the very bytes of the single render). A batch field needs exactly one batch.
    fn meta(&self, key: &str) -> String {
        let Some(part) = self.text.get("weft.part") else {
            panic!(
                "{}: no weft.part attribute (looking for {key}); text attributes: {:?}",
                self.path.display(),
                self.text
            );
        };
        let field = |name: &str| {
            part.split(';')
                .find_map(|f| f.strip_prefix(name)?.strip_prefix('='))
                .unwrap_or_else(|| {
                    panic!("{}: weft.part {part:?} has no {name}", self.path.display())
                })
                .to_owned()
        };
        match key {
            "seed" | "seedOffset" => {
                let batches = field("batches");
                let (seed, offset) = batches
                    .split_once(':')
                    .filter(|_| !batches.contains(','))
                    .unwrap_or_else(|| {
                        panic!(
                            "{}: weft.part batches {batches:?} is not one seed:offset",
                            self.path.display()
                        )
                    });
                if key == "seed" { seed } else { offset }.to_owned()
            }
            _ => field(key),
        }
    }
}

fn read_part(path: &Path) -> Part {
    // The reader's builder methods are trait methods of the prelude.
    use exr::prelude::*;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .unwrap_or_else(|e| panic!("reading {} as EXR: {e}", path.display()));
    assert_eq!(
        image.layer_data.len(),
        1,
        "{}: a part has exactly one layer",
        path.display()
    );
    let layer = &image.layer_data[0];
    let mut text = BTreeMap::new();
    for (k, v) in image.attributes.other.iter().chain(&layer.attributes.other) {
        if let AttributeValue::Text(t) = v {
            text.insert(k.to_string(), t.to_string());
        }
    }
    let channel = |name: &str| {
        &layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .unwrap_or_else(|| {
                let names: Vec<String> = layer
                    .channel_data
                    .list
                    .iter()
                    .map(|c| c.name.to_string())
                    .collect();
                panic!("{}: no channel {name}; channels: {names:?}", path.display())
            })
            .sample_data
    };
    let f32s = |name: &str| match channel(name) {
        FlatSamples::F32(v) => v.clone(),
        other => panic!(
            "{}: channel {name} should be f32, is {:?}",
            path.display(),
            std::mem::discriminant(other)
        ),
    };
    let spp = match channel("spp") {
        FlatSamples::U32(v) => v.clone(),
        _ => panic!("{}: channel spp should be u32", path.display()),
    };
    let dw = image.attributes.display_window;
    Part {
        path: path.to_owned(),
        display: (
            (dw.position.x(), dw.position.y()),
            (dw.size.x(), dw.size.y()),
        ),
        origin: (
            layer.attributes.layer_position.x(),
            layer.attributes.layer_position.y(),
        ),
        size: (layer.size.x(), layer.size.y()),
        r: f32s("R"),
        g: f32s("G"),
        b: f32s("B"),
        spp,
        text,
    }
}

/// Panics unless `a` and `b` have the same windows and bit-identical R, G, B and spp; the
/// message names the first differing pixel and how many differ.
fn assert_same_pixels(a: &Part, b: &Part, what: &str) {
    assert_eq!(
        (a.display, a.origin, a.size),
        (b.display, b.origin, b.size),
        "{what}: windows (display, data origin, data size) of {} and {} differ",
        a.path.display(),
        b.path.display()
    );
    let differing: Vec<usize> = (0..a.spp.len())
        .filter(|&i| !a.same_pixel(i, b, i))
        .collect();
    if let Some(&i) = differing.first() {
        let (x, y) = a.coords(i);
        panic!(
            "{what}: {} of {} pixels differ; first at ({x}, {y}): {} has {}, {} has {}",
            differing.len(),
            a.spp.len(),
            a.path.display(),
            a.pixel(i),
            b.path.display(),
            b.pixel(i)
        );
    }
}

/// Panics unless every pixel of `part` is bit-identical to the same pixel of `full`.
fn assert_region_matches(part: &Part, full: &Part, what: &str) {
    assert_eq!(
        part.display,
        full.display,
        "{what}: display windows of {} and {} differ",
        part.path.display(),
        full.path.display()
    );
    for i in 0..part.spp.len() {
        let (x, y) = part.coords(i);
        let j = full.index(x, y).unwrap_or_else(|| {
            panic!(
                "{what}: pixel ({x}, {y}) of {} is outside {}",
                part.path.display(),
                full.path.display()
            )
        });
        assert!(
            part.same_pixel(i, full, j),
            "{what}: first differing pixel ({x}, {y}): {} has {}, {} has {}",
            part.path.display(),
            part.pixel(i),
            full.path.display(),
            full.pixel(j)
        );
    }
}

/// The sample count every pixel has; panics, naming the first odd pixel, unless uniform.
fn uniform_spp(part: &Part) -> u32 {
    let n = part.spp[0];
    if let Some(i) = part.spp.iter().position(|&s| s != n) {
        let (x, y) = part.coords(i);
        panic!(
            "{}: spp is not uniform: pixel (0, 0) of the data window has {n}, ({x}, {y}) has {}",
            part.path.display(),
            part.spp[i]
        );
    }
    n
}

/// Panics unless the two files hold the same bytes, naming the first differing offset.
fn assert_same_bytes(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    if x != y {
        let first = x.iter().zip(&y).position(|(p, q)| p != q);
        panic!(
            "{} ({} bytes) and {} ({} bytes) differ; first differing byte: {first:?}",
            a.display(),
            x.len(),
            b.display(),
            y.len()
        );
    }
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    assert!(
        bytes.len() >= 24 && bytes.starts_with(b"\x89PNG"),
        "{} is not a PNG",
        path.display()
    );
    let be = |o: usize| u32::from_be_bytes(bytes[o..o + 4].try_into().unwrap());
    (be(16), be(20))
}

// ---------------------------------------------------------------------------------------------
// Running weft.

fn s(p: &Path) -> &str {
    p.to_str().expect("scratch paths are UTF-8")
}

/// Runs `weft args...` to its end, failing the test (and killing the process) if that takes
/// longer than `timeout`: a render that ignores its budget or target must not hang CI.
fn weft_within(args: &[&str], timeout: Duration) -> Run {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let name = format!("run{}", RUNS.fetch_add(1, Ordering::Relaxed));
    spawn_weft(args, &name).wait_timeout(timeout)
}

/// `weft render args...`.
fn render(args: &[&str]) -> Run {
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    weft_within(&all, PATIENCE)
}

/// `weft merge args...`.
fn merge(args: &[&str]) -> Run {
    let mut all = vec!["merge"];
    all.extend_from_slice(args);
    weft_within(&all, PATIENCE)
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

/// Panics unless `run` exited 1 with an `error:` message containing `keyword` and naming one
/// of `names`.
#[track_caller]
fn assert_refused(run: &Run, what: &str, keyword: &str, names: &[&Path]) {
    assert_eq!(
        run.status.code(),
        Some(1),
        "{what}: expected exit 1; stderr:\n{}",
        run.stderr
    );
    assert!(
        run.stderr.contains("error:"),
        "{what}: no 'error:' on stderr:\n{}",
        run.stderr
    );
    assert!(
        run.stderr.contains(keyword),
        "{what}: the message should contain '{keyword}'; stderr:\n{}",
        run.stderr
    );
    if !names.is_empty() {
        assert!(
            names.iter().any(|n| run.stderr.contains(s(n))),
            "{what}: the message should name {names:?}; stderr:\n{}",
            run.stderr
        );
    }
}

#[track_caller]
fn assert_absent(paths: &[&Path], what: &str) {
    for p in paths {
        assert!(!p.exists(), "{what}: {} was written", p.display());
    }
}

/// Removes leftovers of an earlier run with the same names.
fn clean(paths: &[&Path]) {
    for p in paths {
        let _ = std::fs::remove_file(p);
    }
}

/// A fresh scratch directory.
fn scratch_dir(name: &str) -> PathBuf {
    let dir = scratch(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of the Cornell box in `dir` with the light's radiance changed from `17, 12, 4` to
/// `radiance`; with `radiance` = `17, 12, 4` an identical copy.
fn cornell_copy(dir: &Path, radiance: &str) -> PathBuf {
    let xml = std::fs::read_to_string(CORNELL).unwrap();
    let original = r#"value="17, 12, 4""#;
    assert!(xml.contains(original), "the Cornell box's light changed");
    let path = dir.join("cornell-box.xml");
    std::fs::write(
        &path,
        xml.replace(original, &format!(r#"value="{radiance}""#)),
    )
    .unwrap();
    path
}

// ---------------------------------------------------------------------------------------------
// 1 and 2: interrupt, resume, bit-identical result.

/// Resolution and spp of the interrupted renders: about 4-6 s on two cores in release, long
/// enough that the signal surely lands mid-render, short enough for CI.
const KILL_RES: &str = "48x36";
const KILL_SPP: u32 = 1536;

/// The uninterrupted render of the interrupt tests' command, with one thread (the
/// interrupted ones use two): shared by both tests, rendered once.
fn uninterrupted_reference() -> &'static Part {
    static REFERENCE: OnceLock<Part> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let out = scratch("uninterrupted.exr");
        clean(&[&out]);
        let spp = KILL_SPP.to_string();
        let run = render(&[
            CORNELL,
            "--resolution",
            KILL_RES,
            "--spp",
            &spp,
            "--threads",
            "1",
            "-o",
            s(&out),
        ]);
        assert_ok(&run, "the uninterrupted reference render");
        let part = read_part(&out);
        assert_eq!(uniform_spp(&part), KILL_SPP, "the reference's spp");
        part
    })
}

/// Starts the interrupt tests' render writing `out` and a checkpoint every `every`, and
/// waits until the checkpoint exists.
fn start_checkpointed_render(out: &Path, ckpt: &Path, every: &str, name: &str) -> common::Running {
    clean(&[out, ckpt, &out.with_extension("png")]);
    let spp = KILL_SPP.to_string();
    let mut running = spawn_weft(
        &[
            "render",
            CORNELL,
            "--resolution",
            KILL_RES,
            "--spp",
            &spp,
            "--threads",
            "2",
            "--checkpoint-every",
            every,
            "-o",
            s(out),
        ],
        name,
    );
    running.wait_for_file(ckpt, PATIENCE);
    assert!(
        running.try_status().is_none(),
        "`{}` ended right after its first checkpoint: the render is too short to interrupt; \
         stderr:\n{}",
        running.command(),
        running.stderr_so_far()
    );
    running
}

#[test]
fn sigint_then_resume_is_bit_identical_to_an_uninterrupted_render() {
    let out = scratch("sigint.exr");
    let ckpt = scratch("sigint.ckpt");
    // Passes last up to the checkpoint interval. With `0s` every pass would be one sample
    // (a few ms) followed by a checkpoint write (longer), so the signal would mostly land
    // between passes and a first signal that wrongly stops the pass in flight would go
    // unseen; with 250ms passes it lands mid-pass almost always.
    let mut running = start_checkpointed_render(&out, &ckpt, "250ms", "sigint");
    // Interrupt hundreds of samples in, not right after the first pass: a checkpoint that
    // lost precision (say, sums stored as f32) is still exact after one or two samples.
    std::thread::sleep(Duration::from_millis(300));
    running.signal("INT");
    let run = running.wait_timeout(PATIENCE);
    assert_ok(&run, "the render after SIGINT");
    let hint = format!("weft render --resume {}", ckpt.display());
    assert!(
        run.stderr.contains(&hint),
        "no resume hint '{hint}' on stderr:\n{}",
        run.stderr
    );
    assert!(ckpt.exists(), "no checkpoint after SIGINT");

    // The image written at the interrupt: a complete pass count, below the target.
    let partial = read_part(&out);
    let n = uniform_spp(&partial);
    assert!(
        (1..KILL_SPP).contains(&n),
        "the image written at SIGINT has {n} spp, expected 1..{KILL_SPP}"
    );

    let resumed = render(&["--resume", s(&ckpt), "-o", s(&out)]);
    assert_ok(&resumed, "the resumed render");
    assert!(
        !ckpt.exists(),
        "the checkpoint {} is still there after the resumed render reached its target",
        ckpt.display()
    );
    let done = read_part(&out);
    assert_same_pixels(
        &done,
        uninterrupted_reference(),
        "SIGINT + resume vs uninterrupted",
    );
}

#[test]
fn sigkill_after_a_checkpoint_then_resume_is_bit_identical() {
    let out = scratch("sigkill.exr");
    let ckpt = scratch("sigkill.ckpt");
    // A checkpoint after every pass: the kill likely lands in a checkpoint write.
    let mut running = start_checkpointed_render(&out, &ckpt, "0s", "sigkill");
    // Let tens of passes and checkpoint writes happen, so the kill can land in one and the
    // checkpoint holds many samples (see the SIGINT test).
    std::thread::sleep(Duration::from_millis(1000));
    running.signal("KILL");
    let run = running.wait_timeout(PATIENCE);
    assert_eq!(
        run.status.signal(),
        Some(9),
        "the render should have died of SIGKILL (it ended {}); stderr:\n{}",
        run.status,
        run.stderr
    );

    let resumed = render(&["--resume", s(&ckpt), "-o", s(&out), "--threads", "2"]);
    assert_ok(&resumed, "resuming the checkpoint left by SIGKILL");
    assert!(
        !ckpt.exists(),
        "the checkpoint {} is still there after the resumed render reached its target",
        ckpt.display()
    );
    let done = read_part(&out);
    assert_same_pixels(
        &done,
        uninterrupted_reference(),
        "SIGKILL + resume vs uninterrupted",
    );
}

// ---------------------------------------------------------------------------------------------
// 3: refused checkpoints.

/// Renders a small image with a time budget far below its spp target, leaving a checkpoint.
fn checkpoint_of(scene: &str, out: &Path) -> PathBuf {
    let ckpt = out.with_extension("ckpt");
    clean(&[out, &ckpt]);
    let run = render(&[
        scene,
        "--resolution",
        "16x12",
        "--spp",
        "1000000",
        "--time",
        "200ms",
        "--threads",
        "2",
        "-o",
        s(out),
    ]);
    assert_ok(&run, "the render leaving a checkpoint");
    assert!(
        ckpt.exists(),
        "no checkpoint {} after the time budget ended; stderr:\n{}",
        ckpt.display(),
        run.stderr
    );
    ckpt
}

#[test]
fn corrupted_checkpoints_and_recorded_flags_are_refused() {
    let dir = scratch_dir("refusals");
    let ckpt = checkpoint_of(CORNELL, &dir.join("good.exr"));
    let bytes = std::fs::read(&ckpt).unwrap();
    let len = bytes.len();
    assert!(len > 64, "a checkpoint of {len} bytes is implausibly small");

    // Each bad copy is resumed into its own output, which must not appear.
    let refuse = |name: &str, contents: &[u8], keyword: &str| {
        let bad = dir.join(format!("{name}.ckpt"));
        std::fs::write(&bad, contents).unwrap();
        let out = dir.join(format!("{name}-out.exr"));
        let run = render(&["--resume", s(&bad), "-o", s(&out)]);
        assert_refused(&run, &format!("resuming {name}"), keyword, &[&bad]);
        assert_absent(&[&out, &out.with_extension("png")], name);
    };

    // Truncated: header-sized, a third, half, all but one byte.
    for cut in [24, len / 3, len / 2, len - 1] {
        refuse(&format!("truncated-{cut}"), &bytes[..cut], "truncated");
    }
    // Wrong magic.
    let mut magic = bytes.clone();
    for b in &mut magic[..4] {
        *b ^= 0x5a;
    }
    refuse("magic", &magic, "not a weft checkpoint");
    // One byte flipped in the middle (pixel data): only the checksum can tell.
    let mut flipped = bytes.clone();
    flipped[len / 2] ^= 0x01;
    refuse("flipped", &flipped, "checksum");

    // A flag that changes pixels is recorded in the checkpoint and refused with --resume
    // (any failure will do: no exit code is promised for this one).
    let out = dir.join("seed-out.exr");
    let run = render(&["--resume", s(&ckpt), "--seed", "7", "-o", s(&out)]);
    assert!(
        !run.status.success()
            && run.stderr.contains("--seed")
            && run.stderr.contains("recorded in the checkpoint"),
        "--seed with --resume should fail naming --seed as recorded in the checkpoint; \
         it ended {} with stderr:\n{}",
        run.status,
        run.stderr
    );
    assert_absent(&[&out], "--seed with --resume");

    // The intact checkpoint still resumes: the refusals above were about the corruption.
    let out = dir.join("good-resumed.exr");
    let run = render(&["--resume", s(&ckpt), "--time", "100ms", "-o", s(&out)]);
    assert_ok(&run, "resuming the intact checkpoint");
    assert!(
        out.exists(),
        "the intact checkpoint's resume wrote no image"
    );
}

#[test]
fn a_checkpoint_of_a_scene_since_edited_is_refused() {
    let dir = scratch_dir("scene-changed");
    let scene = cornell_copy(&dir, "17, 12, 4");
    let ckpt = checkpoint_of(s(&scene), &dir.join("render.exr"));

    // One number of the scene file changes: the light's blue radiance.
    cornell_copy(&dir, "17, 12, 5");
    let out = dir.join("edited-out.exr");
    let run = render(&["--resume", s(&ckpt), "-o", s(&out)]);
    assert_refused(
        &run,
        "resuming after editing the scene",
        "scene has changed",
        &[&ckpt],
    );
    assert_absent(&[&out, &out.with_extension("png")], "edited scene");

    // Restored, the same checkpoint resumes.
    cornell_copy(&dir, "17, 12, 4");
    let out = dir.join("restored-out.exr");
    let run = render(&["--resume", s(&ckpt), "--time", "100ms", "-o", s(&out)]);
    assert_ok(&run, "resuming after restoring the scene");
    assert!(out.exists(), "the restored scene's resume wrote no image");
}

// ---------------------------------------------------------------------------------------------
// 4: tiles and crops.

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
    clean(&[out]);
    let mut args = vec![
        scene,
        "--resolution",
        res,
        "--spp",
        TILE_SPP,
        "--threads",
        "2",
        "-o",
        s(out),
    ];
    args.extend_from_slice(extra);
    let run = render(&args);
    assert_ok(&run, &format!("rendering {} {extra:?}", out.display()));
    read_part(out)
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
// 5: seed-offset batches.

const BATCH_RES: &str = "32x24";

fn render_batch(dir: &Path, name: &str, spp: &str, offset: Option<&str>) -> Part {
    let out = dir.join(format!("{name}.exr"));
    let mut args = vec![
        CORNELL,
        "--resolution",
        BATCH_RES,
        "--spp",
        spp,
        "--threads",
        "2",
        "-o",
        s(&out),
    ];
    if let Some(k) = offset {
        args.extend(["--seed-offset", k]);
    }
    let run = render(&args);
    assert_ok(&run, &format!("rendering batch {name}"));
    read_part(&out)
}

/// R + G + B of every pixel.
fn sums(p: &Part) -> Vec<f64> {
    (0..p.spp.len())
        .map(|i| p.r[i] as f64 + p.g[i] as f64 + p.b[i] as f64)
        .collect()
}

#[test]
fn seed_offset_batches_merge_into_an_unbiased_image_with_exact_counts() {
    let dir = scratch_dir("batches");
    let plain8 = render_batch(&dir, "plain8", "8", None);
    let a = render_batch(&dir, "offset0-spp8", "8", Some("0"));
    let b = render_batch(&dir, "offset1-spp24", "24", Some("1"));
    let plain32 = render_batch(&dir, "plain32", "32", None);

    // Offset 0 is exactly the plain render.
    assert_same_pixels(&a, &plain8, "--seed-offset 0 vs no --seed-offset");
    assert_eq!(a.meta("seedOffset"), "0", "batch a's seed offset");
    assert_eq!(b.meta("seedOffset"), "1", "batch b's seed offset");

    let merged_path = dir.join("merged.exr");
    let run = merge(&[s(&a.path), s(&b.path), "-o", s(&merged_path)]);
    assert_ok(&run, "merging the two batches");
    let m = read_part(&merged_path);
    assert_eq!(
        (m.display, m.origin, m.size),
        (a.display, a.origin, a.size),
        "merged windows"
    );
    assert_eq!(uniform_spp(&m), 32, "merged spp = 8 + 24");

    // The merge weights by sample count: m = (8 a + 24 b) / 32, up to f32 rounding.
    for i in 0..m.spp.len() {
        for (c, (mv, av, bv)) in [(&m.r, &a.r, &b.r), (&m.g, &a.g, &b.g), (&m.b, &a.b, &b.b)]
            .into_iter()
            .enumerate()
        {
            let want = (8.0 * av[i] as f64 + 24.0 * bv[i] as f64) / 32.0;
            let got = mv[i] as f64;
            assert!(
                (got - want).abs() <= 1e-5 * want.abs() + 1e-30,
                "merged pixel {:?} channel {}: {got:e}, but (8 * {:e} + 24 * {:e}) / 32 = {want:e}",
                m.coords(i),
                ["R", "G", "B"][c],
                av[i],
                bv[i]
            );
        }
    }

    // Unbiased: against the plain 32 spp render, the per-pixel difference d has mean ~0.
    // Pixels are independent, so the standard error of mean(d) over n pixels is
    // sd(d) / sqrt(n), with sd(d) the spread of d across pixels (it estimates the average
    // per-pixel noise; d's own mean is ~0 so it is not inflated by the image's content).
    // |z| < 5 per channel; the seeds are fixed, so this cannot flake: it either holds or is a
    // bias of at least 5 standard errors.
    for (c, (mv, pv)) in [(&m.r, &plain32.r), (&m.g, &plain32.g), (&m.b, &plain32.b)]
        .into_iter()
        .enumerate()
    {
        let d: Vec<f64> = mv
            .iter()
            .zip(pv)
            .map(|(x, y)| *x as f64 - *y as f64)
            .collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let se = (var / n).sqrt();
        assert!(
            se > 0.0 && mean.abs() < 5.0 * se,
            "channel {}: merged batches minus plain 32 spp has mean {mean:e}, standard error \
             {se:e} (z = {:.2}): the batches are biased",
            ["R", "G", "B"][c],
            mean / se
        );
    }

    // Independent: offset 1 with 8 spp is not offset 0's 8 samples again. The pixels
    // differ, and their noise (against a separate 256 spp batch) is uncorrelated:
    // correlation ~ 0 +- 1/sqrt(768) for independent batches (plus ~0.03 from the
    // reference's own noise), near 1 if the batches share most samples.
    let b8 = render_batch(&dir, "offset1-spp8", "8", Some("1"));
    let differing = (0..a.spp.len())
        .filter(|&i| !a.same_pixel(i, &b8, i))
        .count();
    assert!(
        differing * 2 > a.spp.len(),
        "only {differing} of {} pixels differ between --seed-offset 0 and 1 at 8 spp",
        a.spp.len()
    );
    let reference = sums(&render_batch(&dir, "offset5-spp256", "256", Some("5")));
    let ea: Vec<f64> = sums(&a)
        .iter()
        .zip(&reference)
        .map(|(x, r)| x - r)
        .collect();
    let eb: Vec<f64> = sums(&b8)
        .iter()
        .zip(&reference)
        .map(|(x, r)| x - r)
        .collect();
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
    let rho = dot(&ea, &eb) / (dot(&ea, &ea) * dot(&eb, &eb)).sqrt();
    assert!(
        rho < 0.3,
        "the noise of --seed-offset 0 and 1 is correlated ({rho:.3}): the batches share samples"
    );
}

// ---------------------------------------------------------------------------------------------
// 6: time budgets.

#[test]
fn a_time_budget_ends_the_render_with_a_consistent_image_and_a_checkpoint() {
    let out = scratch("time.exr");
    let ckpt = scratch("time.ckpt");
    clean(&[&out, &ckpt]);
    let target: u32 = 100_000_000;
    let start = Instant::now();
    let run = weft_within(
        &[
            "render",
            CORNELL,
            "--resolution",
            "24x18",
            "--spp",
            &target.to_string(),
            "--time",
            "1s",
            "--threads",
            "2",
            "-o",
            s(&out),
        ],
        Duration::from_secs(20),
    );
    let took = start.elapsed();
    assert_ok(&run, "--time 1s");
    assert!(took < Duration::from_secs(20), "--time 1s took {took:?}");
    assert!(
        took > Duration::from_millis(500),
        "--time 1s ended after {took:?}: the budget was not used"
    );
    let hint = format!("weft render --resume {}", ckpt.display());
    assert!(
        run.stderr.contains(&hint),
        "no resume hint '{hint}' on stderr:\n{}",
        run.stderr
    );
    assert!(
        ckpt.exists(),
        "no checkpoint {} after --time",
        ckpt.display()
    );
    let part = read_part(&out);
    let n = uniform_spp(&part);
    assert!(
        (1..target).contains(&n),
        "the image after --time 1s has {n} spp, expected 1..{target}"
    );
}
