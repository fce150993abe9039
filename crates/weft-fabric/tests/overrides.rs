//! A preset is the base and each key overrides exactly itself.

use weft_bsdf::{FabricParams, FresnelMode, PRESET_KEYS, Quadrature, Rgb, preset};
use weft_fabric::parse;

/// Each case: the lines after `preset = ...`, and the change it must make to the preset.
type Change = fn(&mut FabricParams);

fn cases() -> Vec<(&'static str, Change)> {
    vec![
        ("[warp]\neta = 1.7", |p| p.threads[0].eta = 1.7),
        ("[weft]\neta = 1.25", |p| p.threads[1].eta = 1.25),
        ("[warp]\nalbedo = [0.5, 0.25, 0.125]", |p| {
            p.threads[0].albedo = Rgb::new(0.5, 0.25, 0.125)
        }),
        ("[weft]\nkd = 0.75", |p| p.threads[1].kd = 0.75),
        ("[warp]\ngamma_s = 3", |p| p.threads[0].gamma_s = 3.0),
        ("[weft]\ngamma_v = 40.5", |p| p.threads[1].gamma_v = 40.5),
        ("[warp]\ncoverage = 0.0", |p| p.threads[0].coverage = 0.0),
        ("[weft]\noffsets = [-10, 10]\nlengths = [2.5]", |p| {
            p.threads[1].offsets = vec![-10.0, 10.0];
            p.threads[1].lengths = Some(vec![2.5]);
        }),
        ("gap = [0.5, 0.5, 0.5]", |p| p.gap = Rgb::splat(0.5)),
        ("quadrature = \"control-points\"", |p| {
            p.quadrature = Quadrature::ControlPoints
        }),
        ("tangent_samples = 9", |p| p.tangent_samples = Some(9)),
        ("fresnel = \"schlick\"", |p| {
            p.fresnel = FresnelMode::Schlick
        }),
        // Dotted keys at the top level are the same as a table.
        ("warp.kd = 0.5", |p| p.threads[0].kd = 0.5),
    ]
}

#[test]
fn each_key_changes_exactly_itself_in_every_preset() {
    for key in PRESET_KEYS {
        for (lines, change) in cases() {
            let text = format!("preset = \"{key}\"\n{lines}\n");
            let got = parse(&text, "over.toml").unwrap_or_else(|e| panic!("{key}: {e}\n{text}"));
            let mut want = preset(key).unwrap();
            change(&mut want);
            assert_eq!(got, want, "{key} with\n{lines}");
            assert_ne!(
                got,
                preset(key).unwrap(),
                "{key}: the override must change something\n{lines}"
            );
        }
    }
}

#[test]
fn a_preset_alone_is_the_preset() {
    for key in PRESET_KEYS {
        let got = parse(&format!("preset = \"{key}\"\n"), "p.toml").unwrap();
        assert_eq!(got, preset(key).unwrap(), "{key}");
        // An empty table changes nothing either.
        let got = parse(&format!("preset = \"{key}\"\n[warp]\n[weft]\n"), "p.toml").unwrap();
        assert_eq!(got, preset(key).unwrap(), "{key}");
    }
}

#[test]
fn an_override_of_lengths_only_keeps_the_offsets() {
    let got = parse(
        "preset = \"velvet\"\n[weft]\nlengths = [1, 1, 1]\n",
        "v.toml",
    )
    .unwrap();
    let mut want = preset("velvet").unwrap();
    want.threads[1].lengths = Some(vec![1.0; 3]);
    assert_eq!(got, want);
}

#[test]
fn apply_override_sets_a_key_as_a_file_does() {
    use weft_fabric::OverrideValue::{Integer, Name, Number, Numbers, Rgb as Colour};
    use weft_fabric::{OverrideValue, apply_override};
    let cases: Vec<(&str, Vec<(&str, OverrideValue)>)> = vec![
        ("[warp]\neta = 1.7", vec![("warp.eta", Number(1.7))]),
        // An integer is read as a number, as in a file.
        ("[weft]\ngamma_s = 3", vec![("weft.gamma_s", Integer(3))]),
        (
            "[warp]\nalbedo = [0.5, 0.25, 0.125]",
            vec![("warp.albedo", Colour(Rgb::new(0.5, 0.25, 0.125)))],
        ),
        (
            "[weft]\noffsets = [-10, 10]\nlengths = [2.5]",
            vec![
                ("weft.offsets", Numbers(vec![-10.0, 10.0])),
                ("weft.lengths", Numbers(vec![2.5])),
            ],
        ),
        (
            "gap = [0.5, 0.5, 0.5]",
            vec![("gap", Colour(Rgb::splat(0.5)))],
        ),
        (
            "quadrature = \"control-points\"",
            vec![("quadrature", Name("control-points".into()))],
        ),
        ("tangent_samples = 9", vec![("tangent_samples", Integer(9))]),
        (
            "fresnel = \"schlick\"",
            vec![("fresnel", Name("schlick".into()))],
        ),
    ];
    for key in PRESET_KEYS {
        for (lines, overrides) in &cases {
            let text = format!("preset = \"{key}\"\n{lines}\n");
            let want = parse(&text, "over.toml").unwrap();
            let mut got = preset(key).unwrap();
            for (k, v) in overrides {
                apply_override(&mut got, k, v.clone()).unwrap();
            }
            assert_eq!(got, want, "{key} with\n{lines}");
        }
    }
}
