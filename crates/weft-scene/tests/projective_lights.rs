//! The textured spot and the projector as the loader builds them: Mitsuba's parameters,
//! the frame of `to_world`, and the errors.

use std::path::Path;

use glam::Vec3;
use weft_render::{Light, ProjectiveKind};
use weft_scene::{LoadOptions, LoadedScene, load_str};

fn load(body: &str) -> Result<LoadedScene, String> {
    let text = format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
    load_str(&text, "t.xml", Path::new("."), &LoadOptions::default()).map_err(|e| e.to_string())
}

fn error(body: &str) -> String {
    match load(body) {
        Ok(_) => panic!("{body} must be refused"),
        Err(e) => e,
    }
}

const LOOK: &str = "<transform name=\"to_world\"><lookat origin=\"0, 0, 3\" target=\"0, 0, 0\" up=\"0, 1, 0\"/></transform>";

#[test]
fn a_projector_lights_the_plane_it_faces() {
    // 90 degrees, a constant irradiance 2 and scale 0.5: on the plane one unit in front,
    // straight ahead, the arriving radiance is pi * 0.5 * 2 (Mitsuba's normalisation).
    let l = load(&format!(
        "<emitter type=\"projector\"><float name=\"fov\" value=\"90\"/><float name=\"scale\" value=\"0.5\"/>\
         <rgb name=\"irradiance\" value=\"2\"/>{LOOK}</emitter>"
    ))
    .unwrap();
    let Light::Projective(p) = &l.scene.lights[0] else {
        panic!("{:?}", l.scene.lights[0])
    };
    let ProjectiveKind::Projector {
        scale,
        tan_half_fov,
        aspect,
    } = p.kind
    else {
        panic!("{:?}", p.kind)
    };
    assert_eq!((scale, aspect), (0.5, 1.0));
    assert!((tan_half_fov - 1.0).abs() < 1e-6);
    let li = p.li(Vec3::new(0.0, 0.0, 2.0)).unwrap();
    assert!(
        (li - Vec3::splat(std::f32::consts::PI)).abs().max_element() < 1e-4,
        "{li}"
    );
    // Behind the projector and outside its square frame: nothing.
    assert!(p.li(Vec3::new(0.0, 0.0, 4.0)).is_none());
    assert!(p.li(Vec3::new(1.1, 0.0, 2.0)).is_none());
    assert!(error("<emitter type=\"projector\"/>").contains("'fov'"));
    let e = error("<emitter type=\"projector\"><float name=\"fov\" value=\"200\"/></emitter>");
    assert!(e.contains("t.xml:2") && e.contains("fov"), "{e}");
}

#[test]
fn a_spot_with_a_texture_is_a_projective_light() {
    let tex = "<texture name=\"texture\" type=\"checkerboard\"/>";
    let l = load(&format!(
        "<emitter type=\"spot\"><float name=\"cutoff_angle\" value=\"30\"/>{tex}{LOOK}</emitter>"
    ))
    .unwrap();
    let Light::Projective(p) = &l.scene.lights[0] else {
        panic!("{:?}", l.scene.lights[0])
    };
    let ProjectiveKind::Spot { cutoff, beam, .. } = p.kind else {
        panic!("{:?}", p.kind)
    };
    // Mitsuba's default beam width: 3/4 of the cutoff.
    assert!((cutoff - 30f32.to_radians()).abs() < 1e-6);
    assert!((beam - 22.5f32.to_radians()).abs() < 1e-6);
    assert!(p.li(Vec3::ZERO).is_some() && p.li(Vec3::new(0.0, 0.0, 4.0)).is_none());
    // A constant texture is ignored, as Mitsuba does, with a warning.
    let l = load(&format!(
        "<emitter type=\"spot\"><rgb name=\"texture\" value=\"0.5\"/>{LOOK}</emitter>"
    ))
    .unwrap();
    assert!(matches!(l.scene.lights[0], Light::Spot { .. }));
    assert!(
        l.warnings.iter().any(|w| w.contains("constant")),
        "{:?}",
        l.warnings
    );
    let e = error(&format!(
        "<emitter type=\"spot\">{tex}<transform name=\"to_world\"><scale value=\"2\"/></transform></emitter>"
    ));
    assert!(e.contains("rotation"), "{e}");
}
