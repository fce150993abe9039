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

use crate::FitError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use weft_bsdf::Vec3;

/// The columns every measurement file starts with, in this order.
pub const COLUMNS: [&str; 7] = ["theta_i", "phi_i", "theta_o", "phi_o", "r", "g", "b"];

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
    /// Weight of the row in the fit, finite and >= 0 (1 when the file has no weight column).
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
    /// Reads a measurement file.
    pub fn load(path: &Path, quantity: Quantity) -> Result<Dataset, FitError> {
        let text = std::fs::read_to_string(path).map_err(|source| FitError::Io {
            path: path.to_owned(),
            source,
        })?;
        Dataset::parse(&text, path, quantity)
    }

    /// Parses the text of a measurement file; `path` only names it in errors.
    pub fn parse(text: &str, path: &Path, quantity: Quantity) -> Result<Dataset, FitError> {
        let err = |line: usize, problem: String| FitError::Data {
            path: path.to_owned(),
            line,
            problem,
        };
        let expected = format!(
            "expected the header '{}' with an optional ',weight'",
            COLUMNS.join(",")
        );
        // A spreadsheet's UTF-8 byte order mark is not part of the header.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            return Err(err(
                0,
                format!("the file has no header and no data; {expected}"),
            ));
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let has_weight = match names.as_slice() {
            n if n == COLUMNS => false,
            [head @ .., "weight"] if head == COLUMNS => true,
            _ => return Err(err(header_line, format!("{expected}, got '{header}'"))),
        };
        let columns = if has_weight { 8 } else { 7 };
        let mut points = Vec::new();
        for (line, row) in lines {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            if fields.len() != columns {
                return Err(err(
                    line,
                    format!(
                        "expected {columns} comma-separated values, got {}",
                        fields.len()
                    ),
                ));
            }
            let mut v = [0.0f64; 8];
            for (k, field) in fields.iter().enumerate() {
                let name = if k < 7 { COLUMNS[k] } else { "weight" };
                let x: f64 = field
                    .parse()
                    .map_err(|_| err(line, format!("{name}: expected a number, got '{field}'")))?;
                if !x.is_finite() {
                    return Err(err(
                        line,
                        format!("{name}: expected a finite number, got {x}"),
                    ));
                }
                v[k] = x;
            }
            for k in [0, 2] {
                if !(0.0..=90.0).contains(&v[k]) {
                    return Err(err(
                        line,
                        format!(
                            "{}: expected a polar angle in [0, 90] degrees, got {}",
                            COLUMNS[k], v[k]
                        ),
                    ));
                }
            }
            for k in [1, 3] {
                if !(-360.0..=360.0).contains(&v[k]) {
                    return Err(err(
                        line,
                        format!(
                            "{}: expected an azimuth in [-360, 360] degrees, got {}",
                            COLUMNS[k], v[k]
                        ),
                    ));
                }
            }
            if quantity == Quantity::Conventional && v[0] >= 90.0 {
                return Err(err(
                    line,
                    "theta_i: the conventional BSDF f = F / cos(theta_i) is undefined at 90 degrees; \
                     drop the row or give F with --quantity projected"
                        .to_owned(),
                ));
            }
            let weight = if has_weight { v[7] } else { 1.0 };
            if weight < 0.0 {
                return Err(err(
                    line,
                    format!("weight: expected a value >= 0, got {weight}"),
                ));
            }
            let mut m = Measurement::new([v[0], v[1], v[2], v[3]], [v[4], v[5], v[6]]);
            m.weight = weight;
            points.push(m);
        }
        if points.is_empty() {
            return Err(err(
                header_line,
                "the file has a header but no measurements".to_owned(),
            ));
        }
        if points.iter().all(|p| p.weight == 0.0) {
            return Err(err(0, "every row has weight 0; nothing to fit".to_owned()));
        }
        Ok(Dataset { points, quantity })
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
            source,
        })
    }
}
