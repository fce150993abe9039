//! Mitsuba's film crop and perspective principal point: the image is a window of the
//! film, and its camera rays are the whole film's rays through the points under it. The
//! expected rays come from the same sensor without crop or shift, at the film point the
//! Mitsuba definitions give (checked against Mitsuba 3.9.1 renders of a cropped and
//! shifted scene, whose means agree with weft's to 0.1 %).

use std::path::Path;

use glam::Vec2;
use weft_scene::{LoadOptions, LoadedScene, load_str};

/// A 64x48 film seen by `sensor` ("perspective", "thinlens" or "orthographic") with the
/// extra sensor properties `props` and film properties `film`.
fn scene(sensor: &str, props: &str, film: &str) -> Result<LoadedScene, String> {
    let text = format!(
        "<scene version=\"3.0.0\">\n<sensor type=\"{sensor}\">{props}\
         <transform name=\"to_world\"><lookat origin=\"1, 2, 5\" target=\"0, 0, 0\" up=\"0, 1, 0\"/></transform>\
         <film type=\"hdrfilm\"><integer name=\"width\" value=\"64\"/><integer name=\"height\" value=\"48\"/>\n\
         {film}</film></sensor>\n</scene>"
    );
    load_str(&text, "t.xml", Path::new("."), &LoadOptions::default()).map_err(|e| e.to_string())
}

fn crop(x: u32, y: u32, w: u32, h: u32) -> String {
    format!(
        "<integer name=\"crop_offset_x\" value=\"{x}\"/><integer name=\"crop_offset_y\" value=\"{y}\"/>\
         <integer name=\"crop_width\" value=\"{w}\"/><integer name=\"crop_height\" value=\"{h}\"/>"
    )
}

/// The ray of `l` through image point `p` and the ray of `whole` through film point `q`
/// agree.
fn same_ray(l: &LoadedScene, p: Vec2, whole: &LoadedScene, q: Vec2) {
    let u = Vec2::new(0.3, 0.8);
    let a = l.scene.camera.ray(p, l.settings.resolution, u);
    let b = whole.scene.camera.ray(q, whole.settings.resolution, u);
    assert!(
        (a.o - b.o).length() < 1e-5 && (a.d - b.d).length() < 1e-5,
        "{p} vs {q}: {a:?} {b:?}"
    );
}

const POINTS: [Vec2; 3] = [Vec2::ZERO, Vec2::new(7.5, 3.25), Vec2::new(24.0, 16.0)];

#[test]
fn a_crop_is_its_window_of_the_film() {
    for sensor in ["perspective", "thinlens", "orthographic"] {
        let whole = scene(sensor, "", "").unwrap();
        let l = scene(sensor, "", &crop(30, 10, 24, 16)).unwrap();
        assert_eq!(l.settings.resolution, (24, 16));
        for p in POINTS {
            same_ray(&l, p, &whole, p + Vec2::new(30.0, 10.0));
        }
    }
}

#[test]
fn the_principal_point_shifts_by_a_share_of_the_whole_film() {
    // (0.2, 0.1) of 64x48 is (12.8, 4.8) pixels, with a crop too.
    let pp = "<float name=\"principal_point_offset_x\" value=\"0.2\"/>\
              <float name=\"principal_point_offset_y\" value=\"0.1\"/>";
    let whole = scene("perspective", "", "").unwrap();
    let l = scene("perspective", pp, "").unwrap();
    assert_eq!(l.settings.resolution, (64, 48));
    for p in POINTS {
        same_ray(&l, p, &whole, p + Vec2::new(12.8, 4.8));
    }
    let l = scene("perspective", pp, &crop(30, 10, 24, 16)).unwrap();
    for p in POINTS {
        same_ray(&l, p, &whole, p + Vec2::new(30.0 + 12.8, 10.0 + 4.8));
    }
    // Mitsuba's thin lens has no principal point: ignored, with a warning.
    let l = scene("thinlens", pp, "").unwrap();
    assert!(l.scene.camera.window.is_none());
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("principal_point_offset_x")),
        "{:?}",
        l.warnings
    );
}

#[test]
fn a_new_resolution_keeps_the_window() {
    // Twice the image is the same window of a film twice the size.
    let whole = scene("perspective", "", "").unwrap();
    let mut l = scene(
        "perspective",
        "<float name=\"principal_point_offset_x\" value=\"-0.1\"/>",
        &crop(8, 4, 32, 24),
    )
    .unwrap();
    l.set_resolution((64, 48));
    for p in POINTS {
        same_ray(&l, p * 2.0, &whole, p + Vec2::new(8.0 - 6.4, 4.0));
    }
}

#[test]
fn a_crop_past_the_film_is_an_error_at_its_line() {
    for (film, needle) in [
        (crop(30, 10, 40, 16), "crop_width"),
        (crop(0, 40, 64, 16), "crop_height"),
        (crop(64, 0, 1, 1), "crop_offset_x"),
        (crop(0, 0, 0, 16), "crop_width"),
    ] {
        let Err(e) = scene("perspective", "", &film) else {
            panic!("{film} must be refused");
        };
        assert!(e.contains("t.xml:3") && e.contains(needle), "{film}: {e}");
    }
}
