//! The weave keys of the fabric file (weave spec 8.1): `transmission` and `[weave]`,
//! every error naming the key and its line.

use weft_bsdf::weave::{SatinFace, ShadowMode, TwillDirection, WeaveMatrix};
use weft_fabric::{FabricFileError, parse, parse_file};

fn error(text: &str) -> FabricFileError {
    match parse_file(text, "f.toml") {
        Ok(f) => panic!("expected an error for\n{text}\ngot {f:?}"),
        Err(e) => e,
    }
}

const HEAD: &str =
    "preset = \"linen-plain\"\n[weave]\nwarp_density = 120.0\nweft_density = 100.0\n";

#[test]
fn the_spec_example_reads() {
    let text = "preset = \"linen-plain\"\ntransmission = [0.8, 0.8, 0.8]\n\n[weave]\npattern = \"twill\"\nover = 2\nunder = 1\ndirection = \"s\"\nwarp_density = 120.0\nweft_density = 100.0\n";
    let f = parse_file(text, "f.toml").unwrap();
    let w = f.weave.unwrap();
    assert_eq!(
        w.matrix,
        WeaveMatrix::twill(2, 1, TwillDirection::S).unwrap()
    );
    assert_eq!((w.warp_density, w.weft_density), (120.0, 100.0));
    assert_eq!(f.transmission.to_array(), [0.8; 3]);
    assert!(w.highlight && w.highlight_width == 20.0 && w.footprint_nodes == 4);
    assert_eq!(w.shadows, ShadowMode::Averaged);
    // The far-field reader refuses the weave keys rather than dropping them.
    let e = parse(text, "f.toml").unwrap_err();
    assert_eq!((e.line(), e.key()), (Some(2), Some("transmission")));
}

#[test]
fn every_pattern_reads() {
    for (body, want) in [
        ("pattern = \"plain\"", WeaveMatrix::plain()),
        (
            "pattern = \"satin\"\nharness = 8",
            WeaveMatrix::satin(8, Some(3), SatinFace::Warp).unwrap(),
        ),
        (
            "pattern = \"satin\"\nharness = 5\nmove = 3\nface = \"weft\"",
            WeaveMatrix::satin(5, Some(3), SatinFace::Weft).unwrap(),
        ),
        ("pattern = \"basket\"", WeaveMatrix::basket(2).unwrap()),
        (
            "pattern = \"basket\"\nsize = 3",
            WeaveMatrix::basket(3).unwrap(),
        ),
        (
            "pattern = \"matrix\"\nmatrix = [\"110\", \"011\"]",
            WeaveMatrix::from_strings(&["110", "011"], "m").unwrap(),
        ),
    ] {
        let text = format!("{HEAD}{body}\nshadows = \"resolved\"\nhighlight = false\n");
        let f = parse_file(&text, "f.toml").unwrap_or_else(|e| panic!("{e}"));
        let w = f.weave.unwrap();
        assert_eq!(w.matrix, want, "{body}");
        assert_eq!(w.shadows, ShadowMode::Resolved);
        assert!(!w.highlight);
    }
    // No weave, no transmission: the defaults.
    let f = parse_file("preset = \"velvet\"\n", "f.toml").unwrap();
    assert!(f.weave.is_none() && f.transmission.to_array() == [0.0; 3]);
}

#[test]
fn errors_name_the_key_and_line() {
    let cases = [
        // (the lines after HEAD, line of the error, key, text in the message)
        (
            "pattern = \"satin\"\nharness = 6",
            5,
            "weave.move",
            "no regular satin on 6 harnesses",
        ),
        (
            "pattern = \"satin\"\nharness = 5\nmove = 5",
            7,
            "weave.move",
            "coprime",
        ),
        (
            "pattern = \"twill\"\nover = 0\nunder = 1",
            6,
            "weave.over",
            "from 1 to 63",
        ),
        (
            "pattern = \"twill\"\nover = 2",
            2,
            "weave.under",
            "missing 'weave.under'",
        ),
        (
            "pattern = \"plain\"\nharness = 5",
            6,
            "weave.harness",
            "'harness' is only valid with pattern = \"satin\"",
        ),
        (
            "pattern = \"plaid\"",
            5,
            "weave.pattern",
            "expected \"plain\"",
        ),
        (
            "pattern = \"plain\"\nhighlight_width = 0.5",
            6,
            "weave.highlight_width",
            "from 1 to 90",
        ),
        (
            "pattern = \"plain\"\nfootprint_nodes = 9",
            6,
            "weave.footprint_nodes",
            "from 1 to 8",
        ),
        (
            "pattern = \"plain\"\nshadows = \"soft\"",
            6,
            "weave.shadows",
            "\"averaged\" or \"resolved\"",
        ),
        (
            "pattern = \"plain\"\nhiglight = true",
            6,
            "higlight",
            "did you mean 'highlight'",
        ),
        (
            "pattern = \"matrix\"\nmatrix = [\"10\", \"1\"]",
            6,
            "weave.matrix[1]",
            "length of row 0",
        ),
        (
            "pattern = \"wif\"\nwif = \"nowhere.wif\"",
            6,
            "weave.wif",
            "in wif 'nowhere.wif'",
        ),
    ];
    for (body, line, key, message) in cases {
        let e = error(&format!("{HEAD}{body}\n"));
        assert_eq!(e.line(), Some(line), "{e}");
        assert_eq!(e.key(), Some(key), "{e}");
        assert!(e.to_string().contains(message), "{e}");
    }
    let e = error("preset = \"linen-plain\"\n[weave]\npattern = \"plain\"\nweft_density = 1.0\n");
    assert_eq!(e.key(), Some("weave.warp_density"), "{e}");
    let e = error(
        "preset = \"linen-plain\"\n[weave]\npattern = \"plain\"\nweft_density = 1.0\nwarp_density = -1\n",
    );
    assert_eq!(
        (e.key(), e.line()),
        (Some("weave.warp_density"), Some(5)),
        "{e}"
    );
    // Check 10 (a): gap + transmission above 1, with the values in the message.
    let e =
        error("preset = \"linen-plain\"\ngap = [0.5, 0.2, 0.2]\ntransmission = [0.6, 0.1, 0.1]\n");
    assert_eq!((e.key(), e.line()), (Some("transmission"), Some(3)), "{e}");
    assert!(e.to_string().contains("0.5 + 0.6"), "{e}");
    let e = error("preset = \"linen-plain\"\ntransmission = [0.6, 1.1, 0.1]\n");
    assert!(e.to_string().contains("transmission.g"), "{e}");
}

#[test]
fn a_wif_draft_is_read_relative_to_the_fabric_file() {
    let dir = std::env::temp_dir().join(format!("weft-weave-keys-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let draft = "[WIF]\nVersion=1.1\n[WEAVING]\nShafts=2\nTreadles=2\nRising Shed=true\n[WARP]\nThreads=2\n[WEFT]\nThreads=2\n[THREADING]\n1=1\n2=2\n[TIEUP]\n1=1\n2=2\n[TREADLING]\n1=1\n2=2\n";
    std::fs::write(dir.join("plain.wif"), draft).unwrap();
    std::fs::write(
        dir.join("bad.wif"),
        draft.replace("2=2\n[TIEUP]", "2=5\n[TIEUP]"),
    )
    .unwrap();
    let fabric = dir.join("f.toml");
    let file = fabric.display().to_string();
    let f = parse_file(
        &format!("{HEAD}pattern = \"wif\"\nwif = \"plain.wif\"\n"),
        &file,
    )
    .unwrap();
    assert_eq!(f.weave.unwrap().matrix, WeaveMatrix::plain());
    let e = parse_file(
        &format!("{HEAD}pattern = \"wif\"\nwif = \"bad.wif\"\n"),
        &file,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("{file}:6:7: in wif 'bad.wif': ")),
        "{msg}"
    );
    assert!(
        msg.ends_with("bad.wif:13: shaft 5 out of range 1..2"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
