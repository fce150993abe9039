//! The white furnace for every material of the scene format on several parameter sets:
//! the directional albedo (energy) at incidence cosines 1, 0.7, 0.3 and 0.05, from both
//! sides where the material scatters on both, estimated by [`checks::furnace`] twice
//! (the mean sample weight, and `eval` integrated over uniform directions plus the delta
//! lobes) and never by a material's own `albedo`. Each estimate is at most 1 within 4
//! standard errors, the two agree within 5, and lossless materials (white diffuse, the
//! perfect mirror, smooth and thin dielectrics with white factors, a mask over one of
//! them) equal 1 within 4.
//!
//! `principled` is the exception, as in Mitsuba 3: its diffuse, sheen and specular lobes
//! are summed, not layered, so a bright base under its specular lobe reflects more than
//! it receives. Its sets where the albedo stays under 1 are bounded here; for one that
//! exceeds 1 the test asserts Mitsuba 3.9.1's own value, measured with the same
//! estimator (see [`principled_over_one_is_mitsubas`]).

use glam::{Vec2, Vec3};

use super::checks::{self, Furnace};
use super::*;
use crate::texture::{FloatTexture, RgbTexture};

/// Samples per estimate and direction.
const N: usize = 100_000;

/// Standard errors allowed on a bound or a value, and between the two estimates.
const K_BOUND: f64 = 4.0;
const K_AGREE: f64 = 5.0;

fn ctx() -> TextureContext {
    TextureContext::at_uv(Vec2::new(0.3, 0.7))
}

/// The directions the furnace looks from: incidence cosines 1, 0.7, 0.3, 0.05 at an
/// azimuth off the tangent (for the anisotropic sets), mirrored below the surface too
/// when `both_sides`.
fn directions(both_sides: bool) -> Vec<Vec3> {
    let phi = 0.6f32;
    let above: Vec<Vec3> = [1.0f32, 0.7, 0.3, 0.05]
        .into_iter()
        .map(|c| {
            let s = (1.0 - c * c).sqrt();
            Vec3::new(s * phi.cos(), s * phi.sin(), c)
        })
        .collect();
    let below = above.iter().map(|w| Vec3::new(w.x, w.y, -w.z));
    if both_sides {
        above.iter().copied().chain(below).collect()
    } else {
        above
    }
}

/// The index of the interface `m` is, whose refracted radiance the furnace scales back.
fn interface_eta(m: &Material) -> Option<f32> {
    match m {
        Material::Dielectric(d) => Some(d.eta),
        Material::RoughDielectric(d) => Some(d.eta),
        Material::Principled(p) if p.spec_trans.is_some() => Some(p.eta),
        _ => None,
    }
}

fn furnace(m: &Material, wo: Vec3) -> Furnace {
    checks::furnace(m.bxdf(&ctx()), wo, interface_eta(m), N)
}

/// The furnace bound of every set, from every direction of [`directions`].
fn bounded(sets: &[(&str, Material)], both_sides: bool) {
    for (name, m) in sets {
        for wo in directions(both_sides) {
            let f = furnace(m, wo);
            assert!(f.at_most_one(K_BOUND), "{name} from {wo}: {f:?}");
            assert!(f.consistent(K_AGREE), "{name} from {wo}: {f:?}");
        }
    }
}

/// Every set reflects or passes all the light, from every direction.
fn lossless(sets: &[(&str, Material)], both_sides: bool) {
    for (name, m) in sets {
        for wo in directions(both_sides) {
            let f = furnace(m, wo);
            assert!(f.equals([1.0; 3], K_BOUND), "{name} from {wo}: {f:?}");
        }
    }
}

fn rgb(r: f32, g: f32, b: f32) -> RgbTexture {
    RgbTexture::Constant(Rgb::new(r, g, b))
}

fn white() -> RgbTexture {
    RgbTexture::Constant(Rgb::ONE)
}

fn rough(kind: MicrofacetKind, au: f32, av: f32, visible: bool) -> Roughness {
    Roughness {
        kind,
        alpha_u: FloatTexture::Constant(au),
        alpha_v: FloatTexture::Constant(av),
        sample_visible: visible,
    }
}

fn conductor(fresnel: ConductorFresnel, roughness: Option<Roughness>) -> Material {
    Material::Conductor(ConductorMaterial {
        fresnel,
        specular_reflectance: white(),
        roughness,
    })
}

fn gold() -> ConductorFresnel {
    ConductorFresnel::complex(Rgb::new(0.2, 0.9, 1.1), Rgb::new(3.9, 2.4, 2.1))
}

/// Mitsuba's `none`: eta 0, k 1, reflectance 1 at every angle.
fn perfect() -> ConductorFresnel {
    ConductorFresnel::complex(Rgb::ZERO, Rgb::ONE)
}

#[test]
fn diffuse() {
    lossless(&[("white", Material::diffuse(Rgb::ONE))], true);
    bounded(
        &[("coloured", Material::diffuse(Rgb::new(0.2, 0.5, 0.8)))],
        true,
    );
}

#[test]
fn conductors() {
    lossless(&[("mirror", conductor(perfect(), None))], true);
    use MicrofacetKind::{Beckmann, Ggx};
    bounded(
        &[
            ("smooth gold", conductor(gold(), None)),
            (
                "beckmann 0.1",
                conductor(gold(), Some(rough(Beckmann, 0.1, 0.1, true))),
            ),
            (
                "beckmann 0.4 D cos",
                conductor(gold(), Some(rough(Beckmann, 0.4, 0.4, false))),
            ),
            (
                "ggx 0.3",
                conductor(gold(), Some(rough(Ggx, 0.3, 0.3, true))),
            ),
            (
                "ggx 0.1 x 0.5",
                conductor(gold(), Some(rough(Ggx, 0.1, 0.5, true))),
            ),
            (
                "white ggx 0.8",
                conductor(perfect(), Some(rough(Ggx, 0.8, 0.8, true))),
            ),
            (
                "white beckmann 0.6 D cos",
                conductor(perfect(), Some(rough(Beckmann, 0.6, 0.6, false))),
            ),
        ],
        true,
    );
}

fn dielectric(eta: f32, r: RgbTexture, t: RgbTexture) -> Material {
    Material::Dielectric(DielectricMaterial {
        eta,
        specular_reflectance: r,
        specular_transmittance: t,
    })
}

#[test]
fn smooth_dielectrics_are_lossless_from_both_sides() {
    lossless(
        &[
            ("glass 1.5", dielectric(1.5, white(), white())),
            ("water 1.33", dielectric(1.33, white(), white())),
            ("diamond 2.4", dielectric(2.4, white(), white())),
            ("inverted 1 / 1.5", dielectric(1.0 / 1.5, white(), white())),
        ],
        true,
    );
    bounded(
        &[(
            "tinted 1.5",
            dielectric(1.5, rgb(0.9, 0.5, 0.1), rgb(0.2, 0.4, 0.8)),
        )],
        true,
    );
}

fn thin(eta: f32, r: RgbTexture, t: RgbTexture) -> Material {
    Material::ThinDielectric(ThinDielectricMaterial {
        eta,
        specular_reflectance: r,
        specular_transmittance: t,
    })
}

#[test]
fn thin_dielectrics_are_lossless_from_both_sides() {
    lossless(
        &[
            ("pane 1.5", thin(1.5, white(), white())),
            ("pane 1.33", thin(1.33, white(), white())),
            ("pane 2.4", thin(2.4, white(), white())),
        ],
        true,
    );
    bounded(
        &[(
            "tinted pane",
            thin(1.5, rgb(0.9, 0.5, 0.1), rgb(0.2, 0.4, 0.8)),
        )],
        true,
    );
}

fn rough_glass(eta: f32, r: Roughness) -> Material {
    Material::RoughDielectric(RoughDielectricMaterial {
        eta,
        roughness: r,
        specular_reflectance: white(),
        specular_transmittance: white(),
    })
}

/// Single scattering loses the light that would bounce between microfacets: at most 1,
/// from both sides (inside, the radiance gain eta^2 is the compression, not energy).
#[test]
fn rough_dielectrics() {
    use MicrofacetKind::{Beckmann, Ggx};
    bounded(
        &[
            (
                "beckmann 0.3 1.5",
                rough_glass(1.5, rough(Beckmann, 0.3, 0.3, true)),
            ),
            ("ggx 0.4 1.5", rough_glass(1.5, rough(Ggx, 0.4, 0.4, true))),
            (
                "ggx 0.5 D cos 1.33",
                rough_glass(1.33, rough(Ggx, 0.5, 0.5, false)),
            ),
            (
                "beckmann 0.2 0.7",
                rough_glass(0.7, rough(Beckmann, 0.2, 0.2, true)),
            ),
            (
                "ggx 0.15 x 0.6 1.5",
                rough_glass(1.5, rough(Ggx, 0.15, 0.6, true)),
            ),
        ],
        true,
    );
}

#[test]
fn plastics() {
    let smooth = |albedo, specular, eta, nonlinear| {
        Material::Plastic(PlasticMaterial::new(albedo, specular, eta, nonlinear))
    };
    let coat = |eta, kind, alpha, visible, d, s, nonlinear| {
        Material::RoughPlastic(RoughPlasticMaterial::new(
            eta, kind, alpha, visible, d, s, nonlinear,
        ))
    };
    use MicrofacetKind::{Beckmann, Ggx};
    bounded(
        &[
            ("white", smooth(white(), white(), 1.5, false)),
            (
                "coloured nonlinear",
                smooth(rgb(0.9, 0.2, 0.1), white(), 1.49, true),
            ),
            (
                "dense coat, half specular",
                smooth(rgb(0.5, 0.5, 0.5), rgb(0.5, 0.7, 0.9), 2.0, false),
            ),
            (
                "rough white beckmann 0.1",
                coat(1.49, Beckmann, 0.1, true, white(), white(), false),
            ),
            (
                "rough ggx 0.3",
                coat(1.5, Ggx, 0.3, true, rgb(0.1, 0.4, 0.8), white(), false),
            ),
            (
                "rough ggx 0.6 D cos",
                coat(
                    1.7,
                    Ggx,
                    0.6,
                    false,
                    rgb(0.8, 0.8, 0.8),
                    rgb(0.5, 0.7, 0.9),
                    true,
                ),
            ),
            (
                "rough eta below 1",
                coat(1.0 / 1.33, Beckmann, 0.3, true, white(), white(), false),
            ),
        ],
        true,
    );
}

#[test]
fn blends_two_sided_masks_and_maps() {
    let diffuse = Material::diffuse(Rgb::new(0.8, 0.5, 0.3));
    let gold_ggx = conductor(gold(), Some(rough(MicrofacetKind::Ggx, 0.3, 0.3, true)));
    let blend = |w, a: &Material, b: &Material| {
        Material::Blend(BlendMaterial {
            weight: FloatTexture::Constant(w),
            first: Box::new(a.clone()),
            second: Box::new(b.clone()),
        })
    };
    let mask = |opacity, m: &Material| {
        Material::Mask(MaskMaterial {
            opacity: FloatTexture::Constant(opacity),
            nested: Box::new(m.clone()),
        })
    };
    let normal_map = |n: Vec3, m: &Material| {
        Material::Perturbed(PerturbedMaterial {
            perturbation: Perturbation::Normal(RgbTexture::Constant((n.normalize() + 1.0) * 0.5)),
            nested: Box::new(m.clone()),
            flip_invalid_normals: true,
            use_shadowing_function: true,
        })
    };
    let white_diffuse = Material::diffuse(Rgb::ONE);
    let mirror = conductor(perfect(), None);
    // Lossless: a blend of two lossless materials, a mask over one (its hole passes
    // everything).
    lossless(
        &[
            (
                "white diffuse / mirror",
                blend(0.4, &white_diffuse, &mirror),
            ),
            ("mask 0.3 over white diffuse", mask(0.3, &white_diffuse)),
            (
                "mask 0.6 over a pane",
                mask(0.6, &thin(1.5, white(), white())),
            ),
        ],
        true,
    );
    bounded(
        &[
            ("blend 0.3 diffuse / gold", blend(0.3, &diffuse, &gold_ggx)),
            (
                "two-sided diffuse / gold",
                Material::TwoSided(TwoSidedMaterial {
                    front: Box::new(diffuse.clone()),
                    back: Box::new(gold_ggx.clone()),
                }),
            ),
            ("mask 0.5 over gold", mask(0.5, &gold_ggx)),
            // The terminator term and the fold can only take light away.
            (
                "normal map over white diffuse",
                normal_map(Vec3::new(0.3, -0.2, 0.9), &white_diffuse),
            ),
            (
                "normal map over gold",
                normal_map(Vec3::new(-0.25, 0.1, 0.95), &gold_ggx),
            ),
        ],
        true,
    );
}

fn principled(set: impl FnOnce(&mut PrincipledMaterial)) -> Material {
    let mut m = PrincipledMaterial::new();
    set(&mut m);
    Material::Principled(m)
}

fn thin_principled(set: impl FnOnce(&mut PrincipledThinMaterial)) -> Material {
    let mut m = PrincipledThinMaterial::new();
    set(&mut m);
    Material::PrincipledThin(m)
}

fn c(x: f32) -> FloatTexture {
    FloatTexture::Constant(x)
}

/// (a) The principled sets whose albedo stays under 1 (Mitsuba 3.9.1's too, by the same
/// estimator: 0.54 to 0.61 for the default, at most 0.87 for the metal): a grey base (the
/// default), metals, glass seen from outside, and thin sheets.
#[test]
fn principled_sets_under_one_are_bounded() {
    let colour = rgb(0.9, 0.6, 0.3);
    bounded(
        &[
            ("default", principled(|_| {})),
            (
                "metallic",
                principled(|m| {
                    m.base_color = colour.clone();
                    m.metallic = c(1.0);
                    m.roughness = c(0.4);
                }),
            ),
            (
                "anisotropic metal",
                principled(|m| {
                    m.base_color = colour.clone();
                    m.metallic = c(1.0);
                    m.anisotropic = Some(c(0.8));
                    m.roughness = c(0.5);
                }),
            ),
            (
                "half metal, tinted",
                principled(|m| {
                    m.base_color = rgb(0.2, 0.5, 0.8);
                    m.metallic = c(0.5);
                    m.spec_tint = c(0.7);
                    m.roughness = c(0.6);
                }),
            ),
            (
                "glass",
                principled(|m| {
                    m.spec_trans = Some(c(1.0));
                    m.eta = 1.5;
                    m.roughness = c(0.6);
                    m.base_color = white();
                }),
            ),
            ("thin default", thin_principled(|_| {})),
            (
                "thin rough glass sheet",
                thin_principled(|m| {
                    m.base_color = white();
                    m.spec_trans = Some(c(1.0));
                    m.roughness = c(0.5);
                }),
            ),
            (
                "thin diffuse transmission",
                thin_principled(|m| {
                    m.base_color = colour.clone();
                    m.diff_trans = Some(c(1.2));
                }),
            ),
        ],
        false,
    );
}

/// (b) Where principled's albedo exceeds 1, it is Mitsuba's. The lobes are summed: a white
/// base's Burley diffuse (which alone nearly conserves energy) gets the specular lobe's
/// reflection (at least r0 = 0.04) added on top, and sheen and clearcoat add more; the
/// excess grows towards grazing angles, where the Schlick terms grow.
///
/// Mitsuba's values are the same estimator (the mean of 4,000,000 sample weights, first
/// channel; the channels are equal for a white base), measured with Mitsuba 3.9.1
/// `scalar_rgb` by `scripts/compare-bsdf-mitsuba.py --albedo '<bsdf ...>' --wo X,Y,Z
/// --samples 4000000` (the elements below, written as XML).
#[test]
fn principled_over_one_is_mitsubas() {
    let grazing = Vec3::new(0.953_939_2, 0.0, 0.3);
    let white_smooth = principled(|m| {
        m.base_color = white();
        m.roughness = c(0.0);
    });
    let cases = [
        // <bsdf type="principled"><rgb name="base_color" value="1"/>
        //   <float name="roughness" value="0"/></bsdf>, wo 0,0,1. By hand
        // 1 - 1/42 + 0.04 = 1.0162 (see principled_tests::white_furnace).
        (
            "white, roughness 0",
            white_smooth.clone(),
            Vec3::Z,
            MITSUBA_A_NORMAL,
        ),
        // The same from cos 0.3.
        (
            "white, roughness 0, grazing",
            white_smooth,
            grazing,
            MITSUBA_A_GRAZING,
        ),
        // <bsdf type="principled"><rgb name="base_color" value="1"/>
        //   <float name="sheen" value="1"/><float name="roughness" value="0.5"/></bsdf>
        (
            "white, sheen 1, grazing",
            principled(|m| {
                m.base_color = white();
                m.sheen = c(1.0);
                m.roughness = c(0.5);
            }),
            grazing,
            MITSUBA_D_GRAZING,
        ),
        // <bsdf type="principled"><rgb name="base_color" value="1"/>
        //   <float name="clearcoat" value="1"/><float name="roughness" value="0.5"/></bsdf>
        (
            "white, clearcoat 1",
            principled(|m| {
                m.base_color = white();
                m.clearcoat = c(1.0);
                m.roughness = c(0.5);
            }),
            Vec3::Z,
            MITSUBA_F_NORMAL,
        ),
    ];
    for (name, m, wo, (mitsuba, mitsuba_se)) in cases {
        let f = checks::furnace(m.bxdf(&ctx()), wo, None, 4 * N);
        // Roughness 0 is alpha 0.001: a specular spike of 3e-6 sr that uniform directions
        // never hit, so only the sampled estimate sees it there.
        let estimates = if name.contains("roughness 0") {
            vec![f.sampled[0]]
        } else {
            assert!(f.consistent(K_AGREE), "{name}: {f:?}");
            vec![f.sampled[0], f.integrated[0]]
        };
        for (a, se) in estimates {
            println!("{name}: weft {a:.6} +- {se:.6}, Mitsuba {mitsuba} +- {mitsuba_se}");
            let tol = K_BOUND * (se * se + mitsuba_se * mitsuba_se).sqrt();
            assert!(
                (a - mitsuba).abs() <= tol,
                "{name}: weft {a} +- {se}, Mitsuba {mitsuba} +- {mitsuba_se}"
            );
            assert!(a > 1.0 + K_BOUND * se, "{name}: {a} +- {se} is not over 1");
        }
    }
}

/// The furnace can fail: a diffuse "reflectance" of 1.05 is over 1 by both estimates, a
/// grey one is not lossless, and a glass whose refracted light were not scaled back would
/// not be lossless either.
#[test]
fn the_furnace_sees_a_gain_and_a_loss() {
    let wo = Vec3::new(0.3, 0.2, 0.9).normalize();
    let f = furnace(&Material::diffuse(Rgb::splat(1.05)), wo);
    assert!(!f.at_most_one(K_BOUND), "{f:?}");
    let f = furnace(&Material::diffuse(Rgb::splat(0.99)), wo);
    assert!(
        f.at_most_one(K_BOUND) && !f.equals([1.0; 3], K_BOUND),
        "{f:?}"
    );
    let glass = dielectric(1.5, white(), white());
    let f = checks::furnace(glass.bxdf(&ctx()), wo, None, N);
    assert!(!f.equals([1.0; 3], K_BOUND), "{f:?}");
}

/// Mitsuba 3.9.1's albedo (mean, standard error) of the white principled of roughness 0
/// from the normal: `--wo 0,0,1`.
const MITSUBA_A_NORMAL: (f64, f64) = (1.015720, 0.000468);
/// The same from cos 0.3: `--wo 0.9539392,0,0.3`.
const MITSUBA_A_GRAZING: (f64, f64) = (1.101585, 0.000345);
/// White, sheen 1, roughness 0.5, from cos 0.3: `--wo 0.9539392,0,0.3`.
const MITSUBA_D_GRAZING: (f64, f64) = (1.157288, 0.000307);
/// White, clearcoat 1, roughness 0.5, from the normal: `--wo 0,0,1`.
const MITSUBA_F_NORMAL: (f64, f64) = (1.068643, 0.000217);
