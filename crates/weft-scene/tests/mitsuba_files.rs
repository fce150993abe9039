//! Mitsuba 3 scene files as users have them: `<path>` search folders, `<include>` inside
//! objects, scene-level samplers referenced by the sensor, sensor and film properties
//! that weft reads but cannot honour (warnings naming file:line), and `serialized` meshes.

use std::io::Write;
use std::path::PathBuf;

use weft_scene::{LoadOptions, load_file};

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("mitsuba-files")
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A one-triangle OBJ whose vertices lie at z = `z`.
fn triangle_obj(z: f32) -> String {
    format!("v 0 0 {z}\nv 1 0 {z}\nv 0 1 {z}\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
}

const SENSOR: &str = r#"<sensor type="perspective">
        <float name="focus_distance" value="6"/>
        <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
        <ref id="smp"/>
        <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="6"/></film>
    </sensor>"#;

/// The layout of Mitsuba's documentation scenes: `docs/scenes/x.xml` declares
/// `../../common` and includes `include/part.xml`, which declares the same relative path
/// (found from the scene's folder, not its own) and names `meshes/tri.obj`, found in
/// `common/` through the search path.
#[test]
fn path_folders_resolve_files_named_in_included_files() {
    let root = tmp("layout");
    let scenes = root.join("docs/scenes");
    std::fs::create_dir_all(scenes.join("include")).unwrap();
    std::fs::create_dir_all(root.join("common/meshes")).unwrap();
    std::fs::write(root.join("common/meshes/tri.obj"), triangle_obj(0.25)).unwrap();
    std::fs::write(
        scenes.join("include/part.xml"),
        format!(
            r#"<scene version="2.1.0">
    <path value="../../common"/>
    {SENSOR}
    <shape type="obj"><string name="filename" value="meshes/tri.obj"/><ref id="mat"/></shape>
</scene>"#
        ),
    )
    .unwrap();
    let main = scenes.join("x.xml");
    std::fs::write(
        &main,
        r#"<scene version="3.0.0">
    <path value="../../common"/>
    <sampler type="independent" id="smp"><integer name="sample_count" value="3"/></sampler>
    <bsdf type="diffuse" id="mat"/>
    <include filename="include/part.xml"/>
</scene>"#,
    )
    .unwrap();
    let loaded = load_file(&main, &LoadOptions::default()).unwrap();
    // The referenced scene-level sampler gives the sample count.
    assert_eq!(loaded.settings.spp, 3);
    assert_eq!(loaded.settings.resolution, (8, 6));
    let names: Vec<String> = loaded
        .inputs()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["x.xml", "part.xml", "tri.obj"]);
    assert!(loaded.inputs()[2].starts_with(root.join("docs/scenes/../../common")));
}

/// A name is looked up in the naming file's folder first, then in the `<path>` folders
/// (the last declared first), then in the scene's folder.
#[test]
fn the_naming_files_folder_comes_first_then_the_last_declared_path() {
    let root = tmp("order");
    for d in ["a", "b", "inc"] {
        std::fs::create_dir_all(root.join(d)).unwrap();
    }
    std::fs::write(root.join("a/m.obj"), triangle_obj(1.0)).unwrap();
    std::fs::write(root.join("b/m.obj"), triangle_obj(2.0)).unwrap();
    let scene = |own: bool| {
        std::fs::write(
            root.join("inc/part.xml"),
            r#"<scene version="3.0.0"><shape type="obj"><string name="filename" value="m.obj"/></shape></scene>"#,
        )
        .unwrap();
        if own {
            std::fs::write(root.join("inc/m.obj"), triangle_obj(3.0)).unwrap();
        } else {
            let _ = std::fs::remove_file(root.join("inc/m.obj"));
        }
        let main = root.join("main.xml");
        std::fs::write(
            &main,
            r#"<scene version="3.0.0"><path value="a"/><path value="b"/><include filename="inc/part.xml"/></scene>"#,
        )
        .unwrap();
        let loaded = load_file(&main, &LoadOptions::default()).unwrap();
        loaded.inputs().last().unwrap().clone()
    };
    assert!(scene(false).ends_with("b/m.obj"));
    assert!(scene(true).ends_with("inc/m.obj"));
}

#[test]
fn an_include_inside_an_object_adds_its_children_or_its_root_object() {
    let dir = tmp("nested-include");
    std::fs::write(
        dir.join("film.xml"),
        r#"<scene version="3.0.0"><integer name="width" value="5"/><integer name="height" value="4"/></scene>"#,
    )
    .unwrap();
    std::fs::write(
        dir.join("sampler.xml"),
        r#"<sampler type="independent" version="3.0.0"><integer name="sample_count" value="7"/></sampler>"#,
    )
    .unwrap();
    let main = dir.join("main.xml");
    std::fs::write(
        &main,
        r#"<scene version="3.0.0"><sensor type="perspective">
        <include filename="sampler.xml"/>
        <film type="hdrfilm"><include filename="film.xml"/></film></sensor></scene>"#,
    )
    .unwrap();
    let loaded = load_file(&main, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.settings.resolution, (5, 4));
    assert_eq!(loaded.settings.spp, 7);
}

#[test]
fn a_missing_path_folder_is_an_error_at_its_line() {
    let dir = tmp("missing-path");
    let main = dir.join("main.xml");
    std::fs::write(
        &main,
        "<scene version=\"3.0.0\">\n  <path value=\"nowhere\"/>\n</scene>",
    )
    .unwrap();
    let e = load_file(&main, &LoadOptions::default()).err().unwrap();
    assert_eq!(e.line(), Some(2), "{e}");
    assert!(e.to_string().contains("does not exist"), "{e}");
}

/// Properties weft reads but cannot honour are warnings naming file:line; unknown ones
/// stay errors. (A crop is honoured: `tests/film_window.rs`.)
#[test]
fn unhonoured_sensor_and_film_properties_warn_with_their_line() {
    let dir = tmp("warnings");
    let main = dir.join("main.xml");
    std::fs::write(
        &main,
        r#"<scene version="3.0.0">
    <sensor type="thinlens">
        <float name="principal_point_offset_x" value="0.1"/>
        <film type="hdrfilm">
            <string name="pixel_format" value="luminance"/>
            <string name="component_format" value="float32"/>
            <integer name="crop_width" value="4"/>
            <rfilter type="mitchell"><float name="B" value="0.3"/></rfilter>
        </film>
    </sensor>
</scene>"#,
    )
    .unwrap();
    let loaded = load_file(&main, &LoadOptions::default()).unwrap();
    let w = loaded.warnings.join("\n");
    for needle in [
        "main.xml:2:5: Mitsuba's thinlens has no principal point shift",
        "main.xml:4:9: weft writes RGB images",
        "component_format 'float32'",
        "main.xml:8:13: weft has no 'mitchell' filter",
    ] {
        assert!(w.contains(needle), "missing '{needle}' in:\n{w}");
    }
    let bad = std::fs::read_to_string(&main)
        .unwrap()
        .replace("crop_width", "crop_widht");
    std::fs::write(&main, bad).unwrap();
    let e = load_file(&main, &LoadOptions::default()).err().unwrap();
    assert!(e.to_string().contains("crop_widht"), "{e}");
}

/// A two-mesh serialized file (version 4) written from the format description; the
/// scene picks the second mesh with `shape_index`.
#[test]
fn a_serialized_shape_loads_the_mesh_its_index_names() {
    let dir = tmp("serialized");
    let mut file = Vec::new();
    let mut offsets = Vec::new();
    for z in [0.0f32, 0.5] {
        offsets.push(file.len() as u64);
        file.extend_from_slice(&0x041Cu16.to_le_bytes());
        file.extend_from_slice(&4u16.to_le_bytes());
        let mut raw = Vec::new();
        raw.extend_from_slice(&0x1000u32.to_le_bytes());
        raw.extend_from_slice(b"tri\0");
        raw.extend_from_slice(&3u64.to_le_bytes());
        raw.extend_from_slice(&1u64.to_le_bytes());
        for p in [[0.0, 0.0, z], [1.0, 0.0, z], [0.0, 1.0, z]] {
            for x in p {
                raw.extend_from_slice(&f32::to_le_bytes(x));
            }
        }
        for i in [0u32, 1, 2] {
            raw.extend_from_slice(&i.to_le_bytes());
        }
        let mut enc = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(&raw).unwrap();
        file.extend_from_slice(&enc.finish().unwrap());
    }
    for o in &offsets {
        file.extend_from_slice(&o.to_le_bytes());
    }
    file.extend_from_slice(&2u32.to_le_bytes());
    std::fs::write(dir.join("two.serialized"), file).unwrap();
    let scene = |index: i32| {
        let main = dir.join("main.xml");
        std::fs::write(
            &main,
            format!(
                r#"<scene version="3.0.0"><shape type="serialized">
                <string name="filename" value="two.serialized"/>
                <integer name="shape_index" value="{index}"/></shape></scene>"#
            ),
        )
        .unwrap();
        load_file(&main, &LoadOptions::default())
    };
    // A ray down from z = 5 meets the second triangle (z = 0.5) at t = 4.5.
    let loaded = scene(1).unwrap();
    let ray = weft_render::Ray::new(glam::Vec3::new(0.2, 0.2, 5.0), glam::Vec3::NEG_Z);
    let hit = loaded.scene.bvh.intersect(&ray).unwrap();
    assert!((hit.t - 4.5).abs() < 1e-5, "{hit:?}");
    let e = scene(2).err().unwrap();
    assert!(e.to_string().contains("out of range"), "{e}");
}

/// A `wavelength:value` reflectance is its sRGB colour as Mitsuba 3's RGB variants give
/// it: weighted by D65, flat 0.5 from 360 to 830 nm is half of Mitsuba 3.9's
/// spectrum_list_to_srgb for a flat 1 with D65, (0.998983, 0.998872, 0.998802).
#[test]
fn a_spectrum_list_reflectance_is_its_srgb_colour() {
    use weft_render::{DiffuseMaterial, Material, Texture, TextureContext};
    let l = weft_scene::load_str(
        r#"<scene version="3.0.0"><shape type="sphere"><bsdf type="diffuse">
        <spectrum name="reflectance" value="360:0.5, 600:0.5, 830:0.5"/></bsdf></shape></scene>"#,
        "inline.xml",
        std::path::Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap();
    let Material::TwoSided(t) = &l.scene.materials[0] else {
        panic!("not one-sided");
    };
    let Material::Diffuse(DiffuseMaterial { albedo }) = &*t.front else {
        panic!("not diffuse");
    };
    let c = albedo.eval(&TextureContext::at_uv(glam::Vec2::ZERO));
    let expected = glam::Vec3::new(0.998_983, 0.998_872, 0.998_802) * 0.5;
    assert!((c - expected).abs().max_element() < 1e-4, "{c}");
}

fn load_inline(xml: &str) -> Result<weft_scene::LoadedScene, weft_scene::SceneFileError> {
    weft_scene::load_str(
        xml,
        "inline.xml",
        std::path::Path::new("."),
        &LoadOptions::default(),
    )
}

/// `<spectrum type="blackbody">` in an emitter is Planck's law in sRGB; Mitsuba 3.9's
/// scalar_spectral blackbody at 3000 K, every nm through mi.spectrum_list_to_srgb, is
/// (733.109, 349.569, 112.711). Outside an emitter, or without a temperature, it is an error.
#[test]
fn a_blackbody_emitter_spectrum_is_plancks_law_in_srgb() {
    let l = load_inline(
        r#"<scene version="3.0.0"><emitter type="constant"><spectrum type="blackbody"
        name="radiance"><float name="temperature" value="3000"/></spectrum></emitter>
        <shape type="sphere"/></scene>"#,
    )
    .unwrap();
    let weft_render::Light::ConstantEnv { radiance } = l.scene.lights[0] else {
        panic!("not a constant emitter");
    };
    let m = glam::Vec3::new(733.109, 349.569, 112.711);
    assert!(
        (radiance / m - 1.0).abs().max_element() < 1e-3,
        "{radiance}"
    );
    let Err(e) = load_inline(
        r#"<scene version="3.0.0"><shape type="sphere"><bsdf type="diffuse"><spectrum
        type="blackbody" name="reflectance"><float name="temperature" value="3000"/>
        </spectrum></bsdf></shape></scene>"#,
    ) else {
        panic!("loaded");
    };
    assert!(e.to_string().contains("inside an <emitter>"), "{e}");
    let Err(e) = load_inline(
        r#"<scene version="3.0.0"><emitter type="constant"><spectrum type="blackbody"
        name="radiance"/></emitter></scene>"#,
    ) else {
        panic!("loaded");
    };
    assert!(e.to_string().contains("temperature"), "{e}");
}

/// `<spectrum type="d65">` in Mitsuba 3.9.1's scalar_rgb (`mi.traverse` of a constant
/// emitter): 1 by default, 2 with `scale` 2, (0.2, 0.4, 0.6) with that `color`: its colour
/// times its scale. `regular` and `irregular` fail to evaluate there ("not implemented"),
/// so weft refuses them, saying how to write the spectrum instead.
#[test]
fn a_d65_spectrum_is_its_colour_times_its_scale_and_regular_spectra_are_refused() {
    let radiance = |spectrum: &str| {
        let l = load_inline(&format!(
            r#"<scene version="3.0.0"><emitter type="constant">{spectrum}</emitter></scene>"#
        ))
        .unwrap();
        let weft_render::Light::ConstantEnv { radiance } = l.scene.lights[0] else {
            panic!("not a constant emitter");
        };
        radiance
    };
    assert_eq!(
        radiance(r#"<spectrum type="d65" name="radiance"/>"#),
        glam::Vec3::ONE
    );
    assert_eq!(
        radiance(
            r#"<spectrum type="d65" name="radiance"><float name="scale" value="2"/></spectrum>"#
        ),
        glam::Vec3::splat(2.0)
    );
    assert_eq!(
        radiance(
            r#"<spectrum type="d65" name="radiance"><rgb name="color" value="0.2, 0.4, 0.6"/></spectrum>"#
        ),
        glam::Vec3::new(0.2, 0.4, 0.6)
    );
    for ty in ["regular", "irregular"] {
        let Err(e) = load_inline(&format!(
            r#"<scene version="3.0.0"><emitter type="constant"><spectrum type="{ty}"
            name="radiance"/></emitter></scene>"#
        )) else {
            panic!("loaded");
        };
        assert!(e.to_string().contains("wavelength:value"), "{e}");
    }
}

/// `<spectrum filename="t.spd">` reads `wavelength value` lines and converts them as the
/// same list would be. Mitsuba 3.9.1's scalar_rgb gives this file (400 0.2, 550 0.5,
/// 700 0.8) the reflectance (0.681557, 0.485825, 0.280607) and, in an emitter, the
/// radiance (0.804123, 0.462736, 0.248906) (`mi.traverse`). A malformed line is named by
/// file and line.
#[test]
fn an_spd_spectrum_file_is_read_as_its_list() {
    use weft_render::{DiffuseMaterial, Material, Texture, TextureContext};
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("spd");
    std::fs::create_dir_all(&dir).unwrap();
    let spd = dir.join("t.spd");
    std::fs::write(&spd, "# measured\n400 0.2\n550 0.5\n\n700 0.8\n").unwrap();
    let spd = spd.display();
    let l = load_inline(&format!(
        r#"<scene version="3.0.0"><shape type="sphere"><bsdf type="diffuse">
        <spectrum name="reflectance" filename="{spd}"/></bsdf></shape>
        <emitter type="constant"><spectrum name="radiance" filename="{spd}"/></emitter></scene>"#
    ))
    .unwrap();
    let Material::TwoSided(t) = &l.scene.materials[0] else {
        panic!("not one-sided");
    };
    let Material::Diffuse(DiffuseMaterial { albedo }) = &*t.front else {
        panic!("not diffuse");
    };
    let c = albedo.eval(&TextureContext::at_uv(glam::Vec2::ZERO));
    let expected = glam::Vec3::new(0.681_557, 0.485_825, 0.280_607);
    assert!((c - expected).abs().max_element() < 1e-4, "{c}");
    let weft_render::Light::ConstantEnv { radiance } = l.scene.lights[0] else {
        panic!("not a constant emitter");
    };
    let expected = glam::Vec3::new(0.804_123, 0.462_736, 0.248_906);
    assert!(
        (radiance - expected).abs().max_element() < 1e-4,
        "{radiance}"
    );

    let bad = dir.join("bad.spd");
    std::fs::write(&bad, "400 0.2\n550 x\n").unwrap();
    let Err(e) = load_inline(&format!(
        r#"<scene version="3.0.0"><emitter type="constant"><spectrum name="radiance"
        filename="{}"/></emitter></scene>"#,
        bad.display()
    )) else {
        panic!("loaded");
    };
    assert!(
        e.to_string().contains("bad.spd:2") && e.to_string().contains("'x'"),
        "{e}"
    );
}

fn settings_of(integrator: &str) -> (weft_render::RenderSettings, Vec<String>) {
    let l = weft_scene::load_str(
        &format!(r#"<scene version="3.0.0">{integrator}<shape type="sphere"/></scene>"#),
        "inline.xml",
        std::path::Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap();
    (l.settings, l.warnings)
}

/// `direct` is one bounce (Mitsuba's max_depth 2), its sample counts choosing the
/// strategy; `aov` and `moment` render their nested integrator and add their channels
/// (`tests/aov.rs` checks those); the integrators that
/// converge to the path tracer's image render with it and say so.
#[test]
fn direct_aov_moment_and_path_like_integrators_map_onto_the_path_tracer() {
    use weft_render::Strategy;
    let (s, _) = settings_of(r#"<integrator type="direct"/>"#);
    assert_eq!((s.max_depth, s.strategy), (1, Strategy::Mis));
    let (s, _) = settings_of(
        r#"<integrator type="direct"><integer name="bsdf_samples" value="0"/></integrator>"#,
    );
    assert_eq!(s.strategy, Strategy::LightOnly);
    let (s, _) = settings_of(
        r#"<integrator type="direct"><integer name="emitter_samples" value="0"/></integrator>"#,
    );
    assert_eq!(s.strategy, Strategy::BsdfOnly);
    let (s, w) = settings_of(
        r#"<integrator type="aov"><string name="aovs" value="dd.y:depth"/>
           <integrator type="path" name="image"><integer name="max_depth" value="3"/></integrator>
           </integrator>"#,
    );
    assert_eq!(s.max_depth, 2);
    assert_eq!(
        weft_render::channel_names(&s.channels),
        ["image.R", "image.G", "image.B", "image.A", "dd.y.T"]
    );
    assert!(!w.iter().any(|w| w.contains("integrator")), "{w:?}");
    let (s, _) =
        settings_of(r#"<integrator type="moment"><integrator type="direct"/></integrator>"#);
    assert_eq!(s.max_depth, 1);
    assert_eq!(s.channels.len(), 2);
    let (s, w) = settings_of(
        r#"<integrator type="volpath"><integer name="max_depth" value="4"/></integrator>"#,
    );
    assert_eq!(s.max_depth, 3);
    assert!(
        w.iter().any(|w| w.contains("converges to the same image")),
        "{w:?}"
    );
}
