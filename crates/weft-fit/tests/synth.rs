//! Synthetic measurements stay within what a measurement file may hold.

use std::path::Path;
use weft_fit::{Dataset, Quantity, gonio_pattern, synthesize};

/// Finding 17: `--noise 1e308` wrote `inf` values. Noise is a relative standard
/// deviation in [0, 1]; what synthesize returns can be written and read back.
#[test]
fn noise_is_bounded_and_synthetic_data_read_back() {
    let truth = weft_bsdf::preset("velvet").unwrap();
    let pattern = gonio_pattern(15.0).unwrap();
    for noise in [1e308, 1.5, f64::INFINITY, f64::NAN, -0.1] {
        let m = synthesize(&truth, &pattern, Quantity::Conventional, noise, 1)
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("--noise") && m.contains("[0, 1]"),
            "{noise}: {m}"
        );
        // Before, 1e308 was written out in 309 digits.
        assert!(m.len() < 100, "{m}");
    }
    for noise in [0.0, 0.05, 1.0] {
        let data = synthesize(&truth, &pattern, Quantity::Conventional, noise, 1).unwrap();
        let text = data.to_csv("synthetic");
        assert!(!text.contains("inf") && !text.contains("NaN"), "{noise}");
        let back = Dataset::parse(&text, Path::new("s.csv"), Quantity::Conventional).unwrap();
        assert_eq!(back.points.len(), data.points.len());
    }
}
