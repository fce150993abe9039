//! Every file a scene reads (the scene, an include, an OBJ or PLY mesh, a fabric file, an
//! image) is named for what it is when it cannot be one: missing, a directory, or a
//! device (`/dev/zero`, `/dev/urandom`, which were read until memory ran out). A file
//! larger than any input of its kind is refused before it is read.

use std::path::{Path, PathBuf};

use weft_scene::{LoadOptions, load_file};

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("weft-scene-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The error of loading the scene file `p`.
fn load_error(p: &Path) -> String {
    match load_file(p, &LoadOptions::default()) {
        Ok(_) => panic!("{}: loaded without an error", p.display()),
        Err(e) => e.to_string(),
    }
}

/// The error of loading the scene `body` (written to `d/scene.xml`).
fn error(d: &Path, body: &str) -> String {
    let scene = d.join("scene.xml");
    std::fs::write(
        &scene,
        format!("<scene version=\"3.0.0\">\n{body}\n</scene>\n"),
    )
    .unwrap();
    match load_file(&scene, &LoadOptions::default()) {
        Ok(_) => panic!("{body}: loaded without an error"),
        Err(e) => e.to_string(),
    }
}

#[track_caller]
fn assert_says(message: &str, words: &[&str]) {
    for w in words {
        assert!(message.contains(w), "'{w}' missing from: {message}");
    }
    assert!(
        !message.contains("os error"),
        "OS error number in: {message}"
    );
}

/// The places a scene names a file, with `{}` for the path.
const USES: [(&str, &str); 5] = [
    (
        "the mesh file",
        "<shape type=\"obj\"><string name=\"filename\" value=\"{}\"/></shape>",
    ),
    (
        "the mesh file",
        "<shape type=\"ply\"><string name=\"filename\" value=\"{}\"/></shape>",
    ),
    ("the included scene file", "<include filename=\"{}\"/>"),
    (
        "the fabric file",
        "<bsdf type=\"microcylinder\" id=\"c\"><string name=\"fabric\" value=\"{}\"/></bsdf>",
    ),
    (
        "image file",
        "<emitter type=\"envmap\"><string name=\"filename\" value=\"{}\"/></emitter>",
    ),
];

#[test]
fn a_directory_a_device_or_a_missing_file_is_named_as_such() {
    let d = dir("kinds");
    let folder = d.join("folder.obj");
    std::fs::create_dir_all(&folder).unwrap();
    for (what, template) in USES {
        let with = |p: &str| template.replace("{}", p);
        let e = error(&d, &with(folder.to_str().unwrap()));
        assert_says(&e, &[what, "folder.obj", "is a directory"]);
        let e = error(&d, &with("missing.file"));
        assert_says(&e, &[what, "missing.file", "does not exist"]);
        #[cfg(unix)]
        for device in ["/dev/zero", "/dev/urandom"] {
            let e = error(&d, &with(device));
            assert_says(&e, &[what, device, "device"]);
        }
    }
}

#[test]
fn the_scene_itself_is_named_as_such() {
    let d = dir("scene");
    let load = |p: &Path| load_error(p);
    assert_says(&load(&d), &["the scene file", "is a directory"]);
    assert_says(&load(&d.join("nope.xml")), &["nope.xml", "does not exist"]);
    #[cfg(unix)]
    assert_says(&load(Path::new("/dev/zero")), &["/dev/zero", "device"]);
}

#[test]
fn a_scene_larger_than_any_scene_is_refused_before_it_is_read() {
    let d = dir("huge");
    let huge = d.join("huge.xml");
    let f = std::fs::File::create(&huge).unwrap();
    // A sparse file: its size is what counts, and no disk is used.
    f.set_len(weft_render::input::MAX_SCENE_BYTES + 1).unwrap();
    let e = load_error(&huge);
    assert_says(&e, &["huge.xml", "268435457 bytes", "256 MiB"]);
    let mesh = d.join("huge.ply");
    let f = std::fs::File::create(&mesh).unwrap();
    f.set_len(weft_render::input::MAX_MESH_BYTES + 1).unwrap();
    let e = error(
        &d,
        &format!(
            "<shape type=\"ply\"><string name=\"filename\" value=\"{}\"/></shape>",
            mesh.display()
        ),
    );
    assert_says(&e, &["huge.ply", "4 GiB"]);
}
