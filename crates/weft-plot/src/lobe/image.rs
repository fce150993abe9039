//! The sampled lobe: F on a square grid of cells over the projected hemisphere.

use super::view::{Channel, Fixed, Projection};
use crate::PlotError;
use weft_bsdf::{Fabric, Rgb};

/// F over the hemisphere on a square grid of `resolution x resolution` cells covering the
/// unit disc of a [`Projection`]; cells whose centre lies outside the disc are empty.
#[derive(Debug, Clone)]
pub struct LobeImage {
    /// Cells along each side.
    pub resolution: u32,
    /// The projection.
    pub projection: Projection,
    /// The fixed direction.
    pub fixed: Fixed,
    /// Row-major values; row 0 at the top (`+v`), column 0 at the left (`-u`). Cells
    /// outside the disc hold `None`.
    pub values: Vec<Option<Rgb>>,
}

impl LobeImage {
    /// The largest resolution accepted.
    pub const MAX_RESOLUTION: u32 = 4096;

    /// Evaluates `fabric` at every cell centre.
    pub fn compute(
        fabric: &Fabric,
        fixed: Fixed,
        projection: Projection,
        resolution: u32,
    ) -> Result<LobeImage, PlotError> {
        check_resolution(resolution)?;
        let d = fixed.direction();
        if !(d.is_finite() && d.z >= 0.0 && (d.length() - 1.0).abs() < 1e-4) {
            return Err(PlotError::invalid(
                "direction",
                format!("the fixed direction must be a unit vector with z >= 0, got {d}"),
            ));
        }
        let n = resolution as usize;
        let mut values = Vec::with_capacity(n * n);
        for iy in 0..resolution {
            for ix in 0..resolution {
                values.push(
                    cell_centre(resolution, ix, iy)
                        .map(|(x, y)| fixed.eval(fabric, projection.direction(x, y).0)),
                );
            }
        }
        Ok(LobeImage {
            resolution,
            projection,
            fixed,
            values,
        })
    }

    /// The solid angle of cell `(ix, iy)` by the midpoint rule, 0 outside the disc.
    pub fn cell_solid_angle(&self, ix: u32, iy: u32) -> f64 {
        let side = 2.0 / f64::from(self.resolution);
        cell_centre(self.resolution, ix, iy)
            .map(|(x, y)| self.projection.direction(x, y).1 * side * side)
            .unwrap_or(0.0)
    }

    /// The integral of the image over the hemisphere by the midpoint rule, per channel.
    ///
    /// For [`Fixed::Wo`] this is the directional albedo `rho(wo)`.
    pub fn integral(&self) -> [f64; 3] {
        let mut sum = [0.0f64; 3];
        for iy in 0..self.resolution {
            for ix in 0..self.resolution {
                if let Some(v) = self.values[(iy * self.resolution + ix) as usize] {
                    let omega = self.cell_solid_angle(ix, iy);
                    let v = v.as_dvec3();
                    sum[0] += v.x * omega;
                    sum[1] += v.y * omega;
                    sum[2] += v.z * omega;
                }
            }
        }
        sum
    }

    /// The largest value of `channel` over the image.
    pub fn max(&self, channel: Channel) -> f64 {
        self.values
            .iter()
            .flatten()
            .map(|&v| channel.of(v))
            .fold(0.0, f64::max)
    }
}

/// A tick label with about three significant digits.
pub(crate) fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".to_owned();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return format!("{v:.1e}");
    }
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// The disc coordinates of the centre of cell `(ix, iy)`, or `None` outside the disc.
fn cell_centre(resolution: u32, ix: u32, iy: u32) -> Option<(f64, f64)> {
    let side = 2.0 / f64::from(resolution);
    let x = -1.0 + (f64::from(ix) + 0.5) * side;
    let y = 1.0 - (f64::from(iy) + 0.5) * side;
    (x * x + y * y < 1.0).then_some((x, y))
}

pub(super) fn check_resolution(resolution: u32) -> Result<(), PlotError> {
    if (1..=LobeImage::MAX_RESOLUTION).contains(&resolution) {
        Ok(())
    } else {
        Err(PlotError::invalid(
            "resolution",
            format!(
                "expected 1 to {} cells across the image, got {resolution}",
                LobeImage::MAX_RESOLUTION
            ),
        ))
    }
}
