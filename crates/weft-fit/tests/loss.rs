//! The losses and quantities: each fits what it should.

mod common;

use common::perturbed;
use weft_fit::{FitOptions, Loss, ParamSpace, Quantity, fit, gonio_pattern, space, synthesize};
use weft_stats::Pcg32;

/// Noise-free projected data (F rather than f) and the absolute loss both bring the
/// lobe widths and albedos back from a 20-30% perturbed start.
#[test]
fn projected_quantity_and_absolute_loss_recover_noise_free_data() {
    let truth = weft_bsdf::preset("silk-shot").unwrap();
    let free = space::parse_list("gamma_s,gamma_v,warp.albedo").unwrap();
    for (quantity, loss) in [
        (Quantity::Projected, Loss::Relative),
        (Quantity::Conventional, Loss::Absolute),
        (Quantity::Projected, Loss::Huber),
    ] {
        let data = synthesize(&truth, &gonio_pattern(10.0).unwrap(), quantity, 0.0, 1).unwrap();
        let space = ParamSpace::new(perturbed(&truth, &free, 5), free.clone()).unwrap();
        let options = FitOptions {
            starts: 1,
            loss,
            ..FitOptions::default()
        };
        let report = fit(&data, &space, &options).unwrap();
        for (p, f) in free.iter().zip(&report.fitted) {
            let t = p.value(&truth);
            assert!(
                (f.value - t).abs() <= 1e-3 * t,
                "{quantity:?} {loss:?}: {} true {t}\n{report}",
                f.name
            );
        }
    }
}

/// Outliers: 5% of the rows are 3x too bright (a reflection off the sample holder). The
/// relative loss is pulled far off by them; Huber's function pulls linearly beyond 10%
/// and stays within the 5% albedo tolerance of the recovery tests.
#[test]
fn huber_resists_outliers() {
    let truth = weft_bsdf::preset("linen-plain").unwrap();
    let mut data = synthesize(
        &truth,
        &gonio_pattern(5.0).unwrap(),
        Quantity::Conventional,
        0.02,
        4,
    )
    .unwrap();
    let mut rng = Pcg32::new(99);
    for p in &mut data.points {
        if rng.next_f64() < 0.05 {
            p.value = p.value.map(|v| 3.0 * v);
        }
    }
    let free = space::parse_list("albedo,gamma_s").unwrap();
    let error = |loss| {
        let space = ParamSpace::new(truth.clone(), free.clone()).unwrap();
        let report = fit(
            &data,
            &space,
            &FitOptions {
                starts: 1,
                loss,
                ..FitOptions::default()
            },
        )
        .unwrap();
        free.iter()
            .zip(&report.fitted)
            .map(|(p, f)| ((f.value - p.value(&truth)) / p.value(&truth)).abs())
            .fold(0.0, f64::max)
    };
    let (relative, huber) = (error(Loss::Relative), error(Loss::Huber));
    println!("worst relative error: relative loss {relative}, Huber {huber}");
    // Seen: relative 0.46, Huber 0.031 (each outlier still pulls with the threshold's
    // strength); the bounds are the recovery tolerance for albedo and a clear margin.
    assert!(huber < 0.05, "Huber: worst relative error {huber}");
    assert!(
        relative > 5.0 * huber,
        "relative {relative} vs Huber {huber}"
    );
}

/// The same data, start and seed give the same fit, bit for bit (restarts are
/// deterministic, and the parallel evaluation sums nothing across threads).
#[test]
fn fits_are_deterministic() {
    let truth = weft_bsdf::preset("velvet").unwrap();
    let data = synthesize(
        &truth,
        &gonio_pattern(10.0).unwrap(),
        Quantity::Conventional,
        0.05,
        8,
    )
    .unwrap();
    let free = space::parse_list("gamma_s,warp.albedo").unwrap();
    let space = ParamSpace::new(perturbed(&truth, &free, 3), free).unwrap();
    let options = FitOptions {
        starts: 3,
        seed: 5,
        ..FitOptions::default()
    };
    let a = fit(&data, &space, &options).unwrap();
    let b = fit(&data, &space, &options).unwrap();
    assert_eq!(a.fitted, b.fitted);
    assert_eq!(
        (a.iterations, a.total_iterations, a.starts),
        (b.iterations, b.total_iterations, b.starts)
    );
    assert_eq!(a.starts.0, 3);
}
