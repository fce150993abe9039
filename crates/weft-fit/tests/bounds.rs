//! Bounds: data that call for a parameter outside its range leave it exactly at the bound,
//! the report says so, and the other parameters are still fitted.

use weft_bsdf::{Fabric, Rgb};
use weft_fit::{
    AtBound, Dataset, FitOptions, Measurement, ParamSpace, Quantity, fit, gonio_pattern, space,
};

/// Data of linen whose warp albedo is (-0.1, 1.5, 0.3): red below 0, green above 1.
/// The model is linear in the albedo, so the bounded optimum is red = 0, green = 1,
/// blue = 0.3 exactly, whatever the loss.
fn out_of_range_data() -> Dataset {
    let linen = Fabric::preset("linen-plain").unwrap();
    let params = linen.params().clone();
    let albedo = [Rgb::new(-0.1, 1.5, 0.3), params.threads[1].albedo];
    let points = gonio_pattern(10.0)
        .unwrap()
        .into_iter()
        .map(|a| {
            let mut m = Measurement::new(a, [0.0; 3]);
            let f = linen.eval_parts(m.wi, m.wo).combine(albedo, Rgb::ZERO) / m.wi.z;
            m.value = f.to_array().map(f64::from);
            m
        })
        .collect();
    Dataset {
        points,
        quantity: Quantity::Conventional,
    }
}

#[test]
fn albedo_stops_at_both_bounds_and_says_so() {
    let data = out_of_range_data();
    let free = space::parse_list("warp.albedo").unwrap();
    let space = ParamSpace::new(weft_bsdf::preset("linen-plain").unwrap(), free).unwrap();
    for loss in [weft_fit::Loss::Absolute, weft_fit::Loss::Relative] {
        let options = FitOptions {
            starts: 2,
            loss,
            ..FitOptions::default()
        };
        let report = fit(&data, &space, &options).unwrap();
        let text = report.to_string();
        let r = report.param("warp.albedo.r").unwrap();
        let g = report.param("warp.albedo.g").unwrap();
        let b = report.param("warp.albedo.b").unwrap();
        assert_eq!((r.value, r.bound), (0.0, AtBound::Lower), "{text}");
        assert_eq!((g.value, g.bound), (1.0, AtBound::Upper), "{text}");
        assert_eq!(b.bound, AtBound::No, "{text}");
        assert!((b.value - 0.3).abs() < 1e-3, "{text}");
        assert!(
            r.sigma.is_none() && g.sigma.is_none() && b.sigma.is_some(),
            "{text}"
        );
        assert!(
            text.contains("warp.albedo.r") && text.contains("stopped at its lower bound 0"),
            "{text}"
        );
        assert!(text.contains("stopped at its upper bound 1"), "{text}");
    }
}

/// Both coverages free with data of a fabric covering more than the whole surface:
/// the fit ends on warp.coverage + weft.coverage = 1.
#[test]
fn coverage_sum_is_kept() {
    let data = weft_fit::synthesize(
        &weft_bsdf::preset("linen-plain").unwrap(),
        &gonio_pattern(10.0).unwrap(),
        Quantity::Conventional,
        0.0,
        1,
    )
    .unwrap();
    // Linen has 0.33 + 0.33 and black gaps; scale the data up so that more thread is wanted.
    let mut bright = data.clone();
    for p in &mut bright.points {
        p.value = p.value.map(|v| v * 3.0);
    }
    let free = space::parse_list("coverage").unwrap();
    let space = ParamSpace::new(weft_bsdf::preset("linen-plain").unwrap(), free).unwrap();
    let report = fit(
        &bright,
        &space,
        &FitOptions {
            starts: 1,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let a = report.value("warp.coverage").unwrap() + report.value("weft.coverage").unwrap();
    println!("{report}");
    assert!((a - 1.0).abs() < 1e-9, "{report}");
    assert!(
        report
            .to_string()
            .contains("stopped at warp.coverage + weft.coverage = 1"),
        "{report}"
    );
    Fabric::new(report.params.clone()).unwrap();
}
