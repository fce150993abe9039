//! Extreme numbers do not overflow into a wrong answer: weights are relative, noise is
//! bounded, and a fit the data cannot determine says so.

use std::path::Path;
use weft_fit::{Dataset, FitOptions, ParamSpace, Quantity, fit, gonio_pattern, space, synthesize};

fn rows(weight: &str) -> String {
    format!(
        "theta_i,phi_i,theta_o,phi_o,r,g,b,weight\n\
         30,0,30,180,0.9,0.8,0.7,{weight}\n\
         30,0,40,180,0.3,0.3,0.3,{weight}\n"
    )
}

/// Finding 23: one or two rows with weight 1e308 reported RMS 0 (a perfect fit):
/// the weighted sums overflowed. Only the ratios of weights matter, so the fit with
/// weights 1e308 is the fit with weights 1.
#[test]
fn huge_weights_give_the_fit_of_unit_weights() {
    let start = weft_bsdf::preset("linen-plain").unwrap();
    let free = space::parse_list("warp.gamma_s").unwrap();
    let space = ParamSpace::new(start, free).unwrap();
    let options = FitOptions {
        starts: 1,
        ..FitOptions::default()
    };
    let report = |w: &str| {
        let data = Dataset::parse(&rows(w), Path::new("w.csv"), Quantity::Conventional).unwrap();
        fit(&data, &space, &options).unwrap()
    };
    let unit = report("1");
    assert!(unit.rms > 1e-3 && unit.rms.is_finite(), "{unit}");
    for w in ["1e308", "1.7e308", "1e-300", "5e-324"] {
        let r = report(w);
        assert_eq!(
            r.value("warp.gamma_s"),
            unit.value("warp.gamma_s"),
            "{w}:\n{r}"
        );
        assert!(
            (r.rms - unit.rms).abs() <= 1e-12 * unit.rms
                && (r.relative_rms - unit.relative_rms).abs() <= 1e-12 * unit.relative_rms,
            "weight {w}:\n{r}\nweight 1:\n{unit}"
        );
        assert!(
            r.fitted.iter().all(|p| p.sigma.is_none_or(f64::is_finite)),
            "{r}"
        );
    }
}

/// Repeating one direction pair does not determine more parameters: four copies of a
/// row are still 3 numbers.
#[test]
fn repeated_rows_do_not_count_as_more_data() {
    let row = "30,0,30,180,0.9,0.8,0.7\n";
    let text = format!("theta_i,phi_i,theta_o,phi_o,r,g,b\n{}", row.repeat(4));
    let data = Dataset::parse(&text, Path::new("r.csv"), Quantity::Conventional).unwrap();
    let start = weft_bsdf::preset("linen-plain").unwrap();
    let free = space::parse_list("warp.albedo,warp.gamma_s").unwrap();
    let space = ParamSpace::new(start, free).unwrap();
    let m = fit(&data, &space, &FitOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("1 distinct direction pair") && m.contains("4 free parameters"),
        "{m}"
    );
}

/// A parameter the data do not determine is flagged in the report's first lines, and
/// the report gives the degrees of freedom.
#[test]
fn an_undetermined_fit_says_so() {
    let truth = weft_bsdf::preset("linen-plain").unwrap();
    let data = synthesize(
        &truth,
        &gonio_pattern(30.0).unwrap(),
        Quantity::Conventional,
        0.0,
        1,
    )
    .unwrap();
    let free = space::parse_list("warp.gamma_s,warp.gamma_v").unwrap();
    let space = ParamSpace::new(truth, free).unwrap();
    let mut report = fit(
        &data,
        &space,
        &FitOptions {
            starts: 1,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let text = report.to_string();
    assert!(text.contains("degrees of freedom"), "{text}");
    assert!(!text.contains("warning"), "{text}");
    report.fitted[1].sigma = None;
    let text = report.to_string();
    let head: String = text.lines().take(3).collect::<Vec<_>>().join("\n");
    assert!(
        head.contains("warning")
            && head.contains("warp.gamma_v")
            && head.contains("not determined"),
        "{text}"
    );
}
