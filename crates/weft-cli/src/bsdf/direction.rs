//! Directions read from text: numbers checked to be finite, vectors normalised in f64.

use anyhow::{Context, Result, bail};
use weft_bsdf::Vec3;

/// `x,y,z` as a unit vector.
pub fn parse_vector(text: &str) -> Result<Vec3> {
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    if fields.len() != 3 {
        bail!(
            "expected three numbers x,y,z, got {} field(s)",
            fields.len()
        );
    }
    let mut v = [0.0f64; 3];
    for (k, field) in fields.iter().enumerate() {
        v[k] = parse_number(field)
            .map_err(|problem| anyhow::anyhow!("component {}: {problem}", ["x", "y", "z"][k]))?;
    }
    normalise(v).context("the zero vector is not a direction")
}

/// A finite number, or why `field` is not one.
pub fn parse_number(field: &str) -> Result<f64, String> {
    let value: f64 = field
        .parse()
        .map_err(|_| format!("'{field}' is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("'{field}' is not finite; expected a finite number"))
    }
}

/// `v / |v|` in f64, rounded to f32 (weft-core's rule, shared with the Python package).
pub use weft_bsdf::normalize_f64 as normalise;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_handles_extreme_scales() {
        let v = normalise([3e300, 0.0, 4e300]).unwrap();
        assert_eq!((v.x, v.y, v.z), (0.6, 0.0, 0.8));
        let v = normalise([0.0, -5e-320, 0.0]).unwrap();
        assert_eq!((v.x, v.y, v.z), (0.0, -1.0, 0.0));
        assert!(normalise([0.0, -0.0, 0.0]).is_none());
    }

    #[test]
    fn vectors_parse_and_normalise() {
        let v = parse_vector("3, 0, 4").unwrap();
        assert_eq!((v.x, v.y, v.z), (0.6, 0.0, 0.8));
        assert!(parse_vector("1,2").is_err());
        assert!(parse_vector("0,0,0").is_err());
        assert!(format!("{:#}", parse_vector("1,y,2").unwrap_err()).contains("component y"));
    }
}
