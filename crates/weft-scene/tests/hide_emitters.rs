//! `hide_emitters` on `path` and `direct`, against the images Mitsuba 3.9.1 (scalar_rgb)
//! renders for the same scenes: an area light filling the view is (1, 2, 3) shown and black
//! hidden; seen in a perfect mirror it is (1, 2, 3) either way (Mitsuba hides only what the
//! camera ray itself hits); an environment seen directly is hidden too.

use weft_scene::{LoadOptions, load_str};

/// The mean pixel of the scene with `integrator` and `shapes`, seen from z = 5 towards
/// the origin, 8x8 pixels.
fn mean_of(integrator: &str, hide: bool, shapes: &str) -> [f64; 3] {
    let xml = format!(
        r#"<scene version="3.0.0">
        <integrator type="{integrator}"><boolean name="hide_emitters" value="{hide}"/></integrator>
        <sensor type="perspective"><float name="fov" value="20"/>
          <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
          <sampler type="independent"><integer name="sample_count" value="4"/></sampler>
          <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
        </sensor>
        {shapes}</scene>"#
    );
    let l = load_str(
        &xml,
        "inline.xml",
        std::path::Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(l.settings.hide_emitters, hide);
    let (img, _) = weft_render::render(&l.scene, &l.settings, &|_, _| {}).unwrap();
    img.mean()
}

const LIGHT_IN_VIEW: &str = r#"<shape type="rectangle"><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf><emitter type="area">
    <rgb name="radiance" value="1, 2, 3"/></emitter></shape>"#;

// The lights are black (Mitsuba's default for a shape is a diffuse 0.5, which would see
// itself in the mirror).

/// A mirror filling the view, the light behind the camera facing it.
const LIGHT_IN_MIRROR: &str = r#"<shape type="rectangle"><bsdf type="conductor"/>
    <transform name="to_world"><scale value="3"/></transform></shape>
    <shape type="rectangle"><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf><emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter>
    <transform name="to_world"><scale value="5"/><rotate x="1" angle="180"/>
    <translate z="10"/></transform></shape>"#;

/// Only the environment in view (the light is behind the camera, facing away).
const ENVIRONMENT: &str = r#"<emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
    <shape type="rectangle"><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf><emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter>
    <transform name="to_world"><translate z="10"/></transform></shape>"#;

fn assert_mean(m: [f64; 3], expected: [f64; 3], what: &str) {
    for c in 0..3 {
        assert!(
            (m[c] - expected[c]).abs() < 1e-4,
            "{what}: {m:?}, expected {expected:?}"
        );
    }
}

#[test]
fn hidden_emitters_vanish_from_camera_rays_only() {
    for integrator in ["path", "direct"] {
        let what = |s: &str| format!("{integrator}, {s}");
        assert_mean(
            mean_of(integrator, false, LIGHT_IN_VIEW),
            [1.0, 2.0, 3.0],
            &what("light shown"),
        );
        assert_mean(
            mean_of(integrator, true, LIGHT_IN_VIEW),
            [0.0; 3],
            &what("light hidden"),
        );
        for hide in [false, true] {
            assert_mean(
                mean_of(integrator, hide, LIGHT_IN_MIRROR),
                [1.0, 2.0, 3.0],
                &what(&format!("light in a mirror, hide {hide}")),
            );
        }
        assert_mean(
            mean_of(integrator, false, ENVIRONMENT),
            [0.5; 3],
            &what("environment shown"),
        );
        assert_mean(
            mean_of(integrator, true, ENVIRONMENT),
            [0.0; 3],
            &what("environment hidden"),
        );
    }
}
