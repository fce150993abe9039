//! Every way a fabric file can be wrong, each asserting the line (and column), the key and
//! what the message says. Line numbers are counted by hand from the texts below.

use weft_fabric::{ErrorKind, FabricFileError, parse};

fn error(text: &str) -> FabricFileError {
    match parse(text, "fabric.toml") {
        Ok(params) => panic!("expected an error for\n{text}\ngot {params:?}"),
        Err(e) => e,
    }
}

/// A complete file without a preset (a copy of linen-plain's values written by hand).
const FULL: &str = r#"[warp]
eta = 1.46
albedo = [0.06, 0.24, 0.3]
kd = 0.3
gamma_s = 12.0
gamma_v = 24.0
coverage = 0.33
offsets = [-25.0, 25.0]

[weft]
eta = 1.46
albedo = [0.06, 0.24, 0.3]
kd = 0.3
gamma_s = 12.0
gamma_v = 24.0
coverage = 0.33
offsets = [-25.0, 25.0]
lengths = [1.0]
"#;

/// `FULL` with line `line` (1-based) replaced.
fn full_with(line: usize, replacement: &str) -> String {
    let mut lines: Vec<&str> = FULL.lines().collect();
    lines[line - 1] = replacement;
    lines.join("\n") + "\n"
}

#[test]
fn the_full_file_without_preset_is_valid() {
    let p = parse(FULL, "fabric.toml").unwrap();
    assert_eq!(p.threads[0].eta, 1.46);
    assert_eq!(p.threads[1].offsets, vec![-25.0, 25.0]);
    assert_eq!(p.threads[0].lengths, None);
    assert_eq!(p.threads[1].lengths, Some(vec![1.0]));
    assert_eq!(p.tangent_samples, None);
}

#[test]
fn unknown_key_in_a_thread_table_names_key_line_column_and_suggests() {
    let text = "preset = \"linen-plain\"\n\n[warp]\neta = 1.5\n\n\ngama_s = 3.0\n";
    let e = error(text);
    assert_eq!((e.line(), e.column()), (Some(7), Some(1)));
    assert_eq!(e.key(), Some("gama_s"));
    let msg = e.to_string();
    assert!(
        msg.starts_with("fabric.toml:7:1: unknown key 'gama_s' in [warp]; expected one of: eta, albedo, kd, gamma_s"),
        "{msg}"
    );
    assert!(msg.ends_with("did you mean 'gamma_s'?"), "{msg}");
}

#[test]
fn unknown_key_at_top_level_and_indented() {
    let e = error("preset = \"velvet\"\nfresnell = \"exact\"\n");
    assert_eq!((e.line(), e.column()), (Some(2), Some(1)));
    assert!(
        e.to_string()
            .contains("unknown key 'fresnell' in the top level")
    );
    assert!(e.to_string().contains("did you mean 'fresnel'?"));

    // Column counts characters from 1.
    let e = error("preset = \"velvet\"\n[weft]\n   colour = [1, 2, 3]\n");
    assert_eq!((e.line(), e.column()), (Some(3), Some(4)));
    assert!(!e.to_string().contains("did you mean"), "{e}");
}

#[test]
fn the_earliest_of_several_problems_is_reported() {
    // Keys are stored sorted, so "zzz" (line 2) is seen after "aaa" (line 3) and the
    // error must still be the one on line 2.
    let e = error("preset = \"velvet\"\nzzz = 1\naaa = 2\n");
    assert_eq!(e.line(), Some(2));
    assert_eq!(e.key(), Some("zzz"));
}

#[test]
fn wrong_types_name_key_line_and_expectation() {
    let e = error(&full_with(2, "eta = \"1.46\""));
    assert_eq!((e.line(), e.column()), (Some(2), Some(7)));
    assert_eq!(e.key(), Some("warp.eta"));
    assert!(
        e.to_string()
            .contains("'warp.eta' must be a number, found the string \"1.46\""),
        "{e}"
    );

    let e = error(&full_with(12, "albedo = [0.1, 0.2]"));
    assert_eq!(e.line(), Some(12));
    assert!(
        e.to_string().contains(
            "'weft.albedo' must be an array of 3 numbers [r, g, b], found an array of 2 elements"
        ),
        "{e}"
    );

    let e = error(&full_with(8, "offsets = [-25.0, true]"));
    assert_eq!((e.line(), e.column()), (Some(8), Some(19)));
    assert_eq!(e.key(), Some("warp.offsets[1]"));

    let e = error("preset = \"velvet\"\nwarp = 3\n");
    assert_eq!(e.line(), Some(2));
    assert!(e.to_string().contains("'warp' must be a table"), "{e}");

    let e = error("preset = \"velvet\"\ntangent_samples = 8.0\n");
    assert_eq!(e.line(), Some(2));
    assert!(
        e.to_string().contains("must be an integer from 1 to"),
        "{e}"
    );

    let e = error("preset = 7\n");
    assert_eq!(e.line(), Some(1));
    assert!(
        e.to_string()
            .contains("'preset' must be a preset key in quotes"),
        "{e}"
    );
}

#[test]
fn option_values_outside_their_choices() {
    let e = error("preset = \"velvet\"\n\nquadrature = \"gauss\"\n");
    assert_eq!(e.line(), Some(3));
    assert!(
        e.to_string()
            .contains("expected \"midpoint\" or \"control-points\", got \"gauss\""),
        "{e}"
    );
    let e = error("preset = \"velvet\"\nfresnel = \"approx\"\n");
    assert_eq!(e.line(), Some(2));
    for bad in ["0", "-3", "65537"] {
        let e = error(&format!("preset = \"velvet\"\ntangent_samples = {bad}\n"));
        assert_eq!(e.line(), Some(2), "{bad}");
        assert_eq!(e.key(), Some("tangent_samples"));
    }
}

#[test]
fn missing_thread_parameter_without_preset_is_named() {
    // Drop line 6 (warp.gamma_v).
    let e = error(&full_with(6, ""));
    assert_eq!(e.key(), Some("warp.gamma_v"));
    assert_eq!(
        (e.line(), e.column()),
        (Some(1), Some(1)),
        "points at the [warp] header"
    );
    assert!(e.to_string().contains("missing 'warp.gamma_v'"), "{e}");

    let e = error(&full_with(16, "# no coverage"));
    assert_eq!(e.key(), Some("weft.coverage"));
    assert_eq!(e.line(), Some(10));

    // A whole table missing.
    let warp_only: String = FULL.lines().take(8).collect::<Vec<_>>().join("\n");
    let e = error(&warp_only);
    assert_eq!(e.key(), Some("[weft]"));
    assert!(
        e.to_string().starts_with("fabric.toml: missing '[weft]'"),
        "{e}"
    );

    // lengths is optional: dropping it is fine.
    assert!(parse(&full_with(18, ""), "fabric.toml").is_ok());
}

#[test]
fn eta_at_most_one_is_reported_at_its_line() {
    for bad in ["1.0", "0.5", "-2"] {
        let e = error(&full_with(11, &format!("eta = {bad}")));
        assert_eq!(e.line(), Some(11), "eta = {bad}");
        assert_eq!(e.key(), Some("weft.eta"));
        assert!(matches!(*e.kind, ErrorKind::Invalid { .. }));
        assert!(e.to_string().contains("index of refraction > 1"), "{e}");
    }
    // Just above 1 is fine.
    assert!(parse(&full_with(11, "eta = 1.0001"), "fabric.toml").is_ok());
}

#[test]
fn negative_or_zero_widths_are_reported_at_their_line() {
    let e = error(&full_with(5, "gamma_s = -1.0"));
    assert_eq!((e.line(), e.key()), (Some(5), Some("warp.gamma_s")));
    let e = error(&full_with(15, "gamma_v = 0"));
    assert_eq!((e.line(), e.key()), (Some(15), Some("weft.gamma_v")));
}

#[test]
fn kd_outside_the_unit_interval() {
    let e = error(&full_with(4, "kd = 1.5"));
    assert_eq!((e.line(), e.key()), (Some(4), Some("warp.kd")));
    assert!(
        e.to_string()
            .contains("expected a value in [0, 1], got 1.5"),
        "{e}"
    );
    let e = error(&full_with(13, "kd = -0.01"));
    assert_eq!((e.line(), e.key()), (Some(13), Some("weft.kd")));
    assert!(parse(&full_with(13, "kd = 1"), "fabric.toml").is_ok());
}

#[test]
fn coverage_sum_above_one() {
    let e = error(&full_with(16, "coverage = 0.7"));
    assert_eq!((e.line(), e.key()), (Some(16), Some("weft.coverage")));
    assert!(e.to_string().contains("at most 1"), "{e}");
    // Only the warp's is set by the file; the weft's 0.5 comes from velvet: the error
    // points at the key the file does set.
    let e = error("preset = \"velvet\"\n[warp]\ncoverage = 0.6\n");
    assert_eq!(e.line(), Some(3));
    assert!(e.to_string().contains("comes from the preset"), "{e}");
}

#[test]
fn lengths_count_mismatch() {
    let e = error(&full_with(18, "lengths = [1.0, 2.0]"));
    assert_eq!((e.line(), e.key()), (Some(18), Some("weft.lengths")));
    assert!(
        e.to_string()
            .contains("expected 1 segment lengths for 2 offsets, got 2"),
        "{e}"
    );
    // Offsets changed over a preset that has lengths: the error is at the offsets line.
    let e = error("preset = \"silk-shot\"\n[warp]\noffsets = [-25, 25]\n");
    assert_eq!((e.line(), e.key()), (Some(3), Some("warp.lengths")));
    // A negative length is at its element.
    let e = error("preset = \"velvet\"\n[weft]\nlengths = [0.5, 0.0,\n  -0.5]\n");
    assert_eq!(
        (e.line(), e.column(), e.key()),
        (Some(4), Some(3), Some("weft.lengths[2]"))
    );
}

#[test]
fn nan_anywhere_is_rejected_at_its_line() {
    let cases = [
        (2, "eta = nan", "warp.eta"),
        (3, "albedo = [0.1, nan, 0.3]", "warp.albedo.g"),
        (4, "kd = -nan", "warp.kd"),
        (5, "gamma_s = +nan", "warp.gamma_s"),
        (7, "coverage = nan", "warp.coverage"),
        (8, "offsets = [nan, 25.0]", "warp.offsets[0]"),
        (18, "lengths = [nan]", "weft.lengths[0]"),
        (11, "eta = inf", "weft.eta"),
    ];
    for (line, replacement, key) in cases {
        let e = error(&full_with(line, replacement));
        assert_eq!(
            (e.line(), e.key()),
            (Some(line), Some(key)),
            "{replacement}: {e}"
        );
    }
    let e = error("preset = \"velvet\"\ngap = [0, 0, nan]\n");
    assert_eq!((e.line(), e.key()), (Some(2), Some("gap.b")));
}

#[test]
fn unknown_preset_names_the_valid_ones_and_suggests() {
    let e = error("\npreset = \"linen-plian\"\n");
    assert_eq!((e.line(), e.column()), (Some(2), Some(10)));
    let msg = e.to_string();
    assert!(msg.contains("unknown preset 'linen-plian'"), "{msg}");
    assert!(msg.contains("linen-plain, silk-crepe-de-chine"), "{msg}");
    assert!(msg.ends_with("did you mean 'linen-plain'?"), "{msg}");
}

#[test]
fn toml_syntax_errors_have_a_position() {
    let e = error("preset = \"velvet\"\n[warp\n");
    assert_eq!(e.line(), Some(2));
    assert!(e.to_string().starts_with("fabric.toml:2:"), "{e}");
    let e = error("preset = \"velvet\"\npreset = \"linen-plain\"\n");
    assert_eq!(e.line(), Some(2), "duplicate key: {e}");
}

#[test]
fn an_offset_out_of_range_is_at_its_element() {
    let e = error(&full_with(8, "offsets = [-25.0, 95.0]"));
    assert_eq!(
        (e.line(), e.column(), e.key()),
        (Some(8), Some(19), Some("warp.offsets[1]"))
    );
}
