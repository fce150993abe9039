//! The thin principled model's tests: every property check on several parameter sets,
//! its symmetry between the sides, and hand values.

use super::*;
use crate::material::checks;

fn c(x: f32) -> FloatTexture {
    FloatTexture::Constant(x)
}

fn thin(set: impl FnOnce(&mut PrincipledThinMaterial)) -> PrincipledThinMaterial {
    let mut m = PrincipledThinMaterial::new();
    set(&mut m);
    m
}

fn at_hit(m: &PrincipledThinMaterial) -> PrincipledThinBxdf {
    m.bxdf(&TextureContext::at_uv(Vec2::ZERO))
}

/// Parameter sets: (name, material, reciprocal).
fn sets() -> Vec<(&'static str, PrincipledThinMaterial, bool)> {
    let colour = RgbTexture::Constant(Rgb::new(0.9, 0.6, 0.3));
    vec![
        ("diffuse", thin(|m| m.base_color = colour.clone()), true),
        (
            "diffuse transmission",
            thin(|m| {
                m.base_color = colour.clone();
                m.diff_trans = Some(c(1.2));
                m.sheen = c(0.8);
                m.sheen_tint = c(0.4);
            }),
            true,
        ),
        (
            "specular, tinted",
            thin(|m| {
                m.base_color = colour.clone();
                m.spec_trans = Some(c(0.7));
                m.spec_tint = c(0.5);
                m.roughness = c(0.6);
            }),
            false,
        ),
        (
            "rough glass sheet",
            thin(|m| {
                m.base_color = RgbTexture::Constant(Rgb::ONE);
                m.spec_trans = Some(c(1.0));
                m.roughness = c(0.5);
            }),
            false,
        ),
        (
            "lambertian transmission",
            thin(|m| {
                m.base_color = colour.clone();
                m.diff_trans = Some(c(2.0));
            }),
            true,
        ),
        (
            "everything, anisotropic",
            thin(|m| {
                m.spec_trans = Some(c(0.4));
                m.diff_trans = Some(c(0.6));
                m.anisotropic = Some(c(0.6));
                m.flatness = c(0.5);
                m.roughness = c(0.7);
                m.eta = c(1.33);
            }),
            false,
        ),
    ]
}

/// Every property check; reciprocity where the model is reciprocal (its specular
/// transmission is not: the half vector mirrors only the light's side). The albedo is
/// at most 1 where the diffuse reflection is off (Burley's diffuse plus the specular
/// lobe exceed 1, as in `principled`).
fn thin_sets_pass_every_check(range: std::ops::Range<usize>) {
    let sets = sets();
    let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
    let mut failures = Vec::new();
    for (k, (name, m, reciprocal)) in sets.iter().enumerate().filter(|(k, _)| range.contains(k)) {
        let b = at_hit(m);
        // The tinted sheet's transmission lobe, seen from below, ends inside a cell
        // whose quadrature nodes all miss it (one sample in 300 000 lands there, an
        // immediate failure of the harness): its chi-square runs from above only.
        let from: &[usize] = if *name == "specular, tinted" {
            &[0, 1, 2]
        } else {
            &[0, 1, 2, 3]
        };
        let albedo = crate::material::principled::tests::check(
            b.into(),
            from,
            n,
            4 * k as u64,
            &mut failures,
        );
        if *reciprocal {
            checks::reciprocity(b.into());
        }
        for (a, se) in albedo {
            match *name {
                "rough glass sheet" => assert!(a <= 1.0 + 4.0 * se, "{name}: albedo {a}"),
                // Every sample's weight is base / pi |cos| over cos / pi: exactly 0.9.
                "lambertian transmission" => assert!((a - 0.9).abs() < 1e-5, "{name}: {a}"),
                _ => {}
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn thin_diffuse_sets_pass_every_check() {
    thin_sets_pass_every_check(0..2);
}

#[test]
fn thin_specular_sets_pass_every_check() {
    thin_sets_pass_every_check(2..4);
}

#[test]
fn thin_transmitting_sets_pass_every_check() {
    thin_sets_pass_every_check(4..6);
}

/// The sheet looks the same from both sides: the pair reflected through the surface
/// (both directions negated) has the same value and density.
#[test]
fn thin_is_the_same_from_both_sides() {
    for (name, m, _) in sets() {
        let b = at_hit(&m);
        let mut rng = weft_stats::Pcg32::new(3);
        for _ in 0..500 {
            let a = weft_core::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            let o = weft_core::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            assert_eq!(b.eval(a, o), b.eval(-a, -o), "{name}");
            assert_eq!(b.pdf(a, o, &()), b.pdf(-a, -o, &()), "{name}");
        }
    }
}

/// Hand values: pure Lambertian transmission (diff_trans 2, the top of its range) is
/// `base / pi |cos|` through the sheet and nothing back.
#[test]
fn hand_values() {
    let m = thin(|m| {
        m.base_color = RgbTexture::Constant(Rgb::new(0.2, 0.4, 0.8));
        m.diff_trans = Some(c(2.0));
    });
    let b = at_hit(&m);
    let (wi, wo) = (Vec3::new(0.6, 0.0, -0.8), Vec3::new(0.0, 0.6, 0.8));
    let expect = Rgb::new(0.2, 0.4, 0.8) * (0.8 / std::f32::consts::PI);
    assert!((b.eval(wi, wo) - expect).abs().max_element() < 1e-6);
    assert_eq!(b.eval(-wi, wo), Rgb::ZERO);
    assert!((b.pdf(wi, wo, &()) - 0.8 / std::f32::consts::PI).abs() < 1e-6);
}
