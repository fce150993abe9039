//! `shapegroup` and `instance` in scene files: a group placed three times renders as the
//! same shapes written out with the composed transforms, the group is stored once, and
//! each refusal Mitsuba 3.9.1 makes (checked in its scalar_rgb variant) is an error at
//! the element it concerns, marked `⟦` in the scene text.

use std::path::Path;

use weft_render::{RenderSettings, render};
use weft_scene::{LoadOptions, LoadedScene, load_str};

const MARK: char = '⟦';

fn load(text: &str) -> Result<LoadedScene, weft_scene::SceneFileError> {
    load_str(text, "t.xml", Path::new("."), &LoadOptions::default())
}

const HEAD: &str = r#"<scene version="3.0.0">
<sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, -7, 3" target="0, 0, 0.5" up="0, 0, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="30"/></film>
</sensor>
<emitter type="constant"><rgb name="radiance" value="0.3"/></emitter>
<shape type="rectangle">
    <transform name="to_world"><scale value="5"/></transform>
</shape>
<shape type="rectangle">
    <transform name="to_world"><rotate x="1" angle="180"/><translate z="3"/></transform>
    <emitter type="area"><rgb name="radiance" value="5"/></emitter>
</shape>
"#;

/// The group's shapes, each with its own `to_world` ops (in group space).
const SPHERE_OPS: &str = r#"<scale value="0.5"/><translate z="0.5"/>"#;
const CUBE_OPS: &str =
    r#"<scale x="0.3" y="0.2" z="0.4"/><rotate z="1" angle="30"/><translate x="0.9" z="0.4"/>"#;

/// The instances' `to_world` ops: a translation, a turn with a non-uniform scale, and a
/// mirror image.
const INSTANCE_OPS: [&str; 3] = [
    r#"<translate x="-1.5" y="0.5"/>"#,
    r#"<scale x="1.2" y="0.8" z="1.1"/><rotate z="1" angle="50"/><translate x="0.3" y="1"/>"#,
    r#"<scale x="-1"/><translate x="1.4" y="-0.8"/>"#,
];

fn shape(ty: &str, ops: &str, color: &str) -> String {
    format!(
        "<shape type=\"{ty}\"><transform name=\"to_world\">{ops}</transform><bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"{color}\"/></bsdf></shape>\n"
    )
}

/// The scene with the group instanced three times, or written out flat: each shape's
/// ops followed by the instance's (Mitsuba applies a transform's ops in order).
fn scene(instanced: bool) -> String {
    let mut s = String::from(HEAD);
    let parts = [
        ("sphere", SPHERE_OPS, "0.8, 0.3, 0.1"),
        ("cube", CUBE_OPS, "0.2, 0.5, 0.8"),
    ];
    if instanced {
        s += "<shape type=\"shapegroup\" id=\"g\">\n";
        for (ty, ops, c) in parts {
            s += &shape(ty, ops, c);
        }
        s += "</shape>\n";
        for ops in INSTANCE_OPS {
            s += &format!(
                "<shape type=\"instance\"><ref id=\"g\"/><transform name=\"to_world\">{ops}</transform></shape>\n"
            );
        }
    } else {
        for inst in INSTANCE_OPS {
            for (ty, ops, c) in parts {
                s += &shape(ty, &format!("{ops}{inst}"), c);
            }
        }
    }
    s + "</scene>\n"
}

/// The same paths with the same random numbers in both scenes; only the rounding of hit
/// points in group space differs (see weft-render's `tests/instancing.rs`): equal means
/// within 4 standard errors of their difference and nearly every pixel equal to 1e-3.
#[test]
fn a_placed_group_renders_as_its_shapes_written_out() {
    let inst = load(&scene(true)).unwrap();
    let flat = load(&scene(false)).unwrap();
    assert_eq!(inst.scene.instance_count(), 3);
    assert_eq!(inst.scene.bvh_count(), 2);
    let own = 4; // the two rectangles
    let group = inst.scene.triangle_count() - own;
    assert_eq!(flat.scene.triangle_count(), own + 3 * group);
    assert_eq!(inst.scene.instanced_triangle_count(), 3 * group as u64);
    let settings = RenderSettings {
        spp: 16,
        seed: 5,
        ..inst.settings.clone()
    };
    let (a, _) = render(&inst.scene, &settings, &|_, _| {}).unwrap();
    let (b, _) = render(&flat.scene, &settings, &|_, _| {}).unwrap();
    let (ma, mb) = (a.mean(), b.mean());
    let (sa, sb) = (a.mean_standard_error(), b.mean_standard_error());
    for c in 0..3 {
        let tol = 4.0 * (sa[c] * sa[c] + sb[c] * sb[c]).sqrt();
        assert!(
            (ma[c] - mb[c]).abs() <= tol,
            "channel {c}: {ma:?} vs {mb:?}"
        );
    }
    let equal = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| (**p - **q).abs().max_element() <= 1e-3 * p.max_element().max(1.0))
        .count();
    eprintln!("{equal} of {} pixels equal to 1e-3", a.pixels.len());
    assert!(equal as f64 >= 0.97 * a.pixels.len() as f64);
}

#[test]
fn a_group_no_instance_places_is_not_rendered() {
    let text = format!(
        "{HEAD}<shape type=\"shapegroup\" id=\"g\">{}</shape>\n</scene>\n",
        shape("sphere", SPHERE_OPS, "0.5")
    );
    let l = load(&text).unwrap();
    assert_eq!(l.scene.instance_count(), 0);
    assert_eq!(l.scene.bvh_count(), 1);
}

#[test]
fn a_groups_to_world_is_ignored_with_a_warning() {
    let text = format!(
        "{HEAD}<shape type=\"shapegroup\" id=\"g\">\n<transform name=\"to_world\"><translate x=\"100\"/></transform>{}</shape>\n<shape type=\"instance\"><ref id=\"g\"/></shape>\n</scene>\n",
        shape("sphere", SPHERE_OPS, "0.5")
    );
    let l = load(&text).unwrap();
    let line = HEAD.lines().count() + 2;
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains(&format!("t.xml:{line}:")) && w.contains("ignored")),
        "{:?}",
        l.warnings
    );
}

/// Each refusal: the scene body with `⟦` where the error must point, and what the
/// message must say.
fn refusals() -> Vec<(&'static str, String, &'static [&'static str])> {
    let sphere = "<shape type=\"sphere\"/>";
    let group = format!("<shape type=\"shapegroup\" id=\"g\">{sphere}</shape>\n");
    vec![
        (
            "emitter in a group",
            "<shape type=\"shapegroup\" id=\"g\"><shape type=\"sphere\">⟦<emitter type=\"area\"/></shape></shape>\n"
                .to_string(),
            &["emitter", "cannot be instanced"],
        ),
        (
            "group in a group",
            format!(
                "<shape type=\"shapegroup\" id=\"g\">⟦<shape type=\"shapegroup\" id=\"h\">{sphere}</shape></shape>\n"
            ),
            &["Nested ShapeGroup is not permitted"],
        ),
        (
            "instance in a group",
            format!(
                "{group}<shape type=\"shapegroup\" id=\"h\">⟦<shape type=\"instance\"><ref id=\"g\"/></shape></shape>\n"
            ),
            &["Nested instancing is not permitted"],
        ),
        (
            "bsdf in a group",
            format!(
                "<shape type=\"shapegroup\" id=\"g\">⟦<bsdf type=\"diffuse\"/>{sphere}</shape>\n"
            ),
            &["unused nested <bsdf>"],
        ),
        (
            "instance without a group",
            format!("{group}⟦<shape type=\"instance\"/>\n"),
            &["needs the shapegroup it places"],
        ),
        (
            "instance of an instance",
            format!(
                "{group}<shape type=\"instance\" id=\"i\"><ref id=\"g\"/></shape>\n⟦<shape type=\"instance\"><ref id=\"i\"/></shape>\n"
            ),
            &["only place a <shape type=\"shapegroup\">", "'i'"],
        ),
        (
            "instance of a plain shape",
            "<shape type=\"sphere\" id=\"s\"/>\n⟦<shape type=\"instance\"><ref id=\"s\"/></shape>\n"
                .to_string(),
            &["only place a <shape type=\"shapegroup\">", "'s'"],
        ),
        (
            "two groups",
            format!(
                "{group}<shape type=\"shapegroup\" id=\"h\">{sphere}</shape>\n⟦<shape type=\"instance\"><ref id=\"g\"/><ref id=\"h\"/></shape>\n"
            ),
            &["one shapegroup, found 2"],
        ),
        (
            "bsdf in an instance",
            format!(
                "{group}<shape type=\"instance\"><ref id=\"g\"/>⟦<bsdf type=\"diffuse\"/></shape>\n"
            ),
            &["unused nested <bsdf>"],
        ),
        (
            "group written inside an instance",
            format!(
                "<shape type=\"instance\">⟦<shape type=\"shapegroup\">{sphere}</shape></shape>\n"
            ),
            &["cannot be written inside an instance"],
        ),
        (
            "singular transform",
            format!(
                "{group}<shape type=\"instance\"><ref id=\"g\"/>⟦<transform name=\"to_world\"><scale x=\"0\"/></transform></shape>\n"
            ),
            // weft's transform reader refuses a singular transform anywhere.
            &["singular"],
        ),
        (
            "instance too far",
            format!(
                "{group}<shape type=\"instance\"><ref id=\"g\"/>⟦<transform name=\"to_world\"><translate x=\"3e15\"/></transform></shape>\n"
            ),
            &["beyond weft's limit"],
        ),
        (
            "unknown group id",
            format!("{group}<shape type=\"instance\"><ref id=\"⟦gg\"/></shape>\n"),
            &["no object has id 'gg'"],
        ),
    ]
}

#[test]
fn refusals_name_the_line_and_column() {
    let mut failures = Vec::new();
    for (name, body, says) in refusals() {
        let text = format!("<scene version=\"3.0.0\">\n{body}</scene>\n");
        let at = text.find(MARK).unwrap();
        let line = text[..at].matches('\n').count() + 1;
        let col = text[..at].rsplit('\n').next().unwrap().chars().count() + 1;
        let text = text.replace(MARK, "");
        let err = match load(&text) {
            Ok(_) => {
                failures.push(format!("{name}: loaded"));
                continue;
            }
            Err(e) => e,
        };
        let msg = err.to_string();
        let got = err.position.map(|p| (p.line, p.column));
        if got != Some((line, col)) || !says.iter().all(|s| msg.contains(s)) {
            failures.push(format!(
                "{name}: at {got:?}, expected ({line}, {col}): {msg}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
