//! What the loader builds for the parts of the format: each test states the Mitsuba or
//! weft convention it checks and computes the expected value independently.

use std::path::{Path, PathBuf};

use glam::Vec3;
use weft_render::{
    ClothMaterial, DiffuseMaterial, Light, Material, PlasticMaterial, Projection, Rgb, Texture,
    TextureContext,
};
use weft_scene::{LoadOptions, LoadedScene, load_str};

fn load_in(dir: &Path, body: &str) -> LoadedScene {
    let text = format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
    load_str(&text, "t.xml", dir, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn load(body: &str) -> LoadedScene {
    load_in(Path::new("."), body)
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("features")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

#[test]
fn transform_operations_apply_in_order() {
    // Scale then translate: the origin goes to (1, 0, 0); translate then scale: (2, 0, 0).
    for (ops, x) in [
        ("<scale value=\"2\"/><translate x=\"1\"/>", 1.0),
        ("<translate x=\"1\"/><scale value=\"2\"/>", 2.0),
    ] {
        let l = load(&format!(
            "<sensor type=\"perspective\"><transform name=\"to_world\">{ops}</transform></sensor>"
        ));
        assert!(
            close(l.scene.camera.origin, Vec3::new(x, 0.0, 0.0)),
            "{ops}: {}",
            l.scene.camera.origin
        );
    }
}

#[test]
fn the_camera_looks_down_local_z_with_x_to_the_left() {
    let l = load(
        "<sensor type=\"perspective\"><transform name=\"to_world\">\
         <lookat origin=\"1, 2, 3\" target=\"1, 2, -7\" up=\"0, 1, 0\"/></transform></sensor>",
    );
    let c = &l.scene.camera;
    assert!(close(c.origin, Vec3::new(1.0, 2.0, 3.0)));
    assert!(close(c.forward, -Vec3::Z));
    assert!(close(c.up, Vec3::Y));
    // Looking down -z with y up, the image's right is +x.
    assert!(close(c.right, Vec3::X), "{}", c.right);
}

#[test]
fn fov_axis_x_is_converted_to_weft_vertical_fov() {
    let body = |axis: &str| {
        format!(
            "<sensor type=\"perspective\"><float name=\"fov\" value=\"90\"/><string name=\"fov_axis\" value=\"{axis}\"/>\
             <film type=\"hdrfilm\"><integer name=\"width\" value=\"200\"/><integer name=\"height\" value=\"100\"/></film></sensor>"
        )
    };
    let fov_y = |l: &LoadedScene| match l.scene.camera.projection {
        Projection::Perspective { fov_y, .. } => fov_y,
        _ => panic!("not perspective"),
    };
    // tan(fov_y / 2) = tan(45 deg) / aspect = 1/2.
    let mut l = load(&body("x"));
    assert!((fov_y(&l) - 2.0 * 0.5f32.atan()).abs() < 1e-6);
    assert!((fov_y(&load(&body("y"))) - 90f32.to_radians()).abs() < 1e-6);
    // A new aspect recomputes it: square, the horizontal and vertical fov agree.
    l.set_resolution((64, 64));
    assert!((fov_y(&l) - 90f32.to_radians()).abs() < 1e-5);
}

#[test]
fn depths_count_bounces_not_segments() {
    let l = load(
        "<integrator type=\"path\"><integer name=\"max_depth\" value=\"3\"/><integer name=\"rr_depth\" value=\"2\"/></integrator>",
    );
    assert_eq!((l.settings.max_depth, l.settings.rr_depth), (2, 1));
    let l = load(
        "<sensor type=\"perspective\"><sampler type=\"independent\"><integer name=\"sample_count\" value=\"9\"/><integer name=\"seed\" value=\"5\"/></sampler></sensor>",
    );
    assert_eq!((l.settings.spp, l.settings.seed), (9, 5));
}

/// Mitsuba 3 substitutes a `<default>` value when it reads it, so a default may use the
/// defaults above it (and -D values).
#[test]
fn a_default_may_use_an_earlier_default() {
    let sensor = "<sensor type=\"perspective\"><sampler type=\"independent\"><integer name=\"sample_count\" value=\"$spp\"/><integer name=\"seed\" value=\"$seed\"/></sampler></sensor>";
    let l = load(&format!(
        "<default name=\"base\" value=\"7\"/>\n<default name=\"spp\" value=\"$base\"/>\n<default name=\"seed\" value=\"$spp$base\"/>\n{sensor}"
    ));
    assert_eq!((l.settings.spp, l.settings.seed), (7, 77));
}

#[test]
fn independent_is_independent_and_the_stratified_kinds_and_no_sampler_are_sobol() {
    let sampler = |ty: &str| {
        load(&format!(
            "<sensor type=\"perspective\"><sampler type=\"{ty}\"/></sensor>"
        ))
        .settings
        .sampler
    };
    assert_eq!(
        sampler("independent"),
        weft_render::SamplerKind::Independent
    );
    for ty in ["stratified", "multijitter", "orthogonal", "ldsampler"] {
        assert_eq!(sampler(ty), weft_render::SamplerKind::Sobol, "{ty}");
    }
    let l = load("<sensor type=\"perspective\"/>");
    assert_eq!(l.settings.sampler, weft_render::SamplerKind::Sobol);
}

#[test]
fn a_referenced_bsdf_is_one_material() {
    let l = load(
        "<bsdf type=\"diffuse\" id=\"grey\"><rgb name=\"reflectance\" value=\"0.3\"/></bsdf>\
         <shape type=\"cube\"><ref id=\"grey\"/></shape><shape type=\"sphere\"><ref id=\"grey\"/></shape>",
    );
    assert_eq!(l.scene.materials.len(), 1);
    assert_eq!(l.scene.objects[0].material, l.scene.objects[1].material);
    match front(&l.scene.materials[0]) {
        Material::Diffuse(DiffuseMaterial { albedo }) => assert_eq!(
            albedo.eval(&TextureContext::at_uv(glam::Vec2::ZERO)),
            Rgb::splat(0.3)
        ),
        m => panic!("{m:?}"),
    }
}

#[test]
fn microcylinder_overrides_back_and_rotation() {
    let l = load(
        "<shape type=\"rectangle\"><bsdf type=\"microcylinder\">\
           <string name=\"preset\" value=\"polyester-satin-charmeuse\"/>\
           <float name=\"warp.gamma_s\" value=\"7.5\"/>\
           <string name=\"weft.offsets\" value=\"-10, 10\"/>\
           <string name=\"back\" value=\"velvet\"/>\
           <float name=\"back.weft.kd\" value=\"0.25\"/>\
           <float name=\"rotation\" value=\"90\"/>\
           <texture name=\"weft.albedo\" type=\"checkerboard\"/>\
         </bsdf></shape>",
    );
    let Material::Cloth(ClothMaterial { cloth, albedo }) = &l.scene.materials[0] else {
        panic!("not cloth");
    };
    let satin = weft_bsdf::preset("polyester-satin-charmeuse").unwrap();
    let front = cloth.front.params();
    assert_eq!(front.threads[0].gamma_s, 7.5);
    assert_eq!(front.threads[0].eta, satin.threads[0].eta);
    assert_eq!(front.threads[1].offsets, vec![-10.0, 10.0]);
    let mut velvet = weft_bsdf::preset("velvet").unwrap();
    velvet.threads[1].kd = 0.25;
    assert_eq!(*cloth.back.params(), velvet);
    assert!((cloth.rotation - std::f32::consts::FRAC_PI_2).abs() < 1e-7);
    // The weft albedo is textured; the warp keeps the front fabric's constant albedo.
    let t = albedo.as_ref().expect("albedo textures");
    assert_eq!(
        t[0].eval(&TextureContext::at_uv(glam::Vec2::new(0.3, 0.7))),
        satin.threads[0].albedo
    );
    // color0 (0.4) at Mitsuba's uv (0.1, 0.1), which is weft's (0.1, 0.9) (v flipped).
    assert_eq!(
        t[1].eval(&TextureContext::at_uv(glam::Vec2::new(0.1, 0.9))),
        Rgb::splat(0.4)
    );
    assert_eq!(
        t[1].eval(&TextureContext::at_uv(glam::Vec2::new(0.6, 0.9))),
        Rgb::splat(0.2)
    );
}

#[test]
fn a_fabric_file_is_read_relative_to_the_scene() {
    let dir = tmp("fabric");
    std::fs::write(
        dir.join("linen.toml"),
        "preset = \"linen-plain\"\n[weft]\ngamma_v = 21\n",
    )
    .unwrap();
    let l = load_in(
        &dir,
        "<shape type=\"cube\"><bsdf type=\"microcylinder\"><string name=\"fabric\" value=\"linen.toml\"/></bsdf></shape>",
    );
    let Material::Cloth(ClothMaterial { cloth, .. }) = &l.scene.materials[0] else {
        panic!()
    };
    assert_eq!(cloth.front.params().threads[1].gamma_v, 21.0);
}

#[test]
fn an_envmap_in_mitsuba_layout_is_stood_up_by_its_rotation() {
    // A 4 x 2 map: top row (Mitsuba's +y) bright, bottom row dark.
    let dir = tmp("envmap");
    let img = weft_render::ImageTexture {
        width: 4,
        height: 2,
        pixels: [vec![Rgb::splat(5.0); 4], vec![Rgb::splat(0.5); 4]].concat(),
    };
    weft_render::write_hdr(&dir.join("sky.hdr"), &img).unwrap();
    let env = |rot: &str| {
        let l = load_in(
            &dir,
            &format!(
                "<emitter type=\"envmap\"><string name=\"filename\" value=\"sky.hdr\"/>{rot}</emitter>"
            ),
        );
        match l.scene.lights.last() {
            Some(Light::EnvMap(e)) => e.clone(),
            _ => panic!("no envmap"),
        }
    };
    // As in Mitsuba, the map's up is +y without a rotation...
    let e = env("");
    assert_eq!(e.le(Vec3::Y), Rgb::splat(5.0));
    assert_eq!(e.le(-Vec3::Y), Rgb::splat(0.5));
    // ...and +z after a 90 degree turn about x.
    let e = env("<transform name=\"to_world\"><rotate x=\"1\" angle=\"90\"/></transform>");
    // (The turned pole is a rounding away from the exact pole; the bilinear blend moves.)
    assert!((e.le(Vec3::Z) - Rgb::splat(5.0)).abs().max_element() < 1e-5);
    assert!((e.le(-Vec3::Z) - Rgb::splat(0.5)).abs().max_element() < 1e-5);
}

#[test]
fn mesh_files_get_normals_and_planar_uvs() {
    let dir = tmp("mesh");
    // A triangle in the xz plane without normals or uvs, wound to face +y: (z - 0) x (2x - 0) = +2y.
    std::fs::write(dir.join("t.obj"), "v 0 0 0\nv 0 0 1\nv 2 0 0\nf 1 2 3\n").unwrap();
    let l = load_in(
        &dir,
        "<shape type=\"obj\"><string name=\"filename\" value=\"t.obj\"/></shape>",
    );
    let uv_warnings: Vec<&String> = l.warnings.iter().filter(|w| w.contains("t.obj")).collect();
    assert_eq!(uv_warnings.len(), 1, "{:?}", l.warnings);
    assert!(uv_warnings[0].contains("xz plane"), "{}", uv_warnings[0]);
    assert!(l.scene.objects[0].smooth && l.scene.objects[0].has_uv);
    let m = weft_scene::read_obj(b"v 0 0 0\nv 0 0 1\nv 2 0 0\nf 1 2 3\n", "t.obj")
        .unwrap()
        .0;
    assert_eq!(weft_scene::vertex_normals(&m), vec![Vec3::Y; 3]);
    let (uv, _) = weft_scene::planar_uvs(&m);
    assert_eq!(uv[1], glam::Vec2::new(0.0, 0.5));
    assert_eq!(uv[2], glam::Vec2::new(1.0, 0.0));
}

#[test]
fn png_textures_are_decoded_from_srgb_unless_raw() {
    let dir = tmp("png");
    image::RgbImage::from_pixel(2, 2, image::Rgb([128, 128, 128]))
        .save(dir.join("grey.png"))
        .unwrap();
    let albedo = |raw: &str| {
        let l = load_in(
            &dir,
            &format!(
                "<shape type=\"cube\"><bsdf type=\"diffuse\"><texture name=\"reflectance\" type=\"bitmap\">\
                 <string name=\"filename\" value=\"grey.png\"/>{raw}</texture></bsdf></shape>"
            ),
        );
        match front(&l.scene.materials[0]) {
            Material::Diffuse(DiffuseMaterial { albedo }) => {
                albedo
                    .eval(&TextureContext::at_uv(glam::Vec2::new(0.5, 0.5)))
                    .x
            }
            m => panic!("{m:?}"),
        }
    };
    // sRGB 128/255 is linear ((0.50196 + 0.055) / 1.055)^2.4 = 0.21586.
    assert!((albedo("") - 0.215_86).abs() < 1e-4, "{}", albedo(""));
    assert!((albedo("<boolean name=\"raw\" value=\"true\"/>") - 128.0 / 255.0).abs() < 1e-6);
}

#[test]
fn a_shape_without_a_bsdf_is_diffuse_half_grey_unless_it_emits_then_black() {
    // Mitsuba 3 gives a shape that names no bsdf a diffuse 0.5, but a reflectance of 0 when
    // the shape carries an emitter: a lamp reflects nothing of the light that reaches it.
    let l = load(
        "<shape type=\"rectangle\"/>\
         <shape type=\"rectangle\"><emitter type=\"area\"><rgb name=\"radiance\" value=\"3\"/></emitter></shape>\
         <shape type=\"rectangle\"><bsdf type=\"diffuse\"/><emitter type=\"area\"><rgb name=\"radiance\" value=\"3\"/></emitter></shape>",
    );
    // What each object's material reflects from the front, as a fraction of Lambert's.
    let wi = glam::Vec3::new(0.3, -0.2, 0.8).normalize();
    let wo = glam::Vec3::new(-0.4, 0.1, 0.6).normalize();
    let albedo = |object: usize| {
        let material = &l.scene.materials[l.scene.objects[object].material as usize];
        let (f, _) = material.eval_pdf_local(&TextureContext::at_uv(glam::Vec2::ZERO), wi, wo);
        f / (wi.z / std::f32::consts::PI)
    };
    let close = |a: Rgb, b: Rgb| (a - b).abs().max_element() < 1e-6;
    assert!(close(albedo(0), Rgb::splat(0.5)), "{}", albedo(0));
    assert_eq!(albedo(1), Rgb::ZERO);
    assert!(
        close(albedo(2), Rgb::splat(0.5)),
        "a bsdf named on a lamp is kept"
    );
}

#[test]
fn an_area_emitter_can_be_referenced() {
    let l = load(
        "<emitter type=\"area\" id=\"lamp\"><rgb name=\"radiance\" value=\"3\"/></emitter>\
         <shape type=\"rectangle\"><ref id=\"lamp\"/></shape>",
    );
    assert_eq!(l.scene.lights.len(), 1);
    assert!(l.scene.objects[0].light.is_some());
}

#[test]
fn plastic_is_a_coated_diffuse_with_the_relative_index() {
    // eta = int_ior / ext_ior; `water` is 1.333 in Mitsuba's table.
    let l = load(
        "<shape type=\"sphere\"><bsdf type=\"plastic\"><rgb name=\"diffuse_reflectance\" value=\"0.2\"/>\
         <string name=\"int_ior\" value=\"water\"/><float name=\"ext_ior\" value=\"1.0\"/></bsdf></shape>",
    );
    match front(&l.scene.materials[0]) {
        Material::Plastic(PlasticMaterial { albedo, eta, .. }) => {
            assert_eq!(
                albedo.eval(&TextureContext::at_uv(glam::Vec2::ZERO)),
                Rgb::splat(0.2)
            );
            assert!((eta - 1.333).abs() < 1e-3, "{eta}");
        }
        m => panic!("{m:?}"),
    }
    // The diffuse-only fallback that came before warned; the coat needs no warning.
    assert!(
        !l.warnings.iter().any(|w| w.contains("plastic")),
        "{:?}",
        l.warnings
    );
    // A coat no denser than the outside is refused at the property.
    let text = "<scene version=\"3.0.0\">\n<shape type=\"sphere\"><bsdf type=\"plastic\">\n\
                <float name=\"int_ior\" value=\"1.0\"/><float name=\"ext_ior\" value=\"1.2\"/></bsdf></shape>\n</scene>";
    let Err(err) = load_str(text, "t.xml", Path::new("."), &LoadOptions::default()) else {
        panic!("int_ior < ext_ior must be refused");
    };
    let err = err.to_string();
    assert!(err.contains("t.xml:3") && err.contains("int_ior"), "{err}");
}

#[test]
fn clip_distances_reach_the_camera_and_must_be_ordered() {
    let l = load(
        "<sensor type=\"perspective\"><float name=\"near_clip\" value=\"0.5\"/>\
         <float name=\"far_clip\" value=\"7\"/></sensor>",
    );
    assert_eq!(l.scene.camera.clip, (0.5, 7.0));
    // Without them weft clips nothing (Mitsuba's 0.01 and 1e4 would change the default
    // scene's round trip).
    assert_eq!(
        load("<sensor type=\"perspective\"/>").scene.camera.clip,
        (0.0, f32::INFINITY)
    );
    let text = "<scene version=\"3.0.0\">\n<sensor type=\"perspective\">\n\
                <float name=\"near_clip\" value=\"2\"/><float name=\"far_clip\" value=\"1\"/></sensor>\n</scene>";
    let Err(err) = load_str(text, "t.xml", Path::new("."), &LoadOptions::default()) else {
        panic!("far_clip <= near_clip must be refused");
    };
    let err = err.to_string();
    assert!(err.contains("t.xml:3") && err.contains("far_clip"), "{err}");
}

/// The model of a one-sided Mitsuba plugin, which the loader puts on the front face of a
/// `twosided` with a black back.
fn front(m: &Material) -> &Material {
    match m {
        Material::TwoSided(t) if matches!(*t.back, Material::Black) => &t.front,
        m => m,
    }
}

#[test]
fn obj_texture_coordinates_follow_mitsubas_flip_tex_coords() {
    // An OBJ's v runs up the image. Mitsuba's uv runs down it, so its OBJ loader flips v by
    // default (`flip_tex_coords` true) and a vertex at v = 0.9 looks up near the image's
    // top; with `flip_tex_coords` false it reads v = 0.9 from the top, near the bottom.
    // weft's uv runs up the image, like the OBJ's: 0.9 near the top, 0.1 near the bottom.
    let dir = tmp("objuv");
    std::fs::write(
        dir.join("q.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0.3 0.9\nf 1/1 2/1 3/1\nf 1/1 3/1 4/1\n",
    )
    .unwrap();
    let v_seen = |flip: &str| {
        let l = load_in(
            &dir,
            &format!(
                "<integrator type=\"weft_debug\"><string name=\"output\" value=\"uv\"/></integrator>\
                 <sensor type=\"perspective\"><float name=\"fov\" value=\"20\"/>\
                 <transform name=\"to_world\"><lookat origin=\"0, 0, 2\" target=\"0, 0, 0\" up=\"0, 1, 0\"/></transform>\
                 <film type=\"hdrfilm\"><integer name=\"width\" value=\"4\"/><integer name=\"height\" value=\"4\"/></film></sensor>\
                 <shape type=\"obj\"><string name=\"filename\" value=\"q.obj\"/>{flip}</shape>"
            ),
        );
        let (img, _) = weft_render::render(&l.scene, &l.settings, &|_, _| {}).unwrap();
        img.mean()
    };
    let default = v_seen("");
    let unflipped = v_seen("<boolean name=\"flip_tex_coords\" value=\"false\"/>");
    assert!(
        (default[0] - 0.3).abs() < 1e-5 && (default[1] - 0.9).abs() < 1e-5,
        "{default:?}"
    );
    assert!(
        (unflipped[0] - 0.3).abs() < 1e-5 && (unflipped[1] - 0.1).abs() < 1e-5,
        "{unflipped:?}"
    );
}
