//! The image is a function of the scene, the settings and the seed alone: bit-identical
//! for 1 and 2 threads and across runs, and different for a different seed.

mod common;

use common::satin_drape as scene;
use weft_render::{RenderSettings, Scene, render};

fn bits(s: &Scene, threads: usize, seed: u64) -> Vec<u32> {
    let settings = RenderSettings {
        resolution: (40, 30),
        spp: 4,
        seed,
        threads: Some(threads),
        tile_size: 8,
        ..Default::default()
    };
    let (img, _) = render(s, &settings, &|_, _| {}).unwrap();
    common::image_bits(&img)
}

#[test]
fn one_and_two_threads_give_identical_images() {
    let s = scene();
    assert_eq!(bits(&s, 1, 3), bits(&s, 2, 3));
}

#[test]
fn two_runs_give_identical_images_and_seeds_matter() {
    let s = scene();
    let a = bits(&s, 2, 3);
    assert_eq!(a, bits(&s, 2, 3));
    assert_ne!(a, bits(&s, 2, 4));
}
