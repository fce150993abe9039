//! Synthetic measurements: a gonioreflectometer pattern evaluated on a fabric, with noise.

use crate::FitError;
use crate::data::{Dataset, Measurement, Quantity};
use crate::model::evaluate;
use crate::quote::number;
use weft_bsdf::{Fabric, FabricParams};
use weft_stats::Pcg32;

/// The largest polar angle of the pattern: real devices rarely measure beyond it.
pub const MAX_THETA: f64 = 85.0;

/// The smallest angular step of [`gonio_pattern`], in degrees.
pub const MIN_STEP: f64 = 0.1;
/// The largest angular step of [`gonio_pattern`], in degrees.
pub const MAX_STEP: f64 = 45.0;

/// A gonioreflectometer pattern, `[theta_i, phi_i, theta_o, phi_o]` in degrees.
///
/// - In-plane sweeps: light at theta_i in {0, 15, 30, 45, 60, 75} in the planes
///   phi_i in {0 (warp), 45, 90 (weft)}; the detector sweeps the same plane from -85 to 85
///   degrees in steps of `step` (negative angles on the light's side: phi_o = phi_i,
///   positive on the far side: phi_o = phi_i + 180).
/// - Out-of-plane sweeps: light at theta_i in {30, 60} in the planes phi_i in {0, 90};
///   the detector at theta_o in {20, 40, 60, 80} circles in azimuth in steps of `3 step`.
///
/// `step = 5` gives 1014 pairs, `step = 2.5` gives 2010. A `step` outside
/// [[`MIN_STEP`], [`MAX_STEP`]] degrees (or not a number) is an error: the pattern grows as
/// 1 / step, and at [`MIN_STEP`] already holds about 50,000 pairs.
pub fn gonio_pattern(step: f64) -> Result<Vec<[f64; 4]>, FitError> {
    if !(MIN_STEP..=MAX_STEP).contains(&step) {
        return Err(FitError::Setup(format!(
            "--step: expected an angle in [{MIN_STEP}, {MAX_STEP}] degrees, got {}",
            number(step)
        )));
    }
    let mut out = Vec::new();
    let count = |range: f64| (range / step).floor() as i64;
    for phi_i in [0.0, 45.0, 90.0] {
        for theta_i in [0.0, 15.0, 30.0, 45.0, 60.0, 75.0] {
            for k in -count(MAX_THETA)..=count(MAX_THETA) {
                let t = k as f64 * step;
                let phi_o = if t < 0.0 { phi_i } else { phi_i + 180.0 };
                out.push([theta_i, phi_i, t.abs(), phi_o]);
            }
        }
    }
    let azimuth_step = 3.0 * step;
    for phi_i in [0.0, 90.0] {
        for theta_i in [30.0, 60.0] {
            for theta_o in [20.0, 40.0, 60.0, 80.0] {
                for k in 0..count(360.0 / 3.0) {
                    out.push([theta_i, phi_i, theta_o, k as f64 * azimuth_step]);
                }
            }
        }
    }
    Ok(out)
}

/// The largest `noise` of [`synthesize`]: a relative standard deviation of 100%. Beyond
/// it most values change sign, and far beyond it they overflow.
pub const MAX_NOISE: f64 = 1.0;

/// Measurements of `params` at `pattern`, each value times `1 + noise z` with z standard
/// normal (multiplicative noise, one z per channel, `noise` in [0, [`MAX_NOISE`]]),
/// seeded. The result passes [`Dataset::validate`], so its CSV reads back.
pub fn synthesize(
    params: &FabricParams,
    pattern: &[[f64; 4]],
    quantity: Quantity,
    noise: f64,
    seed: u64,
) -> Result<Dataset, FitError> {
    if !(0.0..=MAX_NOISE).contains(&noise) {
        return Err(FitError::Setup(format!(
            "--noise: expected a relative standard deviation in [0, {MAX_NOISE}], got {}",
            number(noise)
        )));
    }
    let fabric = Fabric::new(params.clone())?;
    let mut data = Dataset {
        points: pattern
            .iter()
            .map(|&a| Measurement::new(a, [0.0; 3]))
            .collect(),
        quantity,
    };
    let values = evaluate(&fabric, &data);
    let mut rng = Pcg32::new(seed);
    for (p, v) in data.points.iter_mut().zip(values) {
        for c in 0..3 {
            p.value[c] = v.rgb[c] * (1.0 + noise * standard_normal(&mut rng));
        }
    }
    // What is returned can be written and read back (a pattern at grazing light with the
    // conventional quantity, say, is not).
    data.validate()?;
    Ok(data)
}

/// A standard normal variate (Box-Muller, one of the pair).
pub fn standard_normal(rng: &mut Pcg32) -> f64 {
    let u1 = 1.0 - rng.next_f64(); // (0, 1]
    let u2 = rng.next_f64();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
