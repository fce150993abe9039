//! The principled model's tests: every property check on opaque and transmitting
//! parameter sets, hand values, and the furnace.

use super::*;
use crate::material::{MaterialBxdf, checks};

fn c(x: f32) -> FloatTexture {
    FloatTexture::Constant(x)
}

/// A principled material from Mitsuba's defaults with `set` applied.
fn principled(set: impl FnOnce(&mut PrincipledMaterial)) -> PrincipledMaterial {
    let mut m = PrincipledMaterial::new();
    set(&mut m);
    m
}

fn at_hit(m: &PrincipledMaterial) -> PrincipledBxdf {
    m.bxdf(&TextureContext::at_uv(Vec2::ZERO))
}

/// The opaque parameter sets: diffuse, metal, tinted, clearcoat, sheen, anisotropic,
/// flat, everything at once.
fn opaque_sets() -> Vec<(&'static str, PrincipledMaterial)> {
    let colour = RgbTexture::Constant(Rgb::new(0.9, 0.6, 0.3));
    vec![
        ("diffuse", principled(|m| m.base_color = colour.clone())),
        (
            "metallic",
            principled(|m| {
                m.base_color = colour.clone();
                m.metallic = c(1.0);
                m.roughness = c(0.4);
            }),
        ),
        (
            "half metal, tinted",
            principled(|m| {
                m.base_color = colour.clone();
                m.metallic = c(0.5);
                m.spec_tint = c(0.7);
                m.roughness = c(0.6);
            }),
        ),
        (
            "clearcoat",
            principled(|m| {
                m.clearcoat = c(1.0);
                m.clearcoat_gloss = c(0.3);
                m.roughness = c(0.7);
            }),
        ),
        (
            "sheen",
            principled(|m| {
                m.base_color = colour.clone();
                m.sheen = c(1.0);
                m.sheen_tint = c(0.5);
            }),
        ),
        (
            "anisotropic",
            principled(|m| {
                m.anisotropic = Some(c(0.8));
                m.roughness = c(0.5);
                m.metallic = c(0.3);
            }),
        ),
        (
            "flat",
            principled(|m| {
                m.flatness = c(0.7);
                m.roughness = c(0.9);
            }),
        ),
    ]
}

/// The transmitting sets: glass, and glass mixed with the other lobes.
fn transmitting_sets() -> Vec<(&'static str, PrincipledMaterial)> {
    vec![
        (
            "glass",
            principled(|m| {
                m.spec_trans = Some(c(1.0));
                m.eta = 1.5;
                m.roughness = c(0.6);
                m.base_color = RgbTexture::Constant(Rgb::ONE);
            }),
        ),
        (
            "half glass, clearcoat, metal",
            principled(|m| {
                m.spec_trans = Some(c(0.5));
                m.eta = eta_from_specular(0.5, true);
                m.metallic = c(0.2);
                m.clearcoat = c(0.5);
                m.anisotropic = Some(c(0.5));
                m.roughness = c(0.7);
            }),
        ),
    ]
}

/// Runs the chi-square test from each of [`checks::outgoing`] listed in `chi2_from` (as
/// tests `seed..` of a family of `test_count`, every failure collected), the consistency
/// checks from all four, and returns the albedo (mean, standard error) from each.
pub(crate) fn check(
    b: MaterialBxdf,
    chi2_from: &[usize],
    test_count: u32,
    seed: u64,
    failures: &mut Vec<String>,
) -> Vec<(f64, f64)> {
    checks::outgoing()
        .into_iter()
        .enumerate()
        .map(|(j, wo)| {
            if chi2_from.contains(&j) {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    checks::chi2(b, wo, test_count, seed + j as u64)
                }));
                if r.is_err() {
                    failures.push(format!("chi-square from {wo} of {b:?}"));
                }
            }
            checks::consistency(b, wo);
            checks::albedo(b, wo, 50_000)
        })
        .collect()
}

/// Opaque set `k` passes every check (the model is reciprocal), and is two-sided. The
/// albedo is not bounded by 1 where the diffuse lobe is on: Burley's diffuse and the
/// specular lobe are added without sharing energy (see `white_furnace`), so the bound is
/// asserted for the metal only. One test per set, so that they run in parallel.
fn opaque_set_passes_every_check(k: usize) {
    let sets = opaque_sets();
    let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
    let mut failures = Vec::new();
    let (name, m) = &sets[k];
    let b = at_hit(m);
    assert!(!b.flags().transmission, "{name}");
    let albedo = check(b.into(), &[0, 1, 2, 3], n, 4 * k as u64, &mut failures);
    checks::reciprocity(b.into());
    if *name == "metallic" {
        for (a, se) in albedo {
            assert!(a <= 1.0 + 4.0 * se, "{name}: albedo {a} +- {se}");
        }
    }
    // Two-sided: the mirrored pair has the same value.
    let (wi, wo) = (Vec3::new(0.3, 0.2, 0.9), Vec3::new(-0.5, 0.1, 0.4));
    let flip = Vec3::new(1.0, 1.0, -1.0);
    assert_eq!(b.eval(wi, wo), b.eval(wi * flip, wo * flip), "{name}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn opaque_diffuse() {
    opaque_set_passes_every_check(0);
}

#[test]
fn opaque_metallic() {
    opaque_set_passes_every_check(1);
}

#[test]
fn opaque_half_metal_tinted() {
    opaque_set_passes_every_check(2);
}

#[test]
fn opaque_clearcoat() {
    opaque_set_passes_every_check(3);
}

#[test]
fn opaque_sheen() {
    opaque_set_passes_every_check(4);
}

#[test]
fn opaque_anisotropic() {
    opaque_set_passes_every_check(5);
}

#[test]
fn opaque_flat() {
    opaque_set_passes_every_check(6);
}

/// The transmitting sets: chi-square from the normal and from below (the other
/// directions' transmission lobes end inside cells, where the harness's quadrature
/// misses part of them, as for `roughdielectric`), consistency from everywhere, and the
/// furnace bound from outside (from inside, radiance gains `eta^2`).
#[test]
fn transmitting_principled_passes_the_checks() {
    let sets = transmitting_sets();
    let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
    let mut failures = Vec::new();
    for (k, (name, m)) in sets.iter().enumerate() {
        let b: MaterialBxdf = at_hit(m).into();
        assert!(b.flags().transmission, "{name}");
        // Chi-square from the normal and from below only, as for `roughdielectric`:
        // from the oblique direction the transmission lobe ends at a curve through
        // cells (where wo + eta wi crosses the horizon) and a few samples land in
        // slivers beyond every quadrature node; from the grazing one Gauss-Legendre
        // misses 0.25% of the integral where reflection and transmission meet at the
        // horizon. Limits of the harness's quadrature; the other checks run from all.
        let albedo = check(b, &[0, 3], n, 4 * k as u64, &mut failures);
        for (wo, (a, se)) in checks::outgoing().into_iter().zip(albedo) {
            if wo.z > 0.0 && *name == "glass" {
                assert!(a <= 1.0 + 4.0 * se, "{name}: albedo {a} +- {se} from {wo}");
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The white furnace, by hand: a white principled of roughness 0 (no retro-reflection,
/// alpha at its floor 0.001) seen from the normal reflects Burley's diffuse, whose albedo
/// there is `1 - 2 (1/2) B(2, 6) = 1 - 1/42` (the integral of `(1 - c)^5 c`), plus the
/// near-mirror specular lobe's `r0 = 0.04`: 1.0162. The model is over 1 by design (the
/// lobes are summed, not layered), as in Mitsuba.
#[test]
fn white_furnace() {
    let m = principled(|m| {
        m.base_color = RgbTexture::Constant(Rgb::ONE);
        m.roughness = c(0.0);
    });
    let (a, se) = checks::albedo(at_hit(&m).into(), Vec3::Z, 200_000);
    let expect = 1.0 - 1.0 / 42.0 + 0.04;
    assert!(
        (a - expect).abs() <= 4.0 * se + 1e-3,
        "albedo {a} +- {se}, expected {expect}"
    );
}

/// Hand values: Mitsuba's default specular 0.5 is an index of 1.5 (r0 = 0.04); a diffuse
/// principled of roughness 0 seen and lit from the normal is `base (1 - 0) / pi` plus
/// the specular peak `F D G / 4` at `h = n`.
#[test]
fn hand_values() {
    assert!((eta_from_specular(0.5, false) - 1.5).abs() < 1e-6);
    assert_eq!(eta_given(1.0, true), 1.001);
    assert_eq!(eta_given(1.0, false), 1.0);
    let m = principled(|m| {
        m.base_color = RgbTexture::Constant(Rgb::new(0.2, 0.4, 0.8));
        m.roughness = c(0.5);
    });
    let b = at_hit(&m);
    let v = b.eval(Vec3::Z, Vec3::Z);
    // alpha 0.25: D(n) = 1 / (pi alpha^2); G = 1; F = 0.04; value (F D G / 4) + diffuse.
    // Diffuse at normal incidence: f_d = 1, retro Rr = 2 r = 1 times (0 + 0 + 0) = 0.
    let spec = 0.04 / (std::f32::consts::PI * 0.0625) / 4.0;
    let expect = Rgb::new(0.2, 0.4, 0.8) / std::f32::consts::PI + Rgb::splat(spec);
    assert!((v - expect).abs().max_element() < 1e-5, "{v} vs {expect}");
}
