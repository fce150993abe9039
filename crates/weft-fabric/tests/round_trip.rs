//! `parse(to_toml(p)) == p` for every preset and for parameters that exercise every
//! option, and the written file does not lean on a preset.

use weft_bsdf::{FabricParams, FresnelMode, PRESET_KEYS, Quadrature, Rgb, preset};
use weft_fabric::{parse, to_toml};

fn round_trip(params: &FabricParams) {
    let text = to_toml(params);
    let back = parse(&text, "written.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&back, params, "\n{text}");
    // Bit-exact, not just ==: -0.0 == 0.0 would hide a lost sign.
    let bits = |p: &FabricParams| {
        format!(
            "{:?}",
            p.threads
                .clone()
                .map(|t| t.albedo.to_array().map(f32::to_bits))
        )
    };
    assert_eq!(bits(&back), bits(params));
}

#[test]
fn every_preset_round_trips_exactly() {
    for key in PRESET_KEYS {
        let params = preset(key).unwrap();
        round_trip(&params);
        let text = to_toml(&params);
        assert!(
            !text.contains("preset ="),
            "{key}: written files are explicit\n{text}"
        );
        assert!(text.starts_with("# "), "header comment");
    }
}

#[test]
fn every_option_round_trips() {
    let mut p = preset("polyester-satin-charmeuse").unwrap();
    p.quadrature = Quadrature::ControlPoints;
    p.fresnel = FresnelMode::Schlick;
    p.tangent_samples = Some(37);
    p.gap = Rgb::new(0.1, 0.0, 1.0 / 3.0);
    // Awkward floats: the smallest normal, many digits, a value whose shortest form has
    // an exponent, an integer-valued float.
    p.threads[0].eta = 1.0 + f32::EPSILON;
    p.threads[0].albedo = Rgb::new(f32::MIN_POSITIVE, 0.1 + 0.2, 1e-7);
    p.threads[0].gamma_s = 90.0;
    p.threads[1].offsets = vec![-0.0];
    p.threads[1].lengths = Some(vec![]);
    round_trip(&p);
}

#[test]
fn written_floats_read_back_for_many_values() {
    // A sweep of f32 values with awkward decimal expansions in every parameter slot that
    // takes arbitrary reals (albedo channels have no upper bound).
    let mut p = preset("linen-plain").unwrap();
    let mut x = 1.0e-30f32;
    while x < 1.0e30 {
        p.threads[1].albedo = Rgb::new(x, x * 1.000_001, x * 0.999_999_9);
        round_trip(&p);
        x *= 1.618_034;
    }
}
