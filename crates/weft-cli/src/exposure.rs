//! `--exposure STOPS` of `weft render` and `weft merge`: a finite number of stops in a range
//! that can give a visible image. NaN, infinities and huge values used to be accepted and
//! gave a black PNG.

/// The largest exposure, in stops either way: 2^64 scales any radiance weft can store past
/// white or below the PNG's last step.
pub const MAX_STOPS: f32 = 64.0;

/// Parses `--exposure`: a finite number of stops in [-MAX_STOPS, MAX_STOPS].
pub fn parse_exposure(s: &str) -> Result<f32, String> {
    let stops: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected a number of stops, got '{s}'"))?;
    if !stops.is_finite() || stops.abs() > MAX_STOPS {
        return Err(format!(
            "expected a finite number of stops from -{MAX_STOPS} to {MAX_STOPS}, got '{s}'"
        ));
    }
    Ok(stops)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposures_are_finite_and_bounded() {
        assert_eq!(parse_exposure("0"), Ok(0.0));
        assert_eq!(parse_exposure("-2.5"), Ok(-2.5));
        assert_eq!(parse_exposure("64"), Ok(64.0));
        for bad in ["nan", "NaN", "inf", "-inf", "1e30", "64.5", "-65", "x", ""] {
            assert!(parse_exposure(bad).is_err(), "{bad} accepted");
        }
    }
}
