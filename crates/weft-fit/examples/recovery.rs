//! Recovered-versus-true table for every preset, and the time per fit.
//!
//! For each preset: synthesise the gonioreflectometer pattern with multiplicative noise,
//! start from every free parameter (the 12 defaults: albedo, kd, gamma_s, gamma_v of both
//! sets) off by 20-30% (seeded signs and sizes), fit, and print true, start, fitted and
//! the error in units of the reported uncertainty.
//!
//! ```text
//! cargo run --release -p weft-fit --example recovery -- [STEP [NOISE [STARTS]]] [--identifiable]
//! ```
//! STEP is the pattern's angular step (2.5 gives 2010 points, 5 gives 1014), NOISE the
//! relative noise (0.05), STARTS the number of starts (4).
//! `--identifiable` holds the satins' weft kd and gamma_v fixed (see `fixed_for`).

use std::time::Instant;
use weft_fit::{FitOptions, ParamSpace, Quantity, fit, gonio_pattern, space, synthesize};
use weft_stats::Pcg32;

/// What the table holds fixed: nothing, or with `--identifiable` what tests/recovery.rs
/// holds: the satins' weft kd and gamma_v (a broad lobe, gamma_v = 60, makes them and the
/// albedo interchangeable, correlations of 0.95 to 1.000) and silk crepe's weft kd
/// (correlation 0.965 with its albedo and gamma_v).
fn fixed_for(key: &str) -> Vec<weft_fit::Param> {
    let identifiable = std::env::args().any(|a| a == "--identifiable");
    let list = match key {
        _ if !identifiable => "",
        "polyester-satin-charmeuse" | "polyester-satin-charmeuse-back" => "weft.kd,weft.gamma_v",
        "silk-crepe-de-chine" => "weft.kd",
        _ => "",
    };
    space::parse_list(list).unwrap_or_default()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let step: f64 = args.first().map_or(Ok(2.5), |s| s.parse())?;
    let noise: f64 = args.get(1).map_or(Ok(0.05), |s| s.parse())?;
    let starts: usize = args.get(2).map_or(Ok(4), |s| s.parse())?;
    let pattern = gonio_pattern(step).unwrap();
    println!(
        "{} points, noise {noise}, {starts} starts, {} rayon threads",
        pattern.len(),
        rayon::current_num_threads()
    );
    for (k, key) in weft_bsdf::PRESET_KEYS.iter().enumerate() {
        let truth = weft_bsdf::preset(key)?;
        let data = synthesize(
            &truth,
            &pattern,
            Quantity::Conventional,
            noise,
            100 + k as u64,
        )?;
        let fix = fixed_for(key);
        let free: Vec<_> = space::default_free(&truth)
            .into_iter()
            .filter(|p| !fix.contains(p))
            .collect();
        let exact = ParamSpace::new(truth.clone(), free.clone())?;
        let mut x = exact.start();
        let mut rng = Pcg32::new(7 + k as u64);
        for v in &mut x {
            let size = 0.2 + 0.1 * rng.next_f64();
            let sign = if rng.next_u32() & 1 == 0 { -1.0 } else { 1.0 };
            *v *= 1.0 + sign * size;
        }
        exact.project(&mut x);
        let space = ParamSpace::new(exact.fabric_params(&x), free)?;
        // The cost of one model evaluation at every point (the unit of work of the fit:
        // each iteration takes 1 + 2 x (free parameters other than albedo) of them).
        let fabric = weft_bsdf::Fabric::new(truth.clone())?;
        let eval_ms = (0..5)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(weft_fit::evaluate(&fabric, &data));
                t.elapsed().as_secs_f64() * 1e3
            })
            .fold(f64::INFINITY, f64::min);
        let options = FitOptions {
            starts,
            ..FitOptions::default()
        };
        let t = Instant::now();
        let report = fit(&data, &space, &options)?;
        let seconds = t.elapsed().as_secs_f64();
        println!(
            "\n## {key}: {:.2} s, {} iterations ({} over all starts), relative RMS {:.4}; \
             one evaluation at all points {eval_ms:.2} ms ({} + {} nodes)",
            seconds,
            report.iterations,
            report.total_iterations,
            report.relative_rms,
            fabric.nodes(0).len(),
            fabric.nodes(1).len()
        );
        println!(
            "{:<16} {:>10} {:>10} {:>10} {:>9} {:>8}",
            "parameter", "true", "start", "fitted", "error %", "err/sig"
        );
        for (p, f) in space.free.iter().zip(&report.fitted) {
            let t = p.value(&truth);
            let rel = if t != 0.0 {
                100.0 * (f.value - t) / t
            } else {
                f64::NAN
            };
            let z = f.sigma.map_or(f64::NAN, |s| (f.value - t) / s);
            println!(
                "{:<16} {:>10.5} {:>10.5} {:>10.5} {:>9.2} {:>8.2}",
                f.name, t, f.start, f.value, rel, z
            );
        }
        for (a, b, rho) in &report.correlations {
            println!("  correlated: {a} ~ {b}: {rho:+.3}");
        }
    }
    Ok(())
}
