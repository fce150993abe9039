//! Every plot on every preset produces a valid, non-blank PNG and a well-formed SVG; bad
//! options are clear errors.

use weft_bsdf::{Fabric, PRESET_KEYS};
use weft_plot::{
    AlbedoPlot, CurvePlot, Fixed, Format, FresnelPlot, Inplane, Lobe, LobeImage, Plot, PlotError,
    Projection, Scale, Size, TermsPlot, direction_from_angles, parse_direction, render,
};

/// A tiny size, to keep the test fast; the layout must still fit.
fn tiny() -> Size {
    Size::new(200, 150).unwrap()
}

/// Decodes the PNG and checks its size and that it is not a single colour; returns the
/// number of distinct colours.
fn check_png(bytes: &[u8], size: Size, what: &str) -> usize {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .unwrap_or_else(|e| panic!("{what}: not a PNG: {e}"))
        .to_rgb8();
    assert_eq!(img.dimensions(), (size.width, size.height), "{what}");
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 2, "{what}: {} colours only", colours.len());
    // Not blank: a fair share of the pixels is not the white background.
    let inked = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    let share = inked as f64 / (size.width * size.height) as f64;
    assert!(
        share > 0.01,
        "{what}: only {share:.4} of the pixels are drawn on"
    );
    colours.len()
}

/// Parses the SVG and checks its root, size and that it holds drawing elements.
fn check_svg(bytes: &[u8], size: Size, what: &str) {
    let text = std::str::from_utf8(bytes).unwrap_or_else(|e| panic!("{what}: not UTF-8: {e}"));
    let doc = roxmltree::Document::parse(text)
        .unwrap_or_else(|e| panic!("{what}: not well-formed XML: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg", "{what}");
    assert_eq!(
        root.attribute("width"),
        Some(size.width.to_string().as_str()),
        "{what}"
    );
    assert_eq!(
        root.attribute("height"),
        Some(size.height.to_string().as_str()),
        "{what}"
    );
    let shapes = root
        .descendants()
        .filter(|n| {
            matches!(
                n.tag_name().name(),
                "line" | "polyline" | "path" | "rect" | "circle"
            )
        })
        .count();
    let texts = root
        .descendants()
        .filter(|n| n.tag_name().name() == "text")
        .count();
    assert!(shapes > 10, "{what}: {shapes} shapes");
    assert!(texts > 0, "{what}: no text");
}

fn check_both(plot: &impl Plot, what: &str) {
    let size = tiny();
    let png = render(plot, Format::Png, size).unwrap_or_else(|e| panic!("{what}: {e}"));
    check_png(&png, size, what);
    let svg = render(plot, Format::Svg, size).unwrap_or_else(|e| panic!("{what}: {e}"));
    check_svg(&svg, size, what);
}

#[test]
fn every_plot_on_every_preset_renders() {
    let fabrics: Vec<Fabric> = PRESET_KEYS
        .iter()
        .map(|k| Fabric::preset(k).unwrap())
        .collect();
    for (fabric, key) in fabrics.iter().zip(PRESET_KEYS) {
        let mut inplane = Inplane::new(fabric, key);
        inplane.samples = 37;
        check_both(&inplane, &format!("inplane {key}"));
        inplane.conventional = true;
        check_both(&inplane, &format!("inplane --conventional {key}"));

        let wi = direction_from_angles(40.0, 20.0).unwrap();
        let mut lobe = Lobe::new(fabric, key, Fixed::Wi(wi));
        lobe.resolution = 24;
        check_both(&lobe, &format!("lobe {key}"));
        lobe.fixed = Fixed::Wo(wi);
        lobe.projection = Projection::Polar;
        lobe.scale = Scale::Linear;
        check_both(&lobe, &format!("lobe fixed wo, polar, linear {key}"));

        check_both(&CurvePlot::new(fabric, key), &format!("curve {key}"));
        let mut terms = TermsPlot::new(fabric, key);
        terms.samples = 37;
        check_both(&terms, &format!("terms {key}"));

        let mut albedo = AlbedoPlot::new(vec![(fabric, key.to_string())]);
        albedo.samples = 3;
        albedo.resolution = (6, 12);
        check_both(&albedo, &format!("albedo {key}"));
    }
    // Several fabrics in one albedo plot, and the two ways of comparing lobes.
    let mut albedo = AlbedoPlot::new(
        fabrics
            .iter()
            .zip(PRESET_KEYS)
            .map(|(f, k)| (f, k.to_string()))
            .collect(),
    );
    albedo.samples = 3;
    albedo.resolution = (6, 12);
    albedo.azimuths = vec![0.0, 45.0, 90.0];
    check_both(&albedo, "albedo, all presets");
    let mut lobe = Lobe::new(&fabrics[2], PRESET_KEYS[2], Fixed::Wi(weft_bsdf::Vec3::Z));
    lobe.resolution = 24;
    lobe.compare = Some((&fabrics[3], PRESET_KEYS[3].to_string()));
    check_both(&lobe, "lobe --compare");
    lobe.difference = true;
    lobe.scale = Scale::Linear;
    check_both(&lobe, "lobe --compare --difference");
}

#[test]
fn the_fresnel_plot_renders() {
    check_both(&FresnelPlot::default(), "fresnel");
    let bad = FresnelPlot {
        etas: vec![0.9],
        ..FresnelPlot::default()
    };
    assert!(render(&bad, Format::Png, tiny()).is_err());
}

#[test]
fn the_smallest_size_still_renders() {
    let f = Fabric::preset("velvet").unwrap();
    let size = Size::new(Size::MIN, Size::MIN).unwrap();
    let mut lobe = Lobe::new(&f, "velvet", Fixed::Wi(weft_bsdf::Vec3::Z));
    lobe.resolution = 8;
    let mut inplane = Inplane::new(&f, "velvet");
    inplane.samples = 5;
    render(&lobe, Format::Png, size).unwrap();
    render(&inplane, Format::Png, size).unwrap();
    render(&CurvePlot::new(&f, "velvet"), Format::Svg, size).unwrap();
}

#[test]
fn a_lobe_image_shows_the_fabric_it_was_given() {
    // The lobe of the satin is not the lobe of the velvet: the pictures differ, and the
    // one with a brighter maximum has it at the top of the same colour bar.
    let satin = Fabric::preset("polyester-satin-charmeuse").unwrap();
    let velvet = Fabric::preset("velvet").unwrap();
    let wi = direction_from_angles(30.0, 0.0).unwrap();
    let a = LobeImage::compute(&satin, Fixed::Wi(wi), Projection::EqualArea, 32).unwrap();
    let b = LobeImage::compute(&velvet, Fixed::Wi(wi), Projection::EqualArea, 32).unwrap();
    assert_ne!(a.values, b.values);
    let la = Lobe::new(&satin, "a", Fixed::Wi(wi));
    let lb = Lobe::new(&velvet, "b", Fixed::Wi(wi));
    let pa = render(&la, Format::Png, tiny()).unwrap();
    let pb = render(&lb, Format::Png, tiny()).unwrap();
    assert_ne!(pa, pb);
}

fn option_of(e: PlotError) -> String {
    match e {
        PlotError::Invalid { option, .. } => option,
        other => panic!("expected an invalid option, got {other}"),
    }
}

#[test]
fn bad_options_are_clear_errors() {
    let f = Fabric::preset("linen-plain").unwrap();
    // Resolution 0.
    let e = LobeImage::compute(&f, Fixed::Wi(weft_bsdf::Vec3::Z), Projection::EqualArea, 0)
        .unwrap_err();
    assert!(e.to_string().contains("got 0"), "{e}");
    assert_eq!(option_of(e), "resolution");
    let mut lobe = Lobe::new(&f, "linen", Fixed::Wi(weft_bsdf::Vec3::Z));
    lobe.resolution = 0;
    assert_eq!(
        option_of(render(&lobe, Format::Png, tiny()).unwrap_err()),
        "resolution"
    );
    let mut albedo = AlbedoPlot::new(vec![(&f, "linen".into())]);
    albedo.resolution = (0, 0);
    assert_eq!(option_of(albedo.validate().unwrap_err()), "resolution");
    // A direction below the surface, or not a direction.
    let e = LobeImage::compute(
        &f,
        Fixed::Wo(weft_bsdf::Vec3::new(0.0, 0.0, -1.0)),
        Projection::Polar,
        8,
    )
    .unwrap_err();
    assert_eq!(option_of(e), "direction");
    let e = parse_direction("--wi", "0.5,0.5").unwrap_err();
    assert_eq!(
        e.to_string(),
        "--wi: expected a direction x,y,z with z >= 0, e.g. 0.5,0,0.866; got '0.5,0.5' (not three numbers)"
    );
    assert!(direction_from_angles(120.0, 0.0).is_err());
    // Sizes.
    for bad in ["0x100", "100", "axb", "100x99999", "-5x100"] {
        let e = Size::parse(bad).unwrap_err();
        assert_eq!(option_of(e), "size", "{bad}");
    }
    assert_eq!(
        Size::parse("320x200").unwrap(),
        Size::new(320, 200).unwrap()
    );
    // Output formats.
    let e = Format::from_path(std::path::Path::new("plot.jpg")).unwrap_err();
    assert!(e.to_string().contains(".png or .svg"), "{e}");
    assert_eq!(
        Format::from_path(std::path::Path::new("A.SVG")).unwrap(),
        Format::Svg
    );
    // Plot options.
    let mut inplane = Inplane::new(&f, "linen");
    inplane.samples = 1;
    assert_eq!(option_of(inplane.validate().unwrap_err()), "samples");
    let mut lobe = Lobe::new(&f, "linen", Fixed::Wi(weft_bsdf::Vec3::Z));
    lobe.difference = true;
    assert_eq!(option_of(lobe.validate().unwrap_err()), "difference");
    // An unknown fabric is weft-bsdf's error, naming the valid keys.
    let e = Fabric::preset("linnen").unwrap_err().to_string();
    assert!(
        e.contains("unknown preset 'linnen'") && e.contains("linen-plain"),
        "{e}"
    );
}
