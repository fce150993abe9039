//! Replays the committed fuzz corpus (`fuzz/corpus/{xml,obj,ply,fabric,checkpoint,part}`) through the same
//! entry points the fuzz targets use: each input must give Ok or an error, never panic,
//! and a mesh a reader accepts must be valid. The fuzzers themselves need nightly; this
//! runs in the normal test suite.

use std::path::{Path, PathBuf};

fn corpus(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no corpus in {}", dir.display());
    files
}

#[test]
fn xml_corpus_loads_or_fails_cleanly() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut loaded = 0;
    for f in corpus("xml") {
        let bytes = std::fs::read(&f).unwrap();
        if let Ok(text) = std::str::from_utf8(&bytes) {
            let r = weft_scene::load_str(text, "fuzz.xml", &scenes, &Default::default());
            loaded += usize::from(r.is_ok());
        }
    }
    // The hand-written seeds are valid scenes.
    assert!(loaded >= 6, "only {loaded} corpus scenes loaded");
}

#[test]
fn obj_corpus_reads_or_fails_cleanly() {
    for f in corpus("obj") {
        let bytes = std::fs::read(&f).unwrap();
        if let Ok((mesh, _)) = weft_scene::read_obj(&bytes, "fuzz.obj") {
            mesh.validate()
                .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        }
    }
}

#[test]
fn ply_corpus_reads_or_fails_cleanly() {
    for f in corpus("ply") {
        let bytes = std::fs::read(&f).unwrap();
        if let Ok(mesh) = weft_scene::read_ply(&bytes, "fuzz.ply") {
            // Too far is refused by the loader's validate call, naming the file.
            match mesh.validate() {
                Ok(()) | Err(weft_render::MeshError::TooFar { .. }) => {}
                Err(e) => panic!("{}: {e}", f.display()),
            }
        }
    }
}

#[test]
fn fabric_corpus_parses_or_fails_cleanly() {
    let mut parsed = 0;
    for f in corpus("fabric") {
        let bytes = std::fs::read(&f).unwrap();
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        if let Ok(params) = weft_fabric::parse(text, "fuzz.toml") {
            weft_bsdf::Fabric::new(params.clone())
                .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            let again = weft_fabric::parse(&weft_fabric::to_toml(&params), "again.toml").unwrap();
            assert_eq!(again, params, "{}", f.display());
            parsed += 1;
        }
    }
    // The presets and the override seed are valid fabrics.
    assert!(parsed >= 7, "only {parsed} corpus fabrics parsed");
}

#[test]
fn checkpoint_corpus_reads_or_fails_cleanly() {
    let mut read = 0;
    for f in corpus("checkpoint") {
        let bytes = std::fs::read(&f).unwrap();
        if let Ok(c) = weft_render::Checkpoint::from_bytes(&bytes) {
            assert_eq!(c.to_bytes(), bytes, "{}", f.display());
            read += 1;
        }
    }
    assert!(read >= 2, "only {read} corpus checkpoints read");
}

#[test]
fn part_corpus_reads_or_fails_cleanly() {
    let mut read = 0;
    for f in corpus("part") {
        let bytes = std::fs::read(&f).unwrap();
        if let Ok(part) = weft_render::Part::from_exr_bytes(&bytes, &f) {
            let again = part.to_exr_bytes().unwrap();
            weft_render::Part::from_exr_bytes(&again, &f).unwrap();
            read += 1;
        }
    }
    assert!(read >= 2, "only {read} corpus parts read");
}
