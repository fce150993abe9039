//! Check 17 of the weave spec (section 11), the renderer's part: nothing changes without a
//! weave. No fabric of the example scenes (other than `weave-closeup.xml`) or of the
//! default scene has a `[weave]` or a transmission, so none becomes a woven cloth, and the
//! renderer takes none of the weave's paths (no differentials, no shadow ray looking for
//! gaps). And those paths change nothing for cloth without a weave: with a see-through
//! woven cloth added to a scene's materials (used by no object), every camera ray carries
//! differentials and every shadow ray may cross cloth, and each scene renders bit for bit
//! as without it. The command line's part (`weft bsdf eval` without `u,v` gives the bytes
//! of before) is weft-cli's `bsdf_weave` test.

use std::path::PathBuf;

use weft_bsdf::weave::{WeaveMatrix, WeaveParams, WovenCloth};
use weft_bsdf::{Rgb, preset};
use weft_render::{Image, Material, RenderSettings, Scene, default_scene, render};
use weft_scene::{LoadOptions, load_file};

fn bits(img: &Image) -> Vec<[u32; 3]> {
    img.pixels
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

fn render_bits(scene: &Scene, settings: &RenderSettings) -> Vec<[u32; 3]> {
    let (img, _) = render(scene, settings, &|_, _| {}).unwrap();
    bits(&img)
}

fn is_woven(scene: &Scene) -> bool {
    scene
        .materials
        .iter()
        .any(|m| matches!(m, Material::WovenCloth(_)))
}

/// A see-through woven cloth: its presence in a scene turns the weave's paths on.
fn see_through() -> Material {
    let p = preset("linen-plain").unwrap();
    let w = WeaveParams::new(WeaveMatrix::plain(), 50.0, 50.0);
    Material::woven_cloth(WovenCloth::new(&p, &p, Some(&w), Rgb::splat(0.5), 0.0).unwrap())
}

/// Renders `scene` as it is and with [`see_through`] added, and compares the bits.
fn renders_alike_with_the_weave_paths_on(name: &str, mut scene: Scene, settings: &RenderSettings) {
    assert!(!is_woven(&scene), "{name}: no fabric there has a weave");
    let before = render_bits(&scene, settings);
    scene.materials.push(see_through());
    assert!(is_woven(&scene));
    let after = render_bits(&scene, settings);
    let differ = before.iter().zip(&after).filter(|(a, b)| a != b).count();
    assert!(
        differ == 0,
        "{name}: {differ} of {} pixels change when the weave's paths are on",
        before.len()
    );
}

#[test]
fn scenes_without_a_weave_render_alike_with_the_weave_paths_on() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.ends_with(".xml").then_some(name)
        })
        .collect();
    names.sort();
    assert!(names.len() >= 6, "{names:?}");
    let mut woven = 0;
    for name in &names {
        let mut l = load_file(&dir.join(name), &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        if name == "weave-closeup.xml" {
            // The control: the one example with a [weave] is a woven cloth.
            assert!(is_woven(&l.scene));
            woven += 1;
            continue;
        }
        l.set_resolution((24, 16));
        l.settings.spp = 2;
        l.settings.threads = Some(2);
        renders_alike_with_the_weave_paths_on(name, l.scene, &l.settings);
    }
    assert_eq!(woven, 1);
    let settings = RenderSettings {
        resolution: (24, 16),
        spp: 2,
        threads: Some(2),
        ..weft_render::default_settings()
    };
    renders_alike_with_the_weave_paths_on("the default scene", default_scene().unwrap(), &settings);

    // Negative control: the same comparison sees the default scene's cloth woven (a
    // coarse plain weave, seen up close).
    let mut scene = default_scene().unwrap();
    let before = render_bits(&scene, &settings);
    let mut replaced = 0;
    for m in &mut scene.materials {
        if let Material::Cloth(c) = m {
            let w = WeaveParams::new(WeaveMatrix::plain(), 3.0, 3.0);
            let (front, back) = (c.cloth.front.params(), c.cloth.back.params());
            let woven = WovenCloth::new(front, back, Some(&w), Rgb::ZERO, c.cloth.rotation);
            *m = Material::woven_cloth(woven.unwrap());
            replaced += 1;
        }
    }
    assert!(replaced > 0, "the default scene has cloth");
    let after = render_bits(&scene, &settings);
    let differ = before.iter().zip(&after).filter(|(a, b)| a != b).count();
    assert!(
        differ > 0,
        "weaving the default scene's cloth changes no pixel"
    );
    eprintln!(
        "negative control: {differ} of {} pixels change",
        before.len()
    );
}
