//! What the loader builds for Mitsuba 3's `principled` and `principledthin`: parameter
//! names, defaults, Mitsuba's switching of lobes by a property's presence, and errors
//! naming the file and line, each against Mitsuba's documentation and source.

use std::path::Path;

use glam::Vec2;
use weft_render::{FloatTexture, Material, Texture, TextureContext};
use weft_scene::{LoadOptions, load_str};

fn material(bsdf: &str) -> Result<Material, String> {
    let text =
        format!("<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n{bsdf}\n</shape>\n</scene>");
    load_str(&text, "t.xml", Path::new("."), &LoadOptions::default())
        .map(|l| l.scene.materials[0].clone())
        .map_err(|e| e.to_string())
}

fn constant(t: &FloatTexture) -> f32 {
    t.eval(&TextureContext::at_uv(Vec2::ZERO))
}

#[test]
fn principled_defaults_and_lobe_switches_are_mitsubas() {
    let Material::Principled(m) = material("<bsdf type=\"principled\"/>").unwrap() else {
        panic!()
    };
    // Mitsuba: base_color 0.5, roughness 0.5, specular 0.5 (eta 1.5), no transmission.
    assert_eq!(constant(&m.roughness), 0.5);
    assert!((m.eta - 1.5).abs() < 1e-6);
    assert!(m.spec_trans.is_none() && m.anisotropic.is_none());
    assert_eq!(
        (m.rates.specular, m.rates.clearcoat, m.rates.diffuse),
        (1.0, 1.0, 1.0)
    );
    // spec_trans 0 given as a number is off, as Mitsuba's get_flag; eta 1 with a
    // transmission lobe becomes 1.001.
    let Material::Principled(m) = material(
        "<bsdf type=\"principled\"><float name=\"spec_trans\" value=\"0\"/>\
         <float name=\"eta\" value=\"1.3\"/></bsdf>",
    )
    .unwrap() else {
        panic!()
    };
    assert!(m.spec_trans.is_none() && m.eta == 1.3);
    let Material::Principled(m) = material(
        "<bsdf type=\"principled\"><float name=\"spec_trans\" value=\"0.5\"/>\
         <float name=\"eta\" value=\"1\"/><texture type=\"checkerboard\" name=\"metallic\"/></bsdf>",
    )
    .unwrap() else {
        panic!()
    };
    assert!(m.spec_trans.is_some() && m.eta == 1.001);
    assert!(matches!(m.metallic, FloatTexture::Rgb(_)));
}

#[test]
fn principledthin_defaults() {
    let Material::PrincipledThin(m) = material("<bsdf type=\"principledthin\"/>").unwrap() else {
        panic!()
    };
    assert_eq!(constant(&m.eta), 1.5);
    assert!(m.diff_trans.is_none() && m.spec_trans.is_none());
    let Material::PrincipledThin(m) =
        material("<bsdf type=\"principledthin\"><float name=\"diff_trans\" value=\"1.5\"/></bsdf>")
            .unwrap()
    else {
        panic!()
    };
    assert_eq!(constant(m.diff_trans.as_ref().unwrap()), 1.5);
}

#[test]
fn principled_errors_name_the_property_and_line() {
    for (bsdf, needle) in [
        (
            "<bsdf type=\"principled\"><float name=\"eta\" value=\"1.5\"/>\
             <float name=\"specular\" value=\"0.5\"/></bsdf>",
            "not both",
        ),
        (
            "<bsdf type=\"principled\"><float name=\"metallic\" value=\"1.5\"/></bsdf>",
            "metallic",
        ),
        (
            "<bsdf type=\"principled\"><float name=\"eta\" value=\"0\"/></bsdf>",
            "eta",
        ),
        (
            "<bsdf type=\"principled\"><rgb name=\"base_color\" value=\"2\"/></bsdf>",
            "base_color",
        ),
        (
            "<bsdf type=\"principled\"><boolean name=\"sample_visible\" value=\"false\"/></bsdf>",
            "sample_visible",
        ),
        (
            "<bsdf type=\"principled\"><float name=\"main_specular_sampling_rate\" value=\"0\"/>\
             <float name=\"clearcoat_sampling_rate\" value=\"0\"/>\
             <float name=\"diffuse_reflectance_sampling_rate\" value=\"0\"/></bsdf>",
            "must not all be 0",
        ),
        (
            "<bsdf type=\"principledthin\"><float name=\"diff_trans\" value=\"2.5\"/></bsdf>",
            "diff_trans",
        ),
        (
            "<bsdf type=\"principledthin\"><float name=\"clearcoat\" value=\"0.5\"/></bsdf>",
            "clearcoat",
        ),
    ] {
        let e = material(bsdf).unwrap_err();
        assert!(e.contains(needle) && e.contains("t.xml:3"), "{e}");
    }
}
