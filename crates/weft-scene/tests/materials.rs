//! What the loader builds for Mitsuba 3's rough and thin materials: parameter names,
//! defaults and the errors of the microfacet properties, each against Mitsuba's
//! documentation.

use std::path::Path;

use glam::{Vec2, Vec3};
use weft_render::{
    ConductorFresnel, ConductorMaterial, FloatTexture, Material, MicrofacetKind, Rgb,
    RoughDielectricMaterial, Texture, TextureContext, ThinDielectricMaterial,
};
use weft_scene::{LoadOptions, load_str};

fn material(bsdf: &str) -> Result<Material, String> {
    let text =
        format!("<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n{bsdf}\n</shape>\n</scene>");
    load_str(&text, "t.xml", Path::new("."), &LoadOptions::default())
        .map(|l| l.scene.materials[0].clone())
        .map_err(|e| e.to_string())
}

/// The model of a one-sided Mitsuba plugin, which the loader puts on the front face of a
/// `twosided` with a black back.
fn front(m: &Material) -> &Material {
    match m {
        Material::TwoSided(t) if matches!(*t.back, Material::Black) => &t.front,
        m => m,
    }
}

/// The model `bsdf` describes, without the black back of a one-sided plugin.
fn plain(bsdf: &str) -> Material {
    front(&material(bsdf).unwrap()).clone()
}

fn constant(t: &FloatTexture) -> f32 {
    t.eval(&TextureContext::at_uv(Vec2::ZERO))
}

#[test]
fn roughconductor_defaults_are_mitsubas() {
    // Mitsuba: Beckmann, alpha 0.1, visible normals, material `none` (eta 0, k 1).
    let Material::Conductor(ConductorMaterial {
        fresnel, roughness, ..
    }) = plain("<bsdf type=\"roughconductor\"/>")
    else {
        panic!()
    };
    let r = roughness.unwrap();
    assert_eq!(r.kind, MicrofacetKind::Beckmann);
    assert!(r.sample_visible);
    assert_eq!((constant(&r.alpha_u), constant(&r.alpha_v)), (0.1, 0.1));
    match fresnel {
        ConductorFresnel::Complex { eta, k } => {
            let at = TextureContext::at_uv(Vec2::ZERO);
            assert_eq!((eta.eval(&at), k.eval(&at)), (Rgb::ZERO, Rgb::ONE));
        }
        f => panic!("{f:?}"),
    }
}

#[test]
fn roughconductor_reads_anisotropy_and_a_named_conductor() {
    let Material::Conductor(ConductorMaterial {
        fresnel, roughness, ..
    }) = plain(
        "<bsdf type=\"roughconductor\"><string name=\"material\" value=\"a-C\"/>\
         <string name=\"distribution\" value=\"ggx\"/><float name=\"alpha_u\" value=\"0.05\"/>\
         <float name=\"alpha_v\" value=\"0.3\"/><boolean name=\"sample_visible\" value=\"false\"/></bsdf>",
    )
    else {
        panic!()
    };
    let r = roughness.unwrap();
    assert_eq!(r.kind, MicrofacetKind::Ggx);
    assert!(!r.sample_visible);
    assert_eq!((constant(&r.alpha_u), constant(&r.alpha_v)), (0.05, 0.3));
    assert!(matches!(fresnel, ConductorFresnel::Complex { .. }));
}

#[test]
fn microfacet_property_errors_name_the_property() {
    for (bsdf, what) in [
        (
            "<bsdf type=\"roughconductor\"><float name=\"alpha\" value=\"0.1\"/><float name=\"alpha_u\" value=\"0.2\"/><float name=\"alpha_v\" value=\"0.2\"/></bsdf>",
            "alpha",
        ),
        (
            "<bsdf type=\"roughconductor\"><float name=\"alpha_u\" value=\"0.2\"/></bsdf>",
            "alpha_u",
        ),
        (
            "<bsdf type=\"roughdielectric\"><string name=\"distribution\" value=\"phong\"/></bsdf>",
            "distribution",
        ),
        (
            "<bsdf type=\"roughdielectric\"><float name=\"alpha\" value=\"-1\"/></bsdf>",
            "alpha",
        ),
        (
            "<bsdf type=\"thindielectric\"><rgb name=\"specular_transmittance\" value=\"2\"/></bsdf>",
            "specular_transmittance",
        ),
    ] {
        let err = material(bsdf).expect_err(bsdf);
        assert!(
            err.contains("t.xml:3") && err.contains(what),
            "{bsdf}: {err}"
        );
    }
}

#[test]
fn dielectrics_take_the_relative_index() {
    // eta = int_ior / ext_ior, water 1.333 in Mitsuba's table.
    let Material::RoughDielectric(RoughDielectricMaterial { eta, .. }) =
        material("<bsdf type=\"roughdielectric\"><string name=\"int_ior\" value=\"water\"/><float name=\"ext_ior\" value=\"1.0\"/></bsdf>")
            .unwrap()
    else {
        panic!()
    };
    assert!((eta - 1.333).abs() < 1e-3, "{eta}");
    let Material::ThinDielectric(ThinDielectricMaterial { eta, .. }) =
        material("<bsdf type=\"thindielectric\"/>").unwrap()
    else {
        panic!()
    };
    assert!((eta - 1.5046 / 1.000277).abs() < 1e-5, "{eta}");
}

#[test]
fn roughplastic_defaults_names_and_errors() {
    // Mitsuba: Beckmann, alpha 0.1, polypropylene (1.49) in air, base 0.5, specular 1:
    // sampling weight 1 / 1.5.
    let Material::RoughPlastic(m) = plain("<bsdf type=\"roughplastic\"/>") else {
        panic!()
    };
    assert_eq!(m.distribution.kind, MicrofacetKind::Beckmann);
    assert_eq!(m.distribution.alpha_u, 0.1);
    assert!(m.distribution.sample_visible && !m.nonlinear);
    assert!((m.eta - 1.49 / 1.000277).abs() < 1e-6);
    assert!((m.specular_sampling_weight - 1.0 / 1.5).abs() < 1e-6);
    let Material::RoughPlastic(m) = plain(
        "<bsdf type=\"roughplastic\"><string name=\"int_ior\" value=\"bk7\"/>\
         <float name=\"ext_ior\" value=\"1.5\"/><string name=\"distribution\" value=\"ggx\"/></bsdf>",
    ) else {
        panic!()
    };
    assert!((m.eta - 1.5046 / 1.5).abs() < 1e-6);
    assert_eq!(m.distribution.kind, MicrofacetKind::Ggx);
    for (bsdf, needle) in [
        ("<float name=\"alpha_u\" value=\"0.1\"/>", "alpha_u"),
        (
            "<float name=\"int_ior\" value=\"1.2\"/><float name=\"ext_ior\" value=\"1.2\"/>",
            "differ",
        ),
        (
            "<rgb name=\"diffuse_reflectance\" value=\"1.5\"/>",
            "diffuse_reflectance",
        ),
    ] {
        let e = material(&format!("<bsdf type=\"roughplastic\">{bsdf}</bsdf>")).unwrap_err();
        assert!(e.contains(needle) && e.contains("t.xml:3"), "{e}");
    }
}

#[test]
fn blendbsdf_reads_weight_and_both_bsdfs_in_order() {
    let two = "<bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.2\"/></bsdf>\
               <bsdf type=\"conductor\"/>";
    let Material::Blend(b) = material(&format!("<bsdf type=\"blendbsdf\">{two}</bsdf>")).unwrap()
    else {
        panic!()
    };
    // Mitsuba's default weight 0.5; the first nested bsdf is the one at weight 0.
    assert_eq!(constant(&b.weight), 0.5);
    assert!(
        matches!(front(&b.first), Material::Diffuse(_)),
        "{:?}",
        b.first
    );
    assert!(
        matches!(front(&b.second), Material::Conductor(_)),
        "{:?}",
        b.second
    );
    let Material::Blend(b) = material(&format!(
        "<bsdf type=\"blendbsdf\"><texture name=\"weight\" type=\"checkerboard\"/>{two}</bsdf>"
    ))
    .unwrap() else {
        panic!()
    };
    assert!(matches!(b.weight, FloatTexture::Rgb(_)));
    let e = material("<bsdf type=\"blendbsdf\"><bsdf type=\"diffuse\"/></bsdf>").unwrap_err();
    assert!(e.contains("t.xml:3") && e.contains("found 1"), "{e}");
}

#[test]
fn twosided_with_two_bsdfs_is_front_and_back() {
    let Material::TwoSided(t) = material(
        "<bsdf type=\"twosided\"><bsdf type=\"diffuse\"/><bsdf type=\"roughconductor\"/></bsdf>",
    )
    .unwrap() else {
        panic!()
    };
    assert!(matches!(*t.front, Material::Diffuse(_)), "{:?}", t.front);
    assert!(matches!(*t.back, Material::Conductor(_)), "{:?}", t.back);
    // One nested bsdf of a one-sided plugin is weft's model of it (symmetric already).
    let m = material("<bsdf type=\"twosided\"><bsdf type=\"diffuse\"/></bsdf>").unwrap();
    assert!(matches!(m, Material::Diffuse(_)), "{m:?}");
}

#[test]
fn normalmap_bumpmap_and_mask_read_mitsubas_properties() {
    use weft_render::{MaskMaterial, Perturbation, PerturbedMaterial};
    let m = material(
        "<bsdf type=\"normalmap\"><rgb name=\"normalmap\" value=\"0.5, 0.5, 1\"/>\
         <bsdf type=\"roughplastic\"/></bsdf>",
    )
    .unwrap();
    let Material::Perturbed(PerturbedMaterial {
        perturbation: Perturbation::Normal(_),
        nested,
        flip_invalid_normals: true,
        use_shadowing_function: true,
    }) = m
    else {
        panic!("{m:?}")
    };
    // The nested roughplastic is one-sided, as Mitsuba's: its front, and black behind.
    assert!(
        matches!(&*nested, Material::TwoSided(t)
            if matches!(*t.front, Material::RoughPlastic(_)) && matches!(*t.back, Material::Black)),
        "{nested:?}"
    );
    // The bump map's texture may have any name; scale defaults to 1; flags are read.
    let m = material(
        "<bsdf type=\"bumpmap\"><texture type=\"checkerboard\" name=\"anything\"/>\
         <boolean name=\"flip_invalid_normals\" value=\"false\"/>\
         <bsdf type=\"diffuse\"/></bsdf>",
    )
    .unwrap();
    let Material::Perturbed(PerturbedMaterial {
        perturbation: Perturbation::Bump { scale, .. },
        flip_invalid_normals: false,
        ..
    }) = m
    else {
        panic!("{m:?}")
    };
    assert_eq!(scale, 1.0);
    // Mitsuba's default opacity 0.5.
    let m = material("<bsdf type=\"mask\"><bsdf type=\"diffuse\"/></bsdf>").unwrap();
    let Material::Mask(MaskMaterial { opacity, .. }) = m else {
        panic!("{m:?}")
    };
    assert_eq!(constant(&opacity), 0.5);
    for (bsdf, needle) in [
        (
            "<bsdf type=\"normalmap\"><bsdf type=\"diffuse\"/></bsdf>",
            "'normalmap'",
        ),
        (
            "<bsdf type=\"bumpmap\"><bsdf type=\"diffuse\"/></bsdf>",
            "nested <texture>",
        ),
        (
            "<bsdf type=\"mask\"><float name=\"opacity\" value=\"0.3\"/></bsdf>",
            "nested <bsdf>",
        ),
        (
            "<bsdf type=\"mask\"><float name=\"opacity\" value=\"1.5\"/><bsdf type=\"diffuse\"/></bsdf>",
            "opacity",
        ),
        (
            "<bsdf type=\"mask\"><bsdf type=\"diffuse\"/><bsdf type=\"diffuse\"/></bsdf>",
            "not more",
        ),
    ] {
        let e = material(bsdf).unwrap_err();
        assert!(e.contains(needle) && e.contains("t.xml:3"), "{bsdf}: {e}");
    }
}

#[test]
fn dielectric_reads_textured_specular_factors() {
    use weft_render::{DielectricMaterial, RgbTexture};
    let m = material(
        "<bsdf type=\"dielectric\"><rgb name=\"specular_transmittance\" value=\"0.5, 0.6, 0.7\"/>\
         <texture name=\"specular_reflectance\" type=\"checkerboard\"/></bsdf>",
    )
    .unwrap();
    let Material::Dielectric(DielectricMaterial {
        specular_reflectance,
        specular_transmittance,
        ..
    }) = m
    else {
        panic!("{m:?}")
    };
    assert!(matches!(specular_reflectance, RgbTexture::Mapped(_)));
    let t = specular_transmittance.eval(&TextureContext::at_uv(Vec2::ZERO));
    assert_eq!(t.to_array(), [0.5, 0.6, 0.7]);
    let e = material(
        "<bsdf type=\"dielectric\"><rgb name=\"specular_reflectance\" value=\"1.5\"/></bsdf>",
    )
    .unwrap_err();
    assert!(
        e.contains("specular_reflectance") && e.contains("t.xml:3"),
        "{e}"
    );
}

/// eval and pdf of `m` at local directions `wi`, `wo` (uv 0).
fn eval_pdf(m: &Material, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
    m.eval_pdf_local(&TextureContext::at_uv(Vec2::ZERO), wi, wo)
}

/// A light direction and a view direction above the surface (local frame, z the normal),
/// and Lambert's cos(theta_i) / pi for them.
fn above() -> (Vec3, Vec3, f32) {
    let wi = Vec3::new(0.3, -0.2, 0.8).normalize();
    let wo = Vec3::new(-0.4, 0.1, 0.6).normalize();
    (wi, wo, wi.z / std::f32::consts::PI)
}

#[test]
fn mitsubas_one_sided_plugins_are_black_from_behind() {
    // Mitsuba's diffuse, conductors and plastics need cos(theta_o) > 0: seen from behind
    // (both directions below the surface) they scatter nothing and sample nothing.
    let (wi, wo, _) = above();
    for ty in [
        "diffuse",
        "conductor",
        "roughconductor",
        "plastic",
        "roughplastic",
    ] {
        let m = material(&format!("<bsdf type=\"{ty}\"/>")).unwrap();
        assert_eq!(eval_pdf(&m, -wi, -wo), (Rgb::ZERO, 0.0), "{ty}");
    }
    // From the front a diffuse is Lambert, reflectance 0.5 by default, to the bit of
    // the unwrapped model.
    let (_, _, lambert) = above();
    let m = material("<bsdf type=\"diffuse\"/>").unwrap();
    let (e, p) = eval_pdf(&m, wi, wo);
    assert!(
        (e - Rgb::splat(0.5 * lambert)).abs().max_element() < 1e-6,
        "{e}"
    );
    assert!((p - lambert).abs() < 1e-6, "{p}");
    assert_eq!(
        (e, p),
        eval_pdf(&Material::diffuse(Rgb::splat(0.5)), wi, wo)
    );
    // Mitsuba's default bsdf (a shape without one) is a one-sided diffuse too.
    let m = material("").unwrap();
    assert_eq!(eval_pdf(&m, -wi, -wo), (Rgb::ZERO, 0.0));
    assert!(eval_pdf(&m, wi, wo).0.x > 0.0);
}

#[test]
fn twosided_makes_one_sided_plugins_scatter_on_both_faces() {
    let (wi, wo, lambert) = above();
    let m = material(
        "<bsdf type=\"twosided\"><bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.2\"/></bsdf></bsdf>",
    )
    .unwrap();
    for (a, b) in [(wi, wo), (-wi, -wo)] {
        let (e, p) = eval_pdf(&m, a, b);
        assert!(
            (e - Rgb::splat(0.2 * lambert)).abs().max_element() < 1e-6,
            "{e}"
        );
        assert!((p - lambert).abs() < 1e-6);
    }
    // A blend of two one-sided diffuses (0.2 and 0.6, weight 0.5) is their mean, 0.4,
    // on both faces inside `twosided`, and black from behind without it.
    let blend = "<bsdf type=\"blendbsdf\">\
        <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.2\"/></bsdf>\
        <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.6\"/></bsdf></bsdf>";
    let m = material(&format!("<bsdf type=\"twosided\">{blend}</bsdf>")).unwrap();
    for (a, b) in [(wi, wo), (-wi, -wo)] {
        let e = eval_pdf(&m, a, b).0;
        assert!(
            (e - Rgb::splat(0.4 * lambert)).abs().max_element() < 1e-6,
            "{e}"
        );
    }
    let m = material(blend).unwrap();
    assert_eq!(eval_pdf(&m, -wi, -wo).0, Rgb::ZERO);
    let e = eval_pdf(&m, wi, wo).0;
    assert!(
        (e - Rgb::splat(0.4 * lambert)).abs().max_element() < 1e-6,
        "{e}"
    );
    // Front and back: the back diffuse (0.6) seen from below.
    let m = material(
        "<bsdf type=\"twosided\"><bsdf type=\"conductor\"/>\
         <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.6\"/></bsdf></bsdf>",
    )
    .unwrap();
    let e = eval_pdf(&m, -wi, -wo).0;
    assert!(
        (e - Rgb::splat(0.6 * lambert)).abs().max_element() < 1e-6,
        "{e}"
    );
}

#[test]
fn dielectrics_and_cloth_keep_both_faces() {
    // Light through a rough glass from below still gets through, and weft's cloth is
    // not wrapped: Mitsuba's dielectrics are two-sided, and the cloth has its own rules.
    for bsdf in [
        "<bsdf type=\"dielectric\"/>",
        "<bsdf type=\"roughdielectric\"/>",
        "<bsdf type=\"thindielectric\"/>",
        "<bsdf type=\"microcylinder\"><string name=\"preset\" value=\"linen-plain\"/></bsdf>",
    ] {
        let m = material(bsdf).unwrap();
        assert!(!matches!(m, Material::TwoSided(_)), "{bsdf}: {m:?}");
    }
    // Reflection seen from below, at the mirror direction (the half vector the normal).
    let (_, wo, _) = above();
    let m = material("<bsdf type=\"roughdielectric\"/>").unwrap();
    assert!(eval_pdf(&m, Vec3::new(wo.x, wo.y, -wo.z), -wo).0.x > 0.0);
}
