//! The six fabrics of the paper's Table II, as fixed by spec section 5.

pub(crate) mod keys;

pub use keys::PRESET_KEYS;

use crate::Rgb;
use crate::error::FabricError;
use crate::params::{FabricParams, FresnelMode, Quadrature, ThreadParams};

/// The parameters of the preset named `key`.
#[rustfmt::skip]
pub fn preset(key: &str) -> Result<FabricParams, FabricError> {
    let threads = match key {
        "linen-plain" => {
            let set = thread(1.46, [0.2, 0.8, 1.0], 0.3, 0.3, 12.0, 24.0, 0.33, &[-25.0, 25.0], None);
            [set.clone(), set]
        }
        "silk-crepe-de-chine" => [
            thread(1.345, [1.0, 0.95, 0.05], 0.12, 0.2, 5.0, 10.0, 0.75, &[-35.0, -35.0, 35.0, 35.0], Some(&[1.0, 1.0, 1.0])),
            thread(1.345, [1.0, 0.95, 0.05], 0.16, 0.3, 18.0, 32.0, 0.25, &[0.0], None),
        ],
        "polyester-satin-charmeuse" => [
            thread(
                1.539, [1.0, 0.37, 0.3], 0.035, 0.1, 2.5, 5.0, 0.9,
                &[-32.0, -32.0, -18.0, 0.0, 0.0, 18.0, 32.0, 32.0],
                Some(&[1.33, 0.66, 2.0, 2.0, 2.0, 0.66, 1.33]),
            ),
            thread(1.539, [1.0, 0.37, 0.3], 0.2, 0.7, 30.0, 60.0, 0.1, &[0.0], None),
        ],
        "polyester-satin-charmeuse-back" => [
            thread(
                1.539, [1.0, 0.37, 0.3], 0.035, 0.1, 2.5, 5.0, 0.67,
                &[-30.0, -30.0, 30.0, 30.0, -5.0, -5.0, 5.0, 5.0],
                Some(&[1.33, 1.33, 1.33, 0.0, 0.67, 0.67, 0.67]),
            ),
            thread(1.539, [1.0, 0.37, 0.3], 0.2, 0.7, 30.0, 60.0, 0.33, &[0.0], None),
        ],
        "silk-shot" => [
            thread(1.345, [0.1, 1.0, 0.4], 0.2, 0.1, 4.0, 8.0, 0.86, &[-25.0, -25.0, 25.0, 25.0], Some(&[1.33, 2.67, 1.33])),
            thread(1.345, [1.0, 0.0, 0.1], 0.6, 0.1, 5.0, 10.0, 0.14, &[0.0], None),
        ],
        "velvet" => [
            thread(1.46, [0.05, 0.02, 0.0], 0.3, 0.1, 6.0, 12.0, 0.5, &[-90.0, -50.0], None),
            thread(1.46, [0.05, 0.02, 0.0], 0.3, 0.1, 6.0, 12.0, 0.5, &[-90.0, -55.0, 55.0, 90.0], Some(&[0.5, 0.0, 0.5])),
        ],
        _ => return Err(FabricError::UnknownPreset { key: key.to_owned() }),
    };
    Ok(FabricParams {
        threads,
        gap: Rgb::ZERO,
        quadrature: Quadrature::Midpoint,
        tangent_samples: None,
        fresnel: FresnelMode::Exact,
    })
}

/// One thread set of the table: the albedo is given as colour times scale.
#[allow(clippy::too_many_arguments)]
fn thread(
    eta: f32,
    colour: [f32; 3],
    scale: f32,
    kd: f32,
    gamma_s: f32,
    gamma_v: f32,
    coverage: f32,
    offsets: &[f32],
    lengths: Option<&[f32]>,
) -> ThreadParams {
    ThreadParams {
        eta,
        albedo: Rgb::from_array(colour) * scale,
        kd,
        gamma_s,
        gamma_v,
        coverage,
        offsets: offsets.to_vec(),
        // A table row with one segment and length 1 is the default; keep it explicit
        // only where the table gives lengths.
        lengths: lengths.map(<[f32]>::to_vec),
    }
}
