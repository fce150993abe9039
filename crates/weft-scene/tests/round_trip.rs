//! The default scene built in code and `scenes/default.xml` are the same scene: same
//! settings, same camera, and the same image bit for bit at a fixed seed.

use std::path::PathBuf;

use weft_render::{RenderSettings, render};
use weft_render::{default_scene, default_settings};
use weft_scene::{LoadOptions, load_file};

fn scenes() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

#[test]
fn default_xml_renders_the_built_in_scene_bit_for_bit() {
    let loaded = load_file(&scenes().join("default.xml"), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    // The file asks for exactly the built-in settings.
    let (a, b) = (&loaded.settings, &default_settings());
    assert_eq!(a.resolution, b.resolution);
    assert_eq!(a.spp, b.spp);
    assert_eq!(a.seed, b.seed);
    assert_eq!(a.max_depth, b.max_depth);
    assert_eq!(a.rr_depth, b.rr_depth);
    assert_eq!(a.filter, b.filter);
    assert_eq!(a.output, b.output);

    let code = default_scene().unwrap();
    let file = loaded.scene;
    assert_eq!(file.triangle_count(), code.triangle_count());
    assert_eq!(file.materials.len(), code.materials.len());
    assert_eq!(file.lights.len(), code.lights.len());
    let (c1, c2) = (&file.camera, &code.camera);
    assert_eq!(
        (c1.origin, c1.right, c1.up, c1.forward),
        (c2.origin, c2.right, c2.up, c2.forward)
    );

    let settings = RenderSettings {
        resolution: (48, 27),
        spp: 2,
        seed: 7,
        threads: Some(2),
        ..default_settings()
    };
    let (img_file, _) = render(&file, &settings, &|_, _| {}).unwrap();
    let (img_code, _) = render(&code, &settings, &|_, _| {}).unwrap();
    let differing = img_file
        .pixels
        .iter()
        .zip(&img_code.pixels)
        .filter(|(a, b)| a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits))
        .count();
    assert_eq!(
        differing,
        0,
        "{differing} of {} pixels differ",
        img_code.pixels.len()
    );
    // The image is not trivially equal because it is empty.
    let mean = img_code.mean();
    assert!(mean.iter().all(|&m| m > 0.01), "{mean:?}");
}

#[test]
fn defines_override_defaults() {
    let options = LoadOptions {
        defines: vec![("spp".into(), "3".into()), ("width".into(), "40".into())],
    };
    let loaded = load_file(&scenes().join("default.xml"), &options).unwrap();
    assert_eq!(loaded.settings.spp, 3);
    assert_eq!(loaded.settings.resolution, (40, 540));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn an_unused_define_is_reported() {
    let options = LoadOptions {
        defines: vec![("spq".into(), "3".into())],
    };
    let loaded = load_file(&scenes().join("default.xml"), &options).unwrap();
    assert_eq!(loaded.settings.spp, 32);
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    assert!(
        loaded.warnings[0].contains("'spq'"),
        "{:?}",
        loaded.warnings
    );
}
