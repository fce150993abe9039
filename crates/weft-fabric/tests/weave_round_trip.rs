//! Writing the weave keys back (weave spec 8.1): `parse_file(file_to_toml(f))` gives `f`'s
//! parameters, transmission, weave and pattern for every kind of `[weave]`, and a fabric
//! without weave keys is written exactly as before the weave existed.

use std::path::{Path, PathBuf};

use weft_bsdf::weave::{SatinFace, TwillDirection, WeaveMatrix};
use weft_bsdf::{PRESET_KEYS, preset};
use weft_fabric::{FabricFile, PatternSource, file_to_toml, load_file, parse_file, to_toml};

/// A fresh directory of this test process, named `name`.
fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "weft-fabric-round-trip-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Reads `text` back from what it writes; returns the first reading and the written text.
fn round_trip(text: &str) -> (FabricFile, String) {
    let first = parse_file(text, "f.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    let written = file_to_toml(&first);
    let again = parse_file(&written, "written.toml").unwrap_or_else(|e| panic!("{e}\n{written}"));
    assert_eq!(again.params, first.params, "\n{written}");
    assert_eq!(
        again.transmission.to_array().map(f32::to_bits),
        first.transmission.to_array().map(f32::to_bits),
        "\n{written}"
    );
    assert_eq!(again.weave, first.weave, "\n{written}");
    assert_eq!(again.pattern, first.pattern, "\n{written}");
    // Writing what was read back gives the same text: nothing drifts.
    assert_eq!(file_to_toml(&again), written);
    (first, written)
}

/// The bytes `weft bsdf show KEY` wrote (after its first, "# Preset" line) before the
/// weave keys were written: `tests/data/written/KEY.toml`, saved from the binary built
/// from main at f0810b8.
fn written_before(key: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/written")
        .join(format!("{key}.toml"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn fabrics_without_weave_keys_are_written_as_before() {
    for key in PRESET_KEYS {
        let p = preset(key).unwrap();
        let before = written_before(key);
        assert_eq!(to_toml(&p), before, "{key}: to_toml");
        assert_eq!(
            file_to_toml(&FabricFile::far(p.clone())),
            before,
            "{key}: file_to_toml"
        );
        let file = parse_file(&format!("preset = \"{key}\"\n"), "f.toml").unwrap();
        assert!(!file.is_woven());
        assert_eq!(file_to_toml(&file), before, "{key}: read from a file");
        assert!(!before.contains("transmission") && !before.contains("[weave]"));
    }
}

const HEAD: &str = "preset = \"linen-plain\"\n";

#[test]
fn every_pattern_round_trips() {
    let densities = "warp_density = 120.30000000000001\nweft_density = 1e-3\n";
    for body in [
        "pattern = \"plain\"",
        "pattern = \"twill\"\nover = 2\nunder = 1\ndirection = \"s\"",
        "pattern = \"twill\"\nover = 3\nunder = 1",
        "pattern = \"satin\"\nharness = 5\nmove = 3\nface = \"weft\"",
        "pattern = \"satin\"\nharness = 8",
        "pattern = \"basket\"",
        "pattern = \"basket\"\nsize = 3",
        "pattern = \"matrix\"\nmatrix = [\"110\", \"011\"]",
    ] {
        let text = format!("{HEAD}[weave]\n{body}\n{densities}");
        let (first, written) = round_trip(&text);
        assert!(first.weave.is_some() && first.pattern.is_some());
        // A weave without a transmission still writes it, black.
        assert!(
            written.contains("\ntransmission = [0.0, 0.0, 0.0]\n"),
            "{written}"
        );
        assert!(written.contains("\nwarp_density = 120.30000000000001\nweft_density = 0.001\n"));
    }
}

#[test]
fn every_key_is_written_out() {
    let text = format!(
        "{HEAD}transmission = [0.8, 0.25, 0.1]\n[weave]\npattern = \"satin\"\nharness = 8\n\
         warp_density = 40\nweft_density = 60.5\nhighlight = false\nhighlight_width = 7.3\n\
         footprint_nodes = 2\nshadows = \"resolved\"\n"
    );
    let (first, written) = round_trip(&text);
    // The satin move the file left out is written: 3 is the default for 8 harnesses
    // (weave spec 2.1).
    assert_eq!(
        first.pattern,
        Some(PatternSource::Satin {
            harness: 8,
            step: 3,
            face: SatinFace::Warp
        })
    );
    let weave_table = written.split("\n[weave]\n").nth(1).unwrap();
    assert_eq!(
        weave_table,
        "pattern = \"satin\"\nharness = 8\nmove = 3\nface = \"warp\"\nwarp_density = 40.0\n\
         weft_density = 60.5\nhighlight = false\nhighlight_width = 7.3\nfootprint_nodes = 2\n\
         shadows = \"resolved\"\n"
    );
    // transmission among the options, before the thread tables.
    let options = written.split("\n[warp]\n").next().unwrap();
    let lines: Vec<&str> = options.lines().collect();
    let t = lines
        .iter()
        .position(|l| *l == "transmission = [0.8, 0.25, 0.1]")
        .unwrap_or_else(|| panic!("{written}"));
    assert!(lines[t - 1].starts_with("gap = "), "{written}");
    assert_eq!(
        first.weave.unwrap().matrix,
        WeaveMatrix::satin(8, Some(3), SatinFace::Warp).unwrap()
    );
}

#[test]
fn a_transmission_without_a_weave_round_trips() {
    let (first, written) = round_trip(&format!("{HEAD}transmission = [0.5, 0.5, 0.5]\n"));
    assert!(first.is_woven() && first.weave.is_none());
    assert!(written.contains("\ntransmission = [0.5, 0.5, 0.5]\n"));
    assert!(!written.contains("[weave]"), "{written}");
}

#[test]
fn a_wif_weave_round_trips_from_another_folder() {
    let dir = scratch_dir("wif");
    let draft = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/assets/twill-2-2.wif");
    std::fs::copy(&draft, dir.join("draft.wif")).unwrap();
    let fabric = dir.join("fabric.toml");
    std::fs::write(
        &fabric,
        format!("{HEAD}[weave]\npattern = \"wif\"\nwif = \"draft.wif\"\nwarp_density = 100\nweft_density = 100\n"),
    )
    .unwrap();
    let first = load_file(&fabric).unwrap_or_else(|e| panic!("{e}"));
    let weave = first.weave.as_ref().unwrap();
    assert_eq!(
        weave.matrix,
        WeaveMatrix::twill(2, 2, TwillDirection::Z).unwrap()
    );
    assert!(weave.colors.is_some(), "the draft's colours are used");
    let absolute = std::fs::canonicalize(dir.join("draft.wif")).unwrap();
    assert_eq!(
        first.pattern,
        Some(PatternSource::Wif {
            path: absolute.clone(),
            colors: true
        })
    );
    // Written into another folder, the file still finds its draft.
    let elsewhere = scratch_dir("wif-elsewhere").join("written.toml");
    let written = file_to_toml(&first);
    assert!(
        written.contains(&format!(
            "\nwif = \"{}\"\nwif_colors = true\n",
            absolute.display()
        )),
        "{written}"
    );
    std::fs::write(&elsewhere, &written).unwrap();
    let again = load_file(&elsewhere).unwrap_or_else(|e| panic!("{e}\n{written}"));
    assert_eq!(again.params, first.params);
    assert_eq!(again.weave, first.weave);
    assert_eq!(again.pattern, first.pattern);
    assert_eq!(file_to_toml(&again), written);
    // wif_colors = false is kept.
    std::fs::write(
        &fabric,
        format!("{HEAD}[weave]\npattern = \"wif\"\nwif = \"draft.wif\"\nwif_colors = false\nwarp_density = 100\nweft_density = 100\n"),
    )
    .unwrap();
    let plain = load_file(&fabric).unwrap();
    assert!(plain.weave.as_ref().unwrap().colors.is_none());
    let written = file_to_toml(&plain);
    std::fs::write(&elsewhere, &written).unwrap();
    let again = load_file(&elsewhere).unwrap();
    assert_eq!(again.weave, plain.weave);
    assert!(written.contains("\nwif_colors = false\n"));
}
