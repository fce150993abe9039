//! Textured `eta` and `k` of Mitsuba's conductors and textured `specular_reflectance` of
//! its smooth plastic, through the loader: a texture that is constant gives the values of
//! the scalar property bit for bit, and a checkerboard gives, in each of its squares, the
//! values of the material built from that square's colour as a scalar (its own element:
//! an independent path).

use std::path::Path;

use glam::{Vec2, Vec3};
use weft_render::{Material, TextureContext};
use weft_scene::{LoadOptions, load_str};

fn material(bsdf: &str) -> Result<Material, String> {
    let text =
        format!("<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n{bsdf}\n</shape>\n</scene>");
    load_str(&text, "t.xml", Path::new("."), &LoadOptions::default())
        .map(|l| l.scene.materials[0].clone())
        .map_err(|e| e.to_string())
}

/// Two complex indices (gold-like and copper-like).
const ETA_A: &str = "0.2, 0.9, 1.1";
const K_A: &str = "3.9, 2.4, 2.1";
const ETA_B: &str = "0.27, 0.68, 1.3";
const K_B: &str = "3.6, 2.6, 2.3";

/// A checkerboard named `name` of `color0` and `color1`.
fn checker(name: &str, color0: &str, color1: &str) -> String {
    format!(
        "<texture type=\"checkerboard\" name=\"{name}\"><rgb name=\"color0\" value=\"{color0}\"/>\
         <rgb name=\"color1\" value=\"{color1}\"/></texture>"
    )
}

fn rgb(name: &str, value: &str) -> String {
    format!("<rgb name=\"{name}\" value=\"{value}\"/>")
}

/// Points in Mitsuba's uv and whether the checkerboard shows `color1` there (its
/// documented layout: `color0` where the fractional parts of u and v are on the same
/// side of 1/2), as weft's uv `(u, 1 - v)`.
fn points() -> [(Vec2, bool); 6] {
    [
        (0.25, 0.25, false),
        (0.75, 0.75, false),
        (0.1, 0.4, false),
        (0.75, 0.25, true),
        (0.3, 0.8, true),
        (0.9, 0.05, true),
    ]
    .map(|(u, v, second)| (Vec2::new(u, 1.0 - v), second))
}

/// What a material gives at one surface point, as bits: eval and pdf on fixed direction
/// pairs above the surface, and samples (direction, weight, pdf, delta) for fixed random
/// numbers.
fn values(m: &Material, uv: Vec2) -> Vec<Vec<u32>> {
    let ctx = TextureContext::at_uv(uv);
    let dirs = [
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.3, -0.2, 0.8).normalize(),
        Vec3::new(-0.4, 0.1, 0.6).normalize(),
        Vec3::new(0.9, 0.3, 0.1).normalize(),
    ];
    let mut out = Vec::new();
    for wo in dirs {
        for wi in dirs {
            let (f, pdf) = m.eval_pdf_local(&ctx, wi, wo);
            out.push(
                f.to_array()
                    .into_iter()
                    .chain([pdf])
                    .map(f32::to_bits)
                    .collect(),
            );
        }
        for (u_lobe, u) in [(0.02, (0.3, 0.6)), (0.5, (0.7, 0.2)), (0.97, (0.1, 0.9))] {
            let s = m.sample_local(&ctx, wo, u_lobe, Vec2::new(u.0, u.1));
            out.push(s.map_or(vec![], |s| {
                let mut v: Vec<f32> = s.wi.to_array().into();
                v.extend(s.weight.to_array());
                v.extend([s.pdf, f32::from(u8::from(s.specular))]);
                v.into_iter().map(f32::to_bits).collect()
            }));
        }
    }
    out
}

/// `textured` gives `expect_a`'s values where the checkerboard shows `color0` and
/// `expect_b`'s where it shows `color1`, bit for bit.
fn matches_per_square(textured: &str, expect_a: &str, expect_b: &str) {
    let (t, a, b) = (
        material(textured).unwrap(),
        material(expect_a).unwrap(),
        material(expect_b).unwrap(),
    );
    for (uv, second) in points() {
        let expect = if second { &b } else { &a };
        assert!(
            values(&t, uv) == values(expect, uv),
            "{textured} at weft uv {uv}: not the values of {}",
            if second { expect_b } else { expect_a }
        );
    }
}

fn conductor(kind: &str, extra: &str, eta: &str, k: &str) -> String {
    format!("<bsdf type=\"{kind}\">{extra}{eta}{k}</bsdf>")
}

/// The rough conductors (both distributions, anisotropic too) and the smooth one.
const CONDUCTORS: [(&str, &str); 4] = [
    ("conductor", ""),
    ("roughconductor", ""),
    (
        "roughconductor",
        "<string name=\"distribution\" value=\"ggx\"/><float name=\"alpha\" value=\"0.3\"/>",
    ),
    (
        "roughconductor",
        "<float name=\"alpha_u\" value=\"0.05\"/><float name=\"alpha_v\" value=\"0.4\"/>",
    ),
];

#[test]
fn a_constant_eta_and_k_texture_gives_the_scalars_values_bit_for_bit() {
    for (kind, extra) in CONDUCTORS {
        let scalar = conductor(kind, extra, &rgb("eta", ETA_A), &rgb("k", K_A));
        let textured = conductor(
            kind,
            extra,
            &checker("eta", ETA_A, ETA_A),
            &checker("k", K_A, K_A),
        );
        matches_per_square(&textured, &scalar, &scalar);
    }
}

#[test]
fn a_checkerboard_eta_and_k_gives_each_squares_scalar_conductor() {
    for (kind, extra) in CONDUCTORS {
        let a = conductor(kind, extra, &rgb("eta", ETA_A), &rgb("k", K_A));
        let b = conductor(kind, extra, &rgb("eta", ETA_B), &rgb("k", K_B));
        // Both textured, and each textured alone (the other a scalar).
        let both = conductor(
            kind,
            extra,
            &checker("eta", ETA_A, ETA_B),
            &checker("k", K_A, K_B),
        );
        matches_per_square(&both, &a, &b);
        let eta_only = conductor(kind, extra, &checker("eta", ETA_A, ETA_B), &rgb("k", K_A));
        let b_eta = conductor(kind, extra, &rgb("eta", ETA_B), &rgb("k", K_A));
        matches_per_square(&eta_only, &a, &b_eta);
        let k_only = conductor(kind, extra, &rgb("eta", ETA_A), &checker("k", K_A, K_B));
        let b_k = conductor(kind, extra, &rgb("eta", ETA_A), &rgb("k", K_B));
        matches_per_square(&k_only, &a, &b_k);
    }
}

/// Mitsuba's defaults: without `material` (or with `none`), a missing `eta` is 0 and a
/// missing `k` is 1.
#[test]
fn eta_and_k_take_mitsubas_defaults_one_without_the_other() {
    for (kind, extra) in CONDUCTORS {
        let eta_alone = conductor(kind, extra, &rgb("eta", ETA_A), "");
        let with_k1 = conductor(kind, extra, &rgb("eta", ETA_A), &rgb("k", "1"));
        matches_per_square(&eta_alone, &with_k1, &with_k1);
        let k_alone = conductor(
            kind,
            &format!("{extra}<string name=\"material\" value=\"none\"/>"),
            "",
            &rgb("k", K_A),
        );
        let with_eta0 = conductor(kind, extra, &rgb("eta", "0"), &rgb("k", K_A));
        matches_per_square(&k_alone, &with_eta0, &with_eta0);
    }
}

#[test]
fn eta_and_k_errors_name_the_property_and_the_line() {
    for (bsdf, what) in [
        (
            format!(
                "<bsdf type=\"roughconductor\"><string name=\"material\" value=\"Au\"/>{}</bsdf>",
                rgb("eta", ETA_A)
            ),
            "'eta'",
        ),
        (
            format!(
                "<bsdf type=\"conductor\"><string name=\"material\" value=\"Cu\"/>{}</bsdf>",
                checker("k", K_A, K_B)
            ),
            "'k'",
        ),
        (
            format!(
                "<bsdf type=\"conductor\">{}</bsdf>",
                rgb("eta", "0.2, -1, 1")
            ),
            "real index >= 0",
        ),
        (
            format!(
                "<bsdf type=\"roughconductor\">{}</bsdf>",
                checker("k", K_A, "1, 2, -3")
            ),
            "extinction coefficient >= 0",
        ),
    ] {
        let e = material(&bsdf).unwrap_err();
        assert!(e.contains(what) && e.contains("t.xml:3"), "{bsdf}: {e}");
    }
}

fn plastic(specular: &str, diffuse: &str) -> String {
    format!("<bsdf type=\"plastic\">{specular}{diffuse}</bsdf>")
}

#[test]
fn a_constant_specular_reflectance_texture_gives_the_plastics_values_bit_for_bit() {
    let diffuse = rgb("diffuse_reflectance", "0.3, 0.5, 0.7");
    for c in ["0.8, 0.6, 0.4", "1"] {
        let scalar = plastic(&rgb("specular_reflectance", c), &diffuse);
        let textured = plastic(&checker("specular_reflectance", c, c), &diffuse);
        matches_per_square(&textured, &scalar, &scalar);
    }
    // Mitsuba's default, absent, is 1.
    matches_per_square(
        &plastic("", &diffuse),
        &plastic(&rgb("specular_reflectance", "1"), &diffuse),
        &plastic(&rgb("specular_reflectance", "1"), &diffuse),
    );
}

/// A checkerboard `specular_reflectance` of colours `a` and `b` scales the coat's sample
/// weight by the colour of the square, while the lobes are chosen by the texture's mean,
/// as Mitsuba does. So its values are those of the plastic whose `specular_reflectance`
/// is the grey of that mean: eval (the base only) and pdf alike, and the coat's samples
/// with their weight times `a / grey` or `b / grey`.
#[test]
fn a_checkerboard_specular_reflectance_scales_the_coat_by_its_square() {
    let (a, b) = ([0.9f32, 0.5, 0.2], [0.2f32, 0.4, 1.0]);
    let grey = 0.5 * (a.iter().sum::<f32>() / 3.0 + b.iter().sum::<f32>() / 3.0);
    let list = |c: [f32; 3]| format!("{}, {}, {}", c[0], c[1], c[2]);
    let diffuse = rgb("diffuse_reflectance", "0.3, 0.5, 0.7");
    let t = material(&plastic(
        &checker("specular_reflectance", &list(a), &list(b)),
        &diffuse,
    ))
    .unwrap();
    let g = material(&plastic(
        &rgb("specular_reflectance", &grey.to_string()),
        &diffuse,
    ))
    .unwrap();
    let close = |x: f32, y: f32| (x - y).abs() <= 2e-6 * x.abs().max(y.abs());
    let mut coat_samples = 0;
    for (uv, second) in points() {
        let c = if second { b } else { a };
        let ctx = TextureContext::at_uv(uv);
        let wo = Vec3::new(0.3, -0.2, 0.8).normalize();
        for i in 0..64 {
            let wi = Vec3::new((i as f32 * 0.37).sin(), (i as f32 * 0.21).cos(), 0.5).normalize();
            let ((ft, pt), (fg, pg)) = (
                t.eval_pdf_local(&ctx, wi, wo),
                g.eval_pdf_local(&ctx, wi, wo),
            );
            assert_eq!(ft, fg, "eval at {uv}");
            assert!(close(pt, pg), "pdf {pt} vs {pg} at {uv}");
            let u_lobe = i as f32 / 64.0;
            let u = Vec2::new(0.3, 0.7);
            let (st, sg) = (
                t.sample_local(&ctx, wo, u_lobe, u).unwrap(),
                g.sample_local(&ctx, wo, u_lobe, u).unwrap(),
            );
            // The same lobe at the same numbers, but for rounding of the probability
            // of the coat (a choice within 1e-5 of it is skipped).
            if st.specular != sg.specular {
                let p_coat = if st.specular { st.pdf } else { sg.pdf };
                assert!((u_lobe - p_coat).abs() < 1e-5, "{st:?} vs {sg:?}");
                continue;
            }
            assert!(close(st.pdf, sg.pdf), "{st:?} vs {sg:?}");
            if st.specular {
                coat_samples += 1;
                assert_eq!(st.wi, sg.wi);
                for ch in 0..3 {
                    let expect = sg.weight[ch] * c[ch] / grey;
                    assert!(close(st.weight[ch], expect), "{st:?} vs {sg:?} at {uv}");
                }
            } else {
                assert_eq!(st.wi, sg.wi);
                for ch in 0..3 {
                    assert!(close(st.weight[ch], sg.weight[ch]), "{st:?} vs {sg:?}");
                }
            }
        }
    }
    assert!(coat_samples > 0, "no sample chose the coat");
}

#[test]
fn plastic_specular_reflectance_must_be_a_reflectance() {
    let e = material(&plastic(
        &checker("specular_reflectance", "0.5", "1.2, 0.5, 0.5"),
        "",
    ))
    .unwrap_err();
    assert!(
        e.contains("specular_reflectance") && e.contains("t.xml:3"),
        "{e}"
    );
}
