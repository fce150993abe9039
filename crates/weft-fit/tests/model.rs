//! The pieces the fit is built on: frozen nodes evaluate like the fabric, synthetic data
//! round-trip through CSV, the noise has the asked-for size.

use weft_bsdf::Fabric;
use weft_fit::{Dataset, Quantity, direction, freeze_nodes, gonio_pattern, synthesize};

#[test]
fn frozen_nodes_evaluate_like_the_fabric() {
    for key in weft_bsdf::PRESET_KEYS {
        let params = weft_bsdf::preset(key).unwrap();
        let f = Fabric::new(params.clone()).unwrap();
        let g = Fabric::new(freeze_nodes(&params).unwrap()).unwrap();
        assert_eq!(f.nodes(0).len(), g.nodes(0).len(), "{key}");
        assert_eq!(f.nodes(1).len(), g.nodes(1).len(), "{key}");
        let (mut diff, mut total) = (0.0f64, 0.0f64);
        for a in gonio_pattern(10.0).unwrap() {
            let (wi, wo) = (direction(a[0], a[1]), direction(a[2], a[3]));
            let (x, y) = (f.eval(wi, wo), g.eval(wi, wo));
            diff += f64::from((x - y).abs().element_sum());
            total += f64::from(x.abs().element_sum());
        }
        assert!(
            diff <= 1e-5 * total,
            "{key}: relative L1 difference {}",
            diff / total
        );
    }
}

#[test]
fn synthetic_data_round_trip() {
    let params = weft_bsdf::preset("silk-shot").unwrap();
    let data = synthesize(
        &params,
        &gonio_pattern(10.0).unwrap(),
        Quantity::Conventional,
        0.05,
        9,
    )
    .unwrap();
    let text = data.to_csv("synthetic silk-shot\nsecond line");
    assert!(
        text.starts_with(
            "# synthetic silk-shot\n# second line\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n"
        )
    );
    let back =
        Dataset::parse(&text, std::path::Path::new("t.csv"), Quantity::Conventional).unwrap();
    assert_eq!(back.points.len(), data.points.len());
    for (a, b) in data.points.iter().zip(&back.points) {
        assert_eq!(a.angles, b.angles);
        for c in 0..3 {
            assert!(
                (a.value[c] - b.value[c]).abs() <= 1e-9 * a.value[c].abs(),
                "{a:?} {b:?}"
            );
        }
    }
}

#[test]
fn pattern_has_in_plane_and_out_of_plane_sweeps() {
    let p = gonio_pattern(5.0).unwrap();
    assert_eq!(p.len(), 1014);
    assert_eq!(gonio_pattern(2.5).unwrap().len(), 2010);
    // In the warp plane at theta_i = 30: 35 detector angles from -85 to 85.
    let sweep = p
        .iter()
        .filter(|a| a[0] == 30.0 && a[1] == 0.0 && (a[3] == 0.0 || a[3] == 180.0))
        .count();
    assert!(sweep >= 35, "{sweep}");
    // Out of plane: azimuths other than the plane's own.
    assert!(p.iter().any(|a| a[1] == 0.0 && a[3] == 45.0));
    assert!(p.iter().all(|a| a[0] <= 85.0 && a[2] <= 85.0));
}

/// The noise is multiplicative with the asked-for standard deviation: with 2010 points
/// and 3 channels, the sample deviation of value / truth - 1 is within 5% of 0.05
/// (its standard error is 0.05 / sqrt(2 * 6030), about 0.6%).
#[test]
fn noise_has_the_asked_for_size() {
    let params = weft_bsdf::preset("linen-plain").unwrap();
    let pattern = gonio_pattern(2.5).unwrap();
    let clean = synthesize(&params, &pattern, Quantity::Projected, 0.0, 1).unwrap();
    let noisy = synthesize(&params, &pattern, Quantity::Projected, 0.05, 1).unwrap();
    let ratios: Vec<f64> = clean
        .points
        .iter()
        .zip(&noisy.points)
        .flat_map(|(c, n)| {
            (0..3)
                .filter(|&k| c.value[k] > 0.0)
                .map(move |k| n.value[k] / c.value[k] - 1.0)
        })
        .collect();
    let n = ratios.len() as f64;
    let mean = ratios.iter().sum::<f64>() / n;
    let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(mean.abs() < 0.003, "mean {mean}");
    assert!((sd - 0.05).abs() < 0.0025, "sd {sd}");
}

/// The plot is a PNG, also when every measured value is 0 (nothing to draw on the log axes).
#[test]
fn plot_writes_a_png() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let params = weft_bsdf::preset("velvet").unwrap();
    let mut data = synthesize(
        &params,
        &gonio_pattern(10.0).unwrap(),
        Quantity::Conventional,
        0.05,
        2,
    )
    .unwrap();
    for (name, zero) in [("fit-plot.png", false), ("fit-plot-black.png", true)] {
        if zero {
            data.points.iter_mut().for_each(|p| p.value = [0.0; 3]);
        }
        let path = dir.join(format!("{}-{name}", std::process::id()));
        weft_fit::plot_fit(&path, &data, &params).unwrap();
        let png = std::fs::read(&path).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{name}");
    }
}
