//! Noise-free data fitted from a perturbed start (each free parameter off by 20-30%)
//! reach a relative RMS below 1e-4, and the parameters come back to f32-level precision.
//!
//! The floor is the f32 evaluation of the model (relative rounding ~1e-7 per operation).

mod common;

use common::{free_without, perturbed, relative_rms};
use weft_fit::{FitOptions, ParamSpace, Quantity, fit, gonio_pattern, synthesize};

fn noise_free(key: &str, fixed: &str, seed: u64) {
    let truth = weft_bsdf::preset(key).unwrap();
    let data = synthesize(
        &truth,
        &gonio_pattern(7.5).unwrap(),
        Quantity::Conventional,
        0.0,
        1,
    )
    .unwrap();
    let free = free_without(&truth, fixed);
    let space = ParamSpace::new(perturbed(&truth, &free, seed), free.clone()).unwrap();
    let report = fit(
        &data,
        &space,
        &FitOptions {
            starts: 1,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let rms = relative_rms(&report.params, &data);
    println!("{key}: relative RMS {rms:.3e}\n{report}");
    assert!(rms < 1e-4, "{key}: relative RMS {rms}\n{report}");
    for (p, f) in free.iter().zip(&report.fitted) {
        let t = p.value(&truth);
        assert!(
            (f.value - t).abs() <= 1e-3 * t.abs().max(1e-2),
            "{key}: {} true {t} fitted {}",
            f.name,
            f.value
        );
    }
}

#[test]
fn linen_plain() {
    noise_free("linen-plain", "", 21);
}

#[test]
fn silk_shot() {
    noise_free("silk-shot", "", 22);
}

#[test]
fn velvet() {
    noise_free("velvet", "", 23);
}

#[test]
fn satin_warp() {
    noise_free("polyester-satin-charmeuse", "weft.kd,weft.gamma_v", 24);
}

/// Silk crepe's warp has one long sloped segment (70 degrees) whose default node count
/// depends on gamma_s: the perturbed start has other counts than the truth, and only the
/// rounds that re-freeze the nodes at the estimate can bring the residual to zero.
#[test]
fn silk_crepe_de_chine() {
    noise_free("silk-crepe-de-chine", "", 25);
}

#[test]
fn satin_back_warp() {
    noise_free("polyester-satin-charmeuse-back", "weft.kd,weft.gamma_v", 26);
}
