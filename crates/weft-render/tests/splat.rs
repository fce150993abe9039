//! A Gaussian film splats each sample onto every pixel its filter reaches: the pixels of a
//! constant scene are that constant exactly, and the image after n samples per pixel is
//! the same bits for any thread count, tile size, split into passes, abort and checkpoint,
//! or region.

mod common;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use common::satin_drape;
use glam::Vec3;
use weft_render::{
    Camera, Checkpoint, CheckpointRef, Emission, Film, Filter, Material, Mesh, Part, PartInfo,
    PassStats, Reconstruction, Region, RenderSettings, Renderer, Rgb, Scene, SceneBuilder, merge,
    render,
};

const SIZE: (u32, u32) = (37, 29);

/// Mitsuba's default Gaussian: margin 2.
const GAUSSIAN: Filter = Filter::Gaussian {
    radius: 2.0,
    sigma: 0.5,
};

fn settings(threads: usize, tile_size: u32) -> RenderSettings {
    RenderSettings {
        resolution: SIZE,
        spp: 8,
        seed: 11,
        threads: Some(threads),
        tile_size,
        filter: GAUSSIAN,
        ..Default::default()
    }
}

fn bits(film: &Film) -> Vec<u32> {
    common::image_bits(&film.image())
}

fn film_after(scene: &Scene, s: &RenderSettings, region: Region, targets: &[u32]) -> Film {
    let r = Renderer::new(scene, s).unwrap();
    let mut film = r.film(region).unwrap();
    assert_eq!(film.reconstruction(), Reconstruction::Splat);
    for &t in targets {
        r.pass(&mut film, t, &AtomicBool::new(false), &|_, _| {})
            .unwrap();
    }
    film
}

#[test]
fn a_constant_scene_is_the_constant_in_every_pixel() {
    // Inside a black sphere emitting e on both sides, every camera ray sees e. The
    // weighted mean of equal values is the value: exactly, for values that are powers of
    // two (every product and sum is then e times the sums of the weights, scaled
    // exactly); and the variance 0. Every pixel, the image's edges and corners too, where
    // fewer samples reach a pixel.
    let e = Rgb::new(0.5, 0.25, 2.0);
    let mut b = SceneBuilder::new();
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::uv_sphere(1.0, 24, 12),
        black,
        Emission {
            radiance: e,
            two_sided: true,
        },
    );
    b.camera(Camera::perspective(
        Vec3::new(0.1, 0.2, -0.1),
        Vec3::new(1.0, 0.3, 0.2),
        Vec3::Z,
        90.0,
    ));
    let scene = b.build().unwrap();
    for filter in [GAUSSIAN, Filter::default()] {
        let s = RenderSettings {
            filter,
            ..settings(2, 8)
        };
        let (img, _) = render(&scene, &s, &|_, _| {}).unwrap();
        for (i, (p, v)) in img.pixels.iter().zip(&img.variance).enumerate() {
            assert_eq!(*p, e, "{filter:?}: pixel {i}");
            assert_eq!(*v, Rgb::ZERO, "{filter:?}: pixel {i}");
        }
    }
}

#[test]
fn threads_tiles_and_passes_give_the_same_bits() {
    let scene = satin_drape();
    let full = Region::full(SIZE);
    let expected = bits(&film_after(&scene, &settings(2, 8), full, &[8]));
    for (threads, tile, targets) in [
        (1, 8, vec![8]),
        (2, 64, vec![8]),
        (2, 5, vec![1, 4, 8]),
        (1, 3, vec![3, 8]),
        (2, 16, vec![8, 8]),
    ] {
        let film = film_after(&scene, &settings(threads, tile), full, &targets);
        assert_eq!(film.spp_range(), (8, 8));
        assert!(
            bits(&film) == expected,
            "{threads} threads, tiles of {tile}, passes {targets:?}: not the plain render's bits"
        );
    }
    // The default Gaussian (radius 1.5, margin 1) as well.
    let s = |threads, tile| RenderSettings {
        filter: Filter::default(),
        ..settings(threads, tile)
    };
    let a = bits(&film_after(&scene, &s(1, 64), full, &[1, 3, 4]));
    assert!(a == bits(&film_after(&scene, &s(2, 7), full, &[4])));
}

#[test]
fn an_aborted_pass_resumes_through_a_checkpoint_to_the_same_bits() {
    let scene = satin_drape();
    let s = settings(2, 8);
    let expected = bits(&film_after(&scene, &s, Region::full(SIZE), &[8]));
    let r = Renderer::new(&scene, &s).unwrap();
    let mut film = r.film(Region::full(SIZE)).unwrap();
    let never = AtomicBool::new(false);
    r.pass(&mut film, 2, &never, &|_, _| {}).unwrap();
    let abort = AtomicBool::new(false);
    let tiles = AtomicU64::new(0);
    let stats = r
        .pass(&mut film, 8, &abort, &|_, _| {
            if tiles.fetch_add(1, Ordering::SeqCst) >= 3 {
                abort.store(true, Ordering::SeqCst);
            }
        })
        .unwrap();
    assert!(stats.aborted);
    let (lo, hi) = film.spp_range();
    assert!(lo < 8 && hi == 8, "{lo}..{hi}");
    let bytes = CheckpointRef {
        scene_hash: [3; 16],
        job: "test",
        film: &film,
        stats: PassStats::default(),
    }
    .to_bytes();
    let restored = Checkpoint::from_bytes(&bytes).unwrap();
    assert_eq!(restored.film.reconstruction(), Reconstruction::Splat);
    assert_eq!(restored.film.accumulators(), film.accumulators());
    let mut film = restored.film;
    r.pass(&mut film, 8, &never, &|_, _| {}).unwrap();
    assert!(bits(&film) == expected, "the resumed render differs");

    // A film of the other kind (a box film, as an older weft's Gaussian checkpoint holds)
    // is refused, not continued.
    let mut boxed = Film::new(SIZE, Region::full(SIZE), 8).unwrap();
    let e = r.pass(&mut boxed, 8, &never, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("cannot be continued"), "{e}");
}

#[test]
fn region_parts_merge_into_the_whole_render_bit_for_bit() {
    let scene = satin_drape();
    let s = settings(2, 8);
    let info = |whole: Region| PartInfo {
        version: "test".into(),
        scene_hash: "abc".into(),
        batches: Vec::new(),
        whole: Some(whole),
        tile: None,
    };
    let full = Region::full(SIZE);
    let whole = Part::from_film(&film_after(&scene, &s, full, &[8]), info(full));
    // Three bands (as `--tile I/3`), and a left and right half of them, in other tiles.
    let cut = |x0, y0, x1, y1| Region { x0, y0, x1, y1 };
    let regions = [
        cut(0, 0, 37, 9),
        cut(0, 9, 20, 19),
        cut(20, 9, 37, 19),
        cut(0, 19, 37, 29),
    ];
    let parts: Vec<(String, Part)> = regions
        .iter()
        .map(|&r| {
            let s = RenderSettings {
                threads: Some(1),
                tile_size: 6,
                ..s.clone()
            };
            let film = film_after(&scene, &s, r, &[3, 8]);
            (r.to_string(), Part::from_film(&film, info(full)))
        })
        .collect();
    let merged = merge(&parts, false).unwrap();
    let pixel_bits = |p: &Part| -> Vec<[u32; 3]> {
        p.pixels
            .iter()
            .map(|c| c.to_array().map(f32::to_bits))
            .collect()
    };
    assert_eq!(merged.region, whole.region);
    assert!(pixel_bits(&merged) == pixel_bits(&whole));
    assert_eq!(merged.spp, whole.spp);
}
