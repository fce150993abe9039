//! Mitsuba's `mesh_attribute` texture on PLY vertex and face properties: the values
//! expected at a hit are interpolated by hand from the file's numbers.

use std::path::PathBuf;

use glam::{Vec2, Vec3};
use weft_render::{DiffuseMaterial, Material, Rgb, RgbTexture, Texture, TextureContext};
use weft_scene::{LoadOptions, LoadedScene, load_str};

/// A unit square as one quad face (two triangles: corners 0 1 2 and 0 2 3), vertex
/// colours red, green, blue, white as `color_0..2` floats and the face's colour as
/// 8-bit `red green blue` (sRGB 255, 0, 128).
const PLY: &str = "ply\nformat ascii 1.0\nelement vertex 4\n\
property float x\nproperty float y\nproperty float z\n\
property float color_0\nproperty float color_1\nproperty float color_2\n\
element face 1\nproperty list uchar int vertex_indices\n\
property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n\
0 0 0 1 0 0\n1 0 0 0 1 0\n1 1 0 0 0 1\n0 1 0 1 1 1\n4 0 1 2 3 255 0 128\n";

/// The folder holding `quad.ply`, written once per test run: the tests run in parallel,
/// and rewriting the file in each let one test read it while another had it truncated.
fn dir() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mesh_attributes");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("quad.ply"), PLY).unwrap();
        d
    })
    .clone()
}

/// The error loading `body` gives.
fn error(body: &str) -> String {
    match load(body) {
        Ok(_) => panic!("{body} must be refused"),
        Err(e) => e,
    }
}

fn load(body: &str) -> Result<LoadedScene, String> {
    let text = format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
    load_str(&text, "t.xml", &dir(), &LoadOptions::default()).map_err(|e| e.to_string())
}

/// A shape of the quad whose diffuse reflectance is the attribute `name`, after a
/// rectangle (two triangles) so that the quad's triangles are scene triangles 2 and 3.
fn quad(name: &str, extra: &str) -> String {
    format!(
        "<bsdf type=\"diffuse\" id=\"attr\"><texture type=\"mesh_attribute\" name=\"reflectance\">\
         <string name=\"name\" value=\"{name}\"/></texture></bsdf>\
         <shape type=\"rectangle\"/>\
         <shape type=\"ply\"><string name=\"filename\" value=\"quad.ply\"/>{extra}<ref id=\"attr\"/></shape>"
    )
}

/// The reflectance texture of the material of object `object`.
fn reflectance(l: &LoadedScene, object: usize) -> &RgbTexture {
    let m = &l.scene.materials[l.scene.objects[object].material as usize];
    let Material::TwoSided(t) = m else {
        panic!("{m:?}")
    };
    let Material::Diffuse(DiffuseMaterial { albedo }) = &*t.front else {
        panic!("{m:?}")
    };
    albedo
}

fn at(prim: u32, bary: Vec2) -> TextureContext {
    TextureContext::new(Vec2::ZERO, Vec3::ZERO, Vec3::Z).on_triangle(prim, bary)
}

fn close(a: Rgb, b: Rgb) -> bool {
    (a - b).abs().max_element() < 1e-6
}

#[test]
fn vertex_colours_interpolate_over_each_triangle() {
    let l = load(&quad("vertex_color", "")).unwrap();
    let t = reflectance(&l, 1);
    // Triangle 0 1 2 at weights (0.25, 0.5) of corners 1 and 2: 0.25 red, 0.25 green,
    // 0.5 blue; triangle 0 2 3 at (0.5, 0.25): 0.25 red + 0.5 blue + 0.25 white.
    let v = t.eval(&at(2, Vec2::new(0.25, 0.5)));
    assert!(close(v, Rgb::new(0.25, 0.25, 0.5)), "{v}");
    let v = t.eval(&at(3, Vec2::new(0.5, 0.25)));
    assert!(close(v, Rgb::new(0.5, 0.25, 0.75)), "{v}");
    // Flipped normals swap the last two corners of each triangle (0 2 1): the weights
    // now belong to blue and green.
    let l = load(&quad(
        "vertex_color",
        "<boolean name=\"flip_normals\" value=\"true\"/>",
    ))
    .unwrap();
    let v = reflectance(&l, 1).eval(&at(2, Vec2::new(0.25, 0.5)));
    assert!(close(v, Rgb::new(0.25, 0.5, 0.25)), "{v}");
}

#[test]
fn a_face_colour_covers_every_triangle_of_its_face() {
    // 8-bit values are normalised and decoded from sRGB: 128 / 255 is 0.21586 linear.
    let l = load(&quad("face_color", "")).unwrap();
    let t = reflectance(&l, 1);
    for (prim, bary) in [(2, Vec2::new(0.1, 0.2)), (3, Vec2::new(0.7, 0.2))] {
        let v = t.eval(&at(prim, bary));
        assert!(
            (v - Rgb::new(1.0, 0.0, 0.215_86)).abs().max_element() < 1e-4,
            "{v}"
        );
    }
}

#[test]
fn a_missing_attribute_is_an_error_naming_what_the_mesh_has() {
    let e = error(&quad("vertex_temperature", ""));
    assert!(
        e.contains("t.xml:2") && e.contains("vertex_color, face_color"),
        "{e}"
    );
    // On a shape without attributes.
    let e = error(
        "<shape type=\"sphere\"><bsdf type=\"diffuse\"><texture type=\"mesh_attribute\" name=\"reflectance\">\
         <string name=\"name\" value=\"vertex_color\"/></texture></bsdf></shape>",
    );
    assert!(
        e.contains("has no attribute 'vertex_color' (it has: none)"),
        "{e}"
    );
    let e = error(&quad("color", ""));
    assert!(e.contains("vertex_ or face_"), "{e}");
}

#[test]
fn each_shape_reads_its_own_mesh() {
    // One bsdf on two quads: each gets a texture of its own triangles (2-3, then 4-5).
    let body = format!(
        "{}<shape type=\"ply\"><string name=\"filename\" value=\"quad.ply\"/><ref id=\"attr\"/></shape>",
        quad("vertex_color", "")
    );
    let l = load(&body).unwrap();
    let (a, b) = (reflectance(&l, 1), reflectance(&l, 2));
    let red = at(2, Vec2::ZERO);
    assert!(close(a.eval(&red), Rgb::X));
    assert_eq!(b.eval(&red), Rgb::ZERO);
    assert!(close(b.eval(&at(4, Vec2::ZERO)), Rgb::X));
}
