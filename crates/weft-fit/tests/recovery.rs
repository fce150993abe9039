//! Recovery from synthetic data of each preset with 5% multiplicative noise, starting
//! from a perturbed guess (each free parameter off by 20-30%): gamma_s and gamma_v within
//! 10%, kd within 0.05, albedo within 5% per channel, the residual at the noise level.
//!
//! The data are the 2010-point gonioreflectometer pattern (`gonio_pattern(2.5)`); with
//! the 1014-point one the weakest channels (albedos of 0.008-0.013 under a white
//! highlight) are only about 1.5 standard deviations inside the 5% tolerance.
//!
//! The free parameters are the 12 defaults (albedo, kd, gamma_s, gamma_v of both sets),
//! except where the data cannot tell parameters apart (docs/fitting.md): the two satins,
//! whose weft has so broad a volume lobe (gamma_v = 60 degrees) that kd, gamma_v and the
//! albedo are interchangeable (correlations 0.95-1.000), hold weft.kd and weft.gamma_v
//! at their true values; silk crepe holds weft.kd.

mod common;

use common::{free_without, perturbed, relative_rms};
use weft_fit::{FitOptions, ParamSpace, Quantity, fit, gonio_pattern, synthesize};

const NOISE: f64 = 0.05;

fn recover(key: &str, fixed: &str, step: f64, seed: u64) {
    let truth = weft_bsdf::preset(key).unwrap();
    let data = synthesize(
        &truth,
        &gonio_pattern(step).unwrap(),
        Quantity::Conventional,
        NOISE,
        seed,
    )
    .unwrap();
    let free = free_without(&truth, fixed);
    let start = perturbed(&truth, &free, seed + 1000);
    let space = ParamSpace::new(start, free.clone()).unwrap();
    let options = FitOptions {
        starts: 1,
        ..FitOptions::default()
    };
    let report = fit(&data, &space, &options).unwrap();
    println!("{key}\n{report}");
    let mut failures = Vec::new();
    for (p, f) in free.iter().zip(&report.fitted) {
        let t = p.value(&truth);
        let (ok, want) = match p.kind {
            weft_fit::Kind::GammaS | weft_fit::Kind::GammaV => {
                ((f.value - t).abs() <= 0.1 * t, "within 10%")
            }
            weft_fit::Kind::Kd => ((f.value - t).abs() <= 0.05, "within 0.05"),
            weft_fit::Kind::Albedo(_) => {
                // A channel that is 0 (silk-shot's weft green, velvet's blue) has no
                // relative error; it must stay within 5% of the set's largest channel.
                let scale = if t > 0.0 {
                    t
                } else {
                    f64::from(truth.threads[p.set].albedo.max_element())
                };
                ((f.value - t).abs() <= 0.05 * scale, "within 5%")
            }
            _ => unreachable!("not a default free parameter"),
        };
        if !ok {
            failures.push(format!(
                "{}: true {t}, fitted {} (want {want})",
                f.name, f.value
            ));
        }
    }
    // The residual is at the noise level: the fit explains the data as well as the truth
    // does (it may do a little better, having adapted to the noise), and that is ~5%.
    let fitted_rms = relative_rms(&report.params, &data);
    let truth_rms = relative_rms(&truth, &data);
    if (fitted_rms - truth_rms).abs() > 0.02 * truth_rms {
        failures.push(format!(
            "relative RMS {fitted_rms}, of the truth {truth_rms}"
        ));
    }
    if !(0.8 * NOISE..=1.2 * NOISE).contains(&fitted_rms) {
        failures.push(format!(
            "relative RMS {fitted_rms} is not at the noise level {NOISE}"
        ));
    }
    assert!(failures.is_empty(), "{key}:\n{}", failures.join("\n"));
}

#[test]
fn linen_plain() {
    recover("linen-plain", "", 2.5, 11);
}

#[test]
fn silk_crepe_de_chine() {
    // The weft (coverage 0.25, lobes of 18 and 32 degrees) is weakly determined: with
    // its kd free, kd, gamma_v and the albedo correlate at 0.965 and the fit lands
    // outside the tolerances for about half of the noise seeds; with kd held, 8 of 8
    // seeds pass on this pattern.
    recover("silk-crepe-de-chine", "weft.kd", 2.5, 12);
}

#[test]
fn polyester_satin_charmeuse() {
    recover("polyester-satin-charmeuse", "weft.kd,weft.gamma_v", 2.5, 13);
}

#[test]
fn polyester_satin_charmeuse_back() {
    recover(
        "polyester-satin-charmeuse-back",
        "weft.kd,weft.gamma_v",
        2.5,
        14,
    );
}

#[test]
fn silk_shot() {
    recover("silk-shot", "", 2.5, 15);
}

#[test]
fn velvet() {
    recover("velvet", "", 2.5, 16);
}

/// The report names strongly correlated pairs: in linen, the volume lobe's width and
/// its isotropic share trade off (a wider lobe looks like more isotropic scattering).
#[test]
fn correlated_parameters_are_flagged() {
    let truth = weft_bsdf::preset("linen-plain").unwrap();
    let data = synthesize(
        &truth,
        &gonio_pattern(5.0).unwrap(),
        Quantity::Conventional,
        NOISE,
        3,
    )
    .unwrap();
    let free = weft_fit::space::parse_list("warp.albedo,warp.kd,warp.gamma_v").unwrap();
    let space = ParamSpace::new(truth, free).unwrap();
    let report = fit(
        &data,
        &space,
        &FitOptions {
            starts: 1,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let flagged = report
        .correlations
        .iter()
        .any(|(a, b, rho)| a == "warp.kd" && b == "warp.gamma_v" && *rho < -0.9);
    assert!(flagged, "{report}");
    assert!(
        report.to_string().contains("warp.kd ~ warp.gamma_v"),
        "{report}"
    );
}
