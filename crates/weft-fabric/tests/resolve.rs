//! `resolve` (the `KEY|FILE.toml` argument), `load`, `from_table` and the preset
//! descriptions.

use weft_bsdf::{PRESET_KEYS, preset};
use weft_fabric::{ErrorKind, from_table, load, preset_description, resolve};

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("weft-fabric-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn a_key_resolves_to_its_preset() {
    for key in PRESET_KEYS {
        assert_eq!(resolve(key).unwrap(), preset(key).unwrap());
    }
}

#[test]
fn an_unknown_key_lists_the_presets_and_suggests() {
    let e = resolve("velvit").unwrap_err();
    assert!(matches!(*e.kind, ErrorKind::UnknownFabric { .. }));
    let msg = e.to_string();
    for key in PRESET_KEYS {
        assert!(msg.contains(key), "{msg}");
    }
    assert!(msg.contains("or a fabric file ending in .toml"), "{msg}");
    assert!(msg.ends_with("did you mean 'velvet'?"), "{msg}");
    assert!(
        !resolve("cotton")
            .unwrap_err()
            .to_string()
            .contains("did you mean")
    );
}

#[test]
fn a_toml_path_is_loaded_and_errors_name_it() {
    let path = scratch("resolve.toml");
    std::fs::write(&path, "preset = \"silk-shot\"\n[weft]\neta = 1.6\n").unwrap();
    let mut want = preset("silk-shot").unwrap();
    want.threads[1].eta = 1.6;
    assert_eq!(resolve(path.to_str().unwrap()).unwrap(), want);
    assert_eq!(load(&path).unwrap(), want);

    std::fs::write(&path, "preset = \"silk-shot\"\n[weft]\neta = 0.6\n").unwrap();
    let e = resolve(path.to_str().unwrap()).unwrap_err();
    assert_eq!(e.file, path.display().to_string());
    assert!(
        e.to_string().starts_with(&format!(
            "{}:3:1: invalid value for 'weft.eta'",
            path.display()
        )),
        "{e}"
    );

    let missing = scratch("does-not-exist.toml");
    let e = resolve(missing.to_str().unwrap()).unwrap_err();
    assert!(matches!(*e.kind, ErrorKind::Read { .. }));
    assert_eq!(
        e.to_string(),
        format!("{}: the fabric file does not exist", missing.display())
    );
}

#[test]
fn a_directory_a_device_or_a_huge_file_is_named_as_such() {
    let folder = scratch("folder.toml");
    std::fs::create_dir_all(&folder).unwrap();
    let says = |path: &std::path::Path, what: &str| {
        let e = resolve(path.to_str().unwrap()).unwrap_err().to_string();
        assert_eq!(e, format!("{}: the fabric file {what}", path.display()));
    };
    says(&folder, "is a directory, not a file");
    #[cfg(unix)]
    for device in ["/dev/zero.toml", "/dev/urandom"] {
        // resolve() takes a .toml name as a file; load() any name.
        let e = weft_fabric::load(device.trim_end_matches(".toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with("the fabric file is a device or another special file, not a regular file"),
            "{e}"
        );
    }
    let huge = scratch("huge.toml");
    let f = std::fs::File::create(&huge).unwrap();
    // Sparse: the size counts, no disk is used.
    f.set_len(weft_fabric::MAX_FILE_BYTES + 1).unwrap();
    says(&huge, "is larger than the 16 MiB a fabric file may hold");
    let latin1 = scratch("latin1.toml");
    std::fs::write(&latin1, b"# caf\xe9\n").unwrap();
    says(&latin1, "is not UTF-8 text (invalid byte at offset 5)");
}

#[test]
fn a_fabric_inside_a_larger_document_reports_lines_of_that_document() {
    // A scene file with the fabric as a nested table: lines count from the scene's top.
    let scene = "[camera]\nfov = 40\n\n[material.cloth]\npreset = \"velvet\"\nweft.kd = 0.5\nwarp.gama_s = 1\n";
    let doc = toml::de::DeTable::parse(scene).unwrap();
    let cloth = doc.get_ref()["material"].get_ref().as_table().unwrap()["cloth"]
        .get_ref()
        .as_table()
        .unwrap();
    let e = from_table(cloth, scene, "scene.toml").unwrap_err();
    assert_eq!((e.line(), e.column()), (Some(7), Some(6)), "{e}");
    assert!(
        e.to_string().contains("unknown key 'gama_s' in [warp]"),
        "{e}"
    );

    let fixed = scene.replace("gama_s", "gamma_s");
    let doc = toml::de::DeTable::parse(&fixed).unwrap();
    let cloth = doc.get_ref()["material"].get_ref().as_table().unwrap()["cloth"]
        .get_ref()
        .as_table()
        .unwrap();
    let got = from_table(cloth, &fixed, "scene.toml").unwrap();
    let mut want = preset("velvet").unwrap();
    want.threads[1].kd = 0.5;
    want.threads[0].gamma_s = 1.0;
    assert_eq!(got, want);
}

#[test]
fn every_preset_and_only_presets_have_a_description() {
    for key in PRESET_KEYS {
        let d = preset_description(key).unwrap_or_else(|| panic!("{key}"));
        assert!(!d.is_empty() && !d.contains('\n'), "{key}: one line");
    }
    assert_eq!(preset_description("cotton"), None);
}
