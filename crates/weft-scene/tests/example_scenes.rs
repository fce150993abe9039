//! Every example scene in `scenes/` loads without error and renders a finite, lit image
//! at a tiny size; the Cornell box also checks Mitsuba's camera convention.

use std::path::PathBuf;

use weft_render::{Image, render};
use weft_scene::{LoadOptions, LoadedScene, load_file};

fn load(name: &str) -> LoadedScene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    let mut l = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    l.set_resolution((36, 24));
    l.settings.spp = 2;
    l.settings.threads = Some(2);
    l
}

fn render_it(l: &LoadedScene) -> Image {
    let (img, stats) = render(&l.scene, &l.settings, &|_, _| {}).unwrap();
    assert_eq!(stats.dropped, 0);
    assert!(img.pixels.iter().all(|p| p.is_finite()));
    let mean = img.mean();
    assert!(
        mean.iter().all(|&m| m > 1e-3),
        "the image is dark: {mean:?}"
    );
    img
}

/// Mean colour of the pixels whose x lies in `cols`.
fn region(img: &Image, cols: std::ops::Range<usize>) -> [f32; 3] {
    let mut s = [0f32; 3];
    let mut n = 0;
    for y in 0..img.height as usize {
        for x in cols.clone() {
            let p = img.pixels[y * img.width as usize + x];
            for c in 0..3 {
                s[c] += p[c];
            }
            n += 1;
        }
    }
    s.map(|v| v / n as f32)
}

#[test]
fn cornell_box_has_red_on_the_left_and_green_on_the_right() {
    let mut l = load("cornell-box.xml");
    l.set_resolution((32, 32));
    l.settings.spp = 8;
    let img = render_it(&l);
    let left = region(&img, 0..5);
    let right = region(&img, 27..32);
    assert!(left[0] > 2.0 * left[1], "left wall not red: {left:?}");
    assert!(right[1] > 1.5 * right[0], "right wall not green: {right:?}");
}

#[test]
fn satin_cushion_renders() {
    let l = load("satin-cushion.xml");
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    render_it(&l);
}

#[test]
fn velvet_under_an_environment_map_renders() {
    let l = load("velvet-envmap.xml");
    // The pillow has no uvs: one warning for the planar projection, naming the file.
    assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
    assert!(l.warnings[0].contains("pillow.obj") && l.warnings[0].contains("planar"));
    render_it(&l);
}
