//! Measurement files: one BSDF measurement per row, angles in degrees (docs/fitting.md).
//!
//! ```text
//! # comment lines start with '#'
//! theta_i,phi_i,theta_o,phi_o,r,g,b[,weight]
//! 30,0,30,180,0.52,0.61,0.70
//! ```
//!
//! Polar angles `theta` are measured from the normal `n`, in [0, 90]; azimuths `phi` from
//! the warp direction `u` towards the weft direction `v`, in [-360, 360]. The values are the
//! conventional BSDF f in 1/sr ([`Quantity::Conventional`], what gonioreflectometers
//! report) or the projected F = f cos(theta_i) ([`Quantity::Projected`]).
//!
//! Reading is in `csv.rs`; the checks of one row ([`check_row`]) are shared by the reader
//! and [`Dataset::validate`].

use crate::FitError;
use crate::quote::number;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use weft_bsdf::Vec3;

/// The columns every measurement file starts with, in this order.
pub const COLUMNS: [&str; 7] = ["theta_i", "phi_i", "theta_o", "phi_o", "r", "g", "b"];

/// The columns and the optional weight column.
pub(crate) const FIELDS: [&str; 8] = [
    "theta_i", "phi_i", "theta_o", "phi_o", "r", "g", "b", "weight",
];

/// The largest magnitude of a measured value: far beyond any BSDF a gonioreflectometer
/// reports (a mirror seen through a 0.1 degree aperture is about 1e6 /sr), and small
/// enough that no sum of squared residuals over [`crate::MAX_FILE_BYTES`] of rows can
/// overflow.
pub const MAX_VALUE: f64 = 1e12;

/// Which BSDF value a measurement file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Quantity {
    /// The conventional BSDF `f = F / cos(theta_i)`, in 1/sr.
    #[default]
    Conventional,
    /// The projected BSDF `F` of spec section 4 (f times cos(theta_i)).
    Projected,
}

/// One measured direction pair and its RGB value.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// `[theta_i, phi_i, theta_o, phi_o]` in degrees, as read.
    pub angles: [f64; 4],
    /// Unit direction towards the light in the local frame (u, v, n).
    pub wi: Vec3,
    /// Unit direction towards the viewer in the local frame.
    pub wo: Vec3,
    /// Measured linear RGB value, in the file's [`Quantity`].
    pub value: [f64; 3],
    /// Weight of the row in the fit, finite and >= 0 (1 when the file has no weight
    /// column); only ratios of weights matter ([`Dataset::relative_weights`]).
    pub weight: f64,
}

impl Measurement {
    /// A measurement at the given angles (degrees) with weight 1.
    pub fn new(angles: [f64; 4], value: [f64; 3]) -> Measurement {
        Measurement {
            angles,
            wi: direction(angles[0], angles[1]),
            wo: direction(angles[2], angles[3]),
            value,
            weight: 1.0,
        }
    }
}

/// A set of measurements of one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The rows, in file order.
    pub points: Vec<Measurement>,
    /// What the values are.
    pub quantity: Quantity,
}

/// The unit direction at polar angle `theta` and azimuth `phi` (degrees) in the (u, v, n) frame.
pub fn direction(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (st, ct) = theta_deg.to_radians().sin_cos();
    let (sp, cp) = phi_deg.to_radians().sin_cos();
    Vec3::new((st * cp) as f32, (st * sp) as f32, ct as f32)
}

impl Dataset {
    /// Checks what [`Dataset::read`] checks of every row, for a data set built in memory:
    /// angles in range, values finite and of magnitude at most [`MAX_VALUE`], weights
    /// finite and >= 0, at least one of them > 0.
    pub fn validate(&self) -> Result<(), FitError> {
        if self.points.is_empty() {
            return Err(FitError::Setup(
                "the data set has no measurements".to_owned(),
            ));
        }
        for (i, p) in self.points.iter().enumerate() {
            let a = p.angles;
            let v = [
                a[0], a[1], a[2], a[3], p.value[0], p.value[1], p.value[2], p.weight,
            ];
            check_row(&v, self.quantity).map_err(|(_, problem)| {
                FitError::Setup(format!("measurement {}: {problem}", i + 1))
            })?;
        }
        if self.points.iter().all(|p| p.weight == 0.0) {
            return Err(FitError::Setup(
                "every measurement has weight 0; nothing to fit".to_owned(),
            ));
        }
        Ok(())
    }

    /// The weights divided by the largest one, so each is in [0, 1]: only their ratios
    /// matter, and no weighted sum over the data can overflow whatever the file's scale
    /// (1e308 or 5e-324 for every row is weight 1 for every row).
    pub fn relative_weights(&self) -> Vec<f64> {
        let largest = self.points.iter().map(|p| p.weight).fold(0.0, f64::max);
        self.points
            .iter()
            .map(|p| {
                if largest > 0.0 {
                    p.weight / largest
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The file text: a comment block, the header and one row per measurement
    /// (values with 9 significant digits, so a round trip keeps f32 precision).
    pub fn to_csv(&self, comment: &str) -> String {
        let mut out = String::new();
        for line in comment.lines() {
            let _ = writeln!(out, "# {line}");
        }
        let has_weight = self.points.iter().any(|p| p.weight != 1.0);
        out.push_str(&COLUMNS.join(","));
        out.push_str(if has_weight { ",weight\n" } else { "\n" });
        for p in &self.points {
            let a = p.angles;
            let _ = write!(out, "{},{},{},{}", a[0], a[1], a[2], a[3]);
            for v in p.value {
                let _ = write!(out, ",{v:.9e}");
            }
            if has_weight {
                let _ = write!(out, ",{}", p.weight);
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`Dataset::to_csv`] to `path`.
    pub fn save(&self, path: &Path, comment: &str) -> Result<(), FitError> {
        std::fs::write(path, self.to_csv(comment)).map_err(|source| FitError::Io {
            path: PathBuf::from(path),
            action: "write the measurement file",
            source,
        })
    }
}

/// Checks one row's finite numbers `[theta_i, phi_i, theta_o, phi_o, r, g, b, weight]`:
/// the index of the field at fault and what was expected.
pub(crate) fn check_row(v: &[f64; 8], quantity: Quantity) -> Result<(), (usize, String)> {
    for (k, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err((
                k,
                format!(
                    "{}: expected a finite number, got {}",
                    FIELDS[k],
                    number(*x)
                ),
            ));
        }
    }
    for k in [0, 2] {
        if !(0.0..=90.0).contains(&v[k]) {
            return Err((
                k,
                format!(
                    "{}: expected a polar angle in [0, 90] degrees, got {}",
                    FIELDS[k],
                    number(v[k])
                ),
            ));
        }
    }
    for k in [1, 3] {
        if !(-360.0..=360.0).contains(&v[k]) {
            return Err((
                k,
                format!(
                    "{}: expected an azimuth in [-360, 360] degrees, got {}",
                    FIELDS[k],
                    number(v[k])
                ),
            ));
        }
    }
    if quantity == Quantity::Conventional && v[0] >= 90.0 {
        return Err((
            0,
            "theta_i: the conventional BSDF f = F / cos(theta_i) is undefined at 90 degrees; \
             drop the row or give F with --quantity projected"
                .to_owned(),
        ));
    }
    for k in 4..7 {
        if v[k].abs() > MAX_VALUE {
            return Err((
                k,
                format!(
                    "{}: expected a value of magnitude at most {MAX_VALUE:e}, got {:e}",
                    FIELDS[k], v[k]
                ),
            ));
        }
    }
    if v[7] < 0.0 {
        return Err((
            7,
            format!("weight: expected a value >= 0, got {}", number(v[7])),
        ));
    }
    Ok(())
}
