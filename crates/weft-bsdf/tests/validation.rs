//! Every invalid parameter is refused with the field it concerns (issue 2's list).

use weft_bsdf::{Fabric, FabricError, FabricParams};

fn linen() -> FabricParams {
    weft_bsdf::preset("linen-plain").unwrap()
}

fn refused(p: FabricParams, field: &str, words: &str) {
    let err = Fabric::new(p).expect_err("must be refused");
    assert_eq!(err.field(), Some(field), "{err}");
    let text = err.to_string();
    assert!(text.contains(words), "'{text}' should mention '{words}'");
}

#[test]
fn index_of_refraction_must_exceed_one() {
    for eta in [1.0, 0.5, -2.0, f32::NAN, f32::INFINITY] {
        let mut p = linen();
        p.threads[0].eta = eta;
        refused(p, "warp.eta", "> 1");
    }
}

#[test]
fn widths_must_be_positive() {
    let mut p = linen();
    p.threads[1].gamma_s = -3.0;
    refused(p, "weft.gamma_s", "> 0");
    let mut p = linen();
    p.threads[0].gamma_v = 0.0;
    refused(p, "warp.gamma_v", "> 0");
}

#[test]
fn kd_and_coverage_are_fractions() {
    let mut p = linen();
    p.threads[0].kd = 1.5;
    refused(p, "warp.kd", "[0, 1]");
    let mut p = linen();
    p.threads[1].coverage = -0.1;
    refused(p, "weft.coverage", "[0, 1]");
    let mut p = linen();
    p.threads[0].coverage = 0.6;
    p.threads[1].coverage = 0.6;
    refused(p, "weft.coverage", "at most 1");
}

#[test]
fn lengths_must_match_offsets_and_have_length() {
    let mut p = linen();
    p.threads[0].lengths = Some(vec![1.0, 1.0]);
    refused(
        p,
        "warp.lengths",
        "expected 1 segment lengths for 2 offsets, got 2",
    );
    let mut p = linen();
    p.threads[1].lengths = Some(vec![0.0]);
    refused(p, "weft.lengths", "total length 0");
    let mut p = linen();
    p.threads[1].lengths = Some(vec![-1.0]);
    refused(p, "weft.lengths[0]", ">= 0");
    let mut p = linen();
    p.threads[0].offsets.clear();
    refused(p, "warp.offsets", "at least one");
}

#[test]
fn nan_anywhere_is_refused() {
    let mut p = linen();
    p.threads[0].albedo.y = f32::NAN;
    refused(p, "warp.albedo.g", "finite");
    let mut p = linen();
    p.threads[1].offsets[1] = f32::NAN;
    refused(p, "weft.offsets[1]", "[-90, 90]");
    let mut p = linen();
    p.threads[0].kd = f32::NAN;
    refused(p, "warp.kd", "[0, 1]");
    let mut p = linen();
    p.gap.z = f32::NAN;
    refused(p, "gap.b", "finite");
    let mut p = linen();
    p.threads[1].lengths = Some(vec![f32::NAN]);
    refused(p, "weft.lengths[0]", "finite");
}

#[test]
fn unknown_preset_lists_the_valid_ones() {
    let err = Fabric::preset("satin").unwrap_err();
    assert!(matches!(err, FabricError::UnknownPreset { .. }));
    let text = err.to_string();
    for key in weft_bsdf::PRESET_KEYS {
        assert!(text.contains(key), "{text}");
    }
}

#[test]
fn every_preset_is_valid() {
    for key in weft_bsdf::PRESET_KEYS {
        Fabric::preset(key).unwrap_or_else(|e| panic!("{key}: {e}"));
    }
}

/// Memory and time grow as 1 / width: tiny widths are refused with the bound, and the
/// width the message names as the least is accepted (a hand check of the rule
/// n = ceil(span / (1.15 width)) per segment once the width sets the spacing).
#[test]
fn lobe_widths_that_need_too_many_nodes_are_refused_with_the_bound() {
    for width in [1e-6, 1e-30, f32::MIN_POSITIVE] {
        let mut p = linen();
        p.threads[0].gamma_s = width;
        refused(p, "warp.gamma_s", "at most 65536");
        let mut p = linen();
        p.threads[1].gamma_v = width;
        refused(p, "weft.gamma_v", "quadrature nodes");
    }
    let mut p = linen();
    p.threads[0].gamma_s = 1e-6;
    let text = Fabric::new(p.clone()).unwrap_err().to_string();
    let least: f32 = text
        .rsplit("at least about ")
        .next()
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no least width in '{text}'"));
    p.threads[0].gamma_s = least * 1.01;
    let n = weft_bsdf::node_total(&p.threads[0], p.quadrature, None);
    assert!(
        n <= weft_bsdf::MAX_NODES,
        "{n} nodes at the least width {least}"
    );
    Fabric::new(p).expect("the least width the message names is accepted");
    // An explicit node count is bounded the same way.
    let mut p = linen();
    p.threads[0].offsets = vec![-25.0, 0.0, 25.0];
    p.tangent_samples = Some(32_768);
    Fabric::new(p.clone()).expect("2 x 32768 nodes are within the bound");
    p.tangent_samples = Some(32_769);
    refused(p, "tangent_samples", "at most 65536");
}
