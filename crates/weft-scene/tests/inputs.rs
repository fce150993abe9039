//! `LoadedScene::inputs`: the files a load reads, so that hashing them identifies a scene's
//! content. The expected lists are worked out from the scene text here, not by the loader.

use std::path::{Path, PathBuf};

use weft_scene::{LoadOptions, load_file, load_str};

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("inputs")
        .join(name);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The value of the attribute `name` in the text of a start tag (`<tag a="1" b="2"/>`).
fn attr<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// The files a scene text names, in document order: the `filename` of each `<include>`,
/// and the value of each `<string>` named `filename` or `fabric`, or named `back` with a
/// `.toml` value (a back fabric file rather than a preset key); a value `$name` is the
/// scene's `<default name="name">`. A small scanner of its own
/// rather than the loader's parser; the example scenes need no more.
fn named_files(text: &str) -> Vec<String> {
    let mut text = text.to_owned();
    while let Some(start) = text.find("<!--") {
        let end = text[start..].find("-->").expect("an unclosed comment") + start + 3;
        text.replace_range(start..end, "");
    }
    let mut files = Vec::new();
    let defaults: Vec<(&str, &str)> = text
        .split('<')
        .skip(1)
        .filter_map(|chunk| {
            let tag = &chunk[..chunk.find('>')?];
            if !tag.starts_with("default ") {
                return None;
            }
            Some((attr(tag, "name")?, attr(tag, "value")?))
        })
        .collect();
    for chunk in text.split('<').skip(1) {
        let tag = &chunk[..chunk.find('>').expect("an unclosed tag")];
        let file = if tag.starts_with("include ") {
            attr(tag, "filename")
        } else if tag.starts_with("string ") {
            match (attr(tag, "name"), attr(tag, "value")) {
                (Some("filename" | "fabric"), v) => v,
                (Some("back"), Some(v)) if v.ends_with(".toml") => Some(v),
                _ => None,
            }
        } else {
            None
        };
        if let Some(f) = file {
            // A whole-value parameter takes the scene's own default.
            let f = match f.strip_prefix('$') {
                Some(name) => defaults
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| *v)
                    .unwrap_or_else(|| panic!("{f}: a parameter without a default")),
                None => f,
            };
            assert!(
                !f.contains('$'),
                "{f}: a parameter inside a file name; extend the test"
            );
            files.push(f.to_owned());
        }
    }
    files
}

#[test]
fn each_example_scene_reports_itself_and_exactly_the_files_it_names() {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 4, "{scenes:?}");
    let mut files_seen = 0;
    for scene in &scenes {
        let text = std::fs::read_to_string(scene).unwrap();
        let mut expected = vec![scene.clone()];
        for f in named_files(&text) {
            // The example scenes include nothing, so every name is relative to scenes/.
            let path = scenes_dir().join(f);
            assert!(
                path.is_file(),
                "{} names {}",
                scene.display(),
                path.display()
            );
            if !expected.contains(&path) {
                expected.push(path);
            }
        }
        files_seen += expected.len() - 1;
        let loaded = load_file(scene, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(loaded.inputs(), expected, "{}", scene.display());
    }
    // velvet-envmap.xml alone names an OBJ, a PLY and an HDR map.
    assert!(files_seen >= 3, "{files_seen}");
}

#[test]
fn velvet_envmap_lists_its_mesh_files_and_environment_map() {
    let scene = scenes_dir().join("velvet-envmap.xml");
    let loaded = load_file(&scene, &LoadOptions::default()).unwrap();
    let names: Vec<&str> = loaded
        .inputs()
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["velvet-envmap.xml", "pillow.obj", "floor.ply", "studio.hdr"]
    );
}

/// A scene of every kind of file, each read more than once or under two spellings:
/// the list names each once, in first-read order, with paths as the loader opened them.
#[test]
fn includes_meshes_images_and_fabrics_are_listed_once_in_first_read_order() {
    let dir = tmp("all-kinds");
    let parts = dir.join("parts");
    std::fs::create_dir_all(&parts).unwrap();
    let assets = scenes_dir().join("assets");
    for f in ["pillow.obj", "floor.ply", "studio.hdr"] {
        let to = if f == "pillow.obj" { &parts } else { &dir };
        std::fs::copy(assets.join(f), to.join(f)).unwrap();
    }
    image::RgbImage::from_pixel(2, 2, image::Rgb([200, 100, 50]))
        .save(dir.join("grey.png"))
        .unwrap();
    std::fs::write(
        parts.join("linen.toml"),
        "preset = \"linen-plain\"\n[weft]\ngamma_v = 21\n",
    )
    .unwrap();
    // The included file's paths are relative to its own folder; it is included twice.
    std::fs::write(
        parts.join("pillow.xml"),
        r#"<scene version="3.0.0">
    <shape type="obj"><string name="filename" value="pillow.obj"/>
        <bsdf type="microcylinder"><string name="fabric" value="linen.toml"/>
            <string name="back" value="./linen.toml"/></bsdf>
    </shape>
</scene>"#,
    )
    .unwrap();
    let texture = |raw: bool| {
        format!(
            "<shape type=\"ply\"><string name=\"filename\" value=\"{}\"/><bsdf type=\"diffuse\">\
             <texture name=\"reflectance\" type=\"bitmap\"><string name=\"filename\" value=\"grey.png\"/>\
             <boolean name=\"raw\" value=\"{raw}\"/></texture></bsdf></shape>",
            if raw { "./floor.ply" } else { "floor.ply" }
        )
    };
    let main = dir.join("main.xml");
    std::fs::write(
        &main,
        format!(
            r#"<scene version="3.0.0">
    <include filename="parts/pillow.xml"/>
    {}
    <include filename="parts/pillow.xml"/>
    {}
    <emitter type="envmap"><string name="filename" value="studio.hdr"/></emitter>
</scene>"#,
            texture(false),
            texture(true)
        ),
    )
    .unwrap();

    let loaded = load_file(&main, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    // The XML files first (includes are expanded while reading), then what the build reads
    // in document order: the included shape's mesh and fabric, the floor and its texture.
    let expected = [
        main.clone(),
        dir.join("parts/pillow.xml"),
        dir.join("parts/pillow.obj"),
        dir.join("parts/linen.toml"),
        dir.join("floor.ply"),
        dir.join("grey.png"),
        dir.join("studio.hdr"),
    ];
    assert_eq!(loaded.inputs(), expected);
    for p in loaded.inputs() {
        assert!(p.is_file(), "{}", p.display());
    }
}

#[test]
fn loading_from_text_lists_only_the_files_read_after_it() {
    let dir = tmp("from-text");
    std::fs::copy(
        scenes_dir().join("assets/pillow.obj"),
        dir.join("pillow.obj"),
    )
    .unwrap();
    std::fs::write(
        dir.join("light.xml"),
        "<scene version=\"3.0.0\"><emitter type=\"constant\"/></scene>",
    )
    .unwrap();
    let load = |body: &str| {
        let text = format!("<scene version=\"3.0.0\">{body}</scene>");
        load_str(&text, "inline.xml", &dir, &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{e}"))
    };
    assert!(load("<shape type=\"cube\"/>").inputs().is_empty());
    let loaded = load(
        "<shape type=\"obj\"><string name=\"filename\" value=\"pillow.obj\"/></shape>\
         <include filename=\"light.xml\"/>",
    );
    assert_eq!(
        loaded.inputs(),
        [dir.join("light.xml"), dir.join("pillow.obj")]
    );
}

#[test]
fn paths_are_as_opened_relative_to_the_working_directory() {
    // A relative scene path gives relative inputs: the loader joins names to the scene's
    // folder and does not make them absolute.
    // (cargo runs integration tests in the package's folder.)
    let relative = Path::new("../../scenes/velvet-envmap.xml");
    let loaded = load_file(relative, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.inputs()[0], relative);
    assert_eq!(
        loaded.inputs()[1],
        Path::new("../../scenes/assets/pillow.obj")
    );
}
