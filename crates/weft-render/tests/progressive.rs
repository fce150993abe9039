//! Progressive rendering is exact: however samples are split into passes, interrupted,
//! checkpointed, resumed or cut into regions, the pixels are the bits of one plain render.

mod common;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use common::satin_drape;
use weft_render::{
    Checkpoint, CheckpointRef, Film, PassStats, Region, RenderSettings, Renderer, Scene, render,
};

const SIZE: (u32, u32) = (40, 30);

fn settings(threads: usize) -> RenderSettings {
    RenderSettings {
        resolution: SIZE,
        spp: 12,
        seed: 5,
        threads: Some(threads),
        tile_size: 8,
        ..Default::default()
    }
}

/// The bits of an image's means and variances.
fn bits(film: &Film) -> Vec<u32> {
    common::image_bits(&film.image())
}

fn plain(scene: &Scene) -> Vec<u32> {
    let (img, _) = render(scene, &settings(2), &|_, _| {}).unwrap();
    common::image_bits(&img)
}

#[test]
fn any_split_into_passes_gives_the_plain_render() {
    let scene = satin_drape();
    let expected = plain(&scene);
    let never = AtomicBool::new(false);
    for (threads, targets) in [(1, vec![1, 2, 3, 12]), (2, vec![5, 12]), (2, vec![12, 12])] {
        let r = Renderer::new(&scene, &settings(threads)).unwrap();
        let mut film = r.film(Region::full(SIZE)).unwrap();
        for t in &targets {
            r.pass(&mut film, *t, &never, &|_, _| {}).unwrap();
        }
        assert_eq!(film.spp_range(), (12, 12));
        assert!(
            bits(&film) == expected,
            "passes {targets:?} on {threads} threads differ from one pass"
        );
    }
}

#[test]
fn an_aborted_pass_keeps_exact_counts_and_resumes_through_a_checkpoint() {
    let scene = satin_drape();
    let expected = plain(&scene);
    let r = Renderer::new(&scene, &settings(2)).unwrap();
    let mut film = r.film(Region::full(SIZE)).unwrap();
    let never = AtomicBool::new(false);
    r.pass(&mut film, 3, &never, &|_, _| {}).unwrap();
    // Abort the next pass part-way: after a few tiles, the workers stop at the next pixel.
    let abort = AtomicBool::new(false);
    let tiles = AtomicU64::new(0);
    let stats = r
        .pass(&mut film, 12, &abort, &|_, _| {
            if tiles.fetch_add(1, Ordering::SeqCst) >= 4 {
                abort.store(true, Ordering::SeqCst);
            }
        })
        .unwrap();
    assert!(stats.aborted);
    let (lo, hi) = film.spp_range();
    assert_eq!(
        (lo, hi),
        (3, 12),
        "the abort left a mix of finished and unfinished pixels"
    );

    // Through the checkpoint format and back, then finish.
    let bytes = CheckpointRef {
        scene_hash: [7; 16],
        job: "test",
        film: &film,
        stats: PassStats::default(),
    }
    .to_bytes();
    let restored = Checkpoint::from_bytes(&bytes).unwrap();
    assert_eq!(restored.film.accumulators(), film.accumulators());
    let mut film = restored.film;
    r.pass(&mut film, 12, &never, &|_, _| {}).unwrap();
    assert!(bits(&film) == expected, "the resumed render differs");
}

#[test]
fn regions_hold_the_plain_renders_pixels() {
    let scene = satin_drape();
    let (full, _) = render(&scene, &settings(2), &|_, _| {}).unwrap();
    let r = Renderer::new(&scene, &settings(1)).unwrap();
    let region = Region {
        x0: 5,
        y0: 7,
        x1: 33,
        y1: 19,
    };
    let mut film = r.film(region).unwrap();
    r.pass(&mut film, 12, &AtomicBool::new(false), &|_, _| {})
        .unwrap();
    let img = film.image();
    for y in region.y0..region.y1 {
        for x in region.x0..region.x1 {
            let a = img.pixels[((y - region.y0) * region.width() + x - region.x0) as usize];
            let b = full.pixels[(y * SIZE.0 + x) as usize];
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits),
                "pixel ({x}, {y})"
            );
        }
    }
}

#[test]
fn seed_offsets_give_independent_batches_and_offset_zero_is_the_plain_render() {
    let scene = satin_drape();
    let expected = plain(&scene);
    let batch = |offset: u64| {
        let s = RenderSettings {
            seed_offset: offset,
            ..settings(2)
        };
        let r = Renderer::new(&scene, &s).unwrap();
        let mut film = r.film(Region::full(SIZE)).unwrap();
        r.pass(&mut film, 12, &AtomicBool::new(false), &|_, _| {})
            .unwrap();
        film
    };
    assert!(bits(&batch(0)) == expected);
    let (a, b) = (batch(1).image(), batch(2).image());
    // Independent batches: most pixels differ (all but those that see only the background).
    let differ = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| p != q)
        .count();
    assert!(
        differ > a.pixels.len() / 2,
        "{differ} of {} pixels differ",
        a.pixels.len()
    );
    // The same means within noise: the image means agree to a few standard errors.
    let (ma, sa) = (a.mean(), a.mean_standard_error());
    let (mb, sb) = (b.mean(), b.mean_standard_error());
    for c in 0..3 {
        let z = (ma[c] - mb[c]) / (sa[c] * sa[c] + sb[c] * sb[c]).sqrt();
        assert!(
            z.abs() < 4.0,
            "channel {c}: {} against {} (z = {z})",
            ma[c],
            mb[c]
        );
    }
}
