//! Numbers for output: nine significant digits, the precision that reads back to the
//! same f32.

use std::fmt;
use std::io::Write as _;

/// Formats an f32 with 9 significant digits like C's `%.9g` but keeping trailing zeros:
/// fixed notation for decimal exponents -5 to 8, scientific (`1.23456789e-7`) otherwise.
#[derive(Debug, Clone, Copy)]
pub struct Sig9(pub f32);

impl fmt::Display for Sig9 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() {
            return write!(f, "{x}");
        }
        // Round to 9 significant digits first; the exponent after rounding decides the form.
        let mut buf = [0u8; 32];
        let len = {
            let mut cursor = &mut buf[..];
            write!(cursor, "{x:.8e}").map_err(|_| fmt::Error)?;
            32 - cursor.len()
        };
        let scientific = std::str::from_utf8(&buf[..len]).map_err(|_| fmt::Error)?;
        let exponent: i32 = scientific
            .rsplit('e')
            .next()
            .and_then(|e| e.parse().ok())
            .ok_or(fmt::Error)?;
        if (-5..=8).contains(&exponent) {
            let decimals = (8 - exponent) as usize;
            write!(f, "{x:.decimals$}")
        } else {
            f.write_str(scientific)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Sig9;

    fn s(x: f32) -> String {
        Sig9(x).to_string()
    }

    #[test]
    fn nine_significant_digits() {
        assert_eq!(s(0.5), "0.500000000");
        assert_eq!(s(1.0), "1.00000000");
        assert_eq!(s(123.456), "123.456001");
        assert_eq!(s(-0.25), "-0.250000000");
        assert_eq!(s(0.0), "0.00000000");
        // f32(1.5e-7) = 1.50000005305...e-7
        assert_eq!(s(1.5e-7), "1.50000005e-7");
        assert_eq!(s(2.0e9), "2.00000000e9");
    }

    #[test]
    fn the_form_switches_at_decimal_exponents_minus_5_and_9() {
        // Exact f32 values: f32(2e-5) = 1.99999994947...e-5, f32(1e-5) = 9.99999974737...e-6.
        assert_eq!(s(2.0e-5), "0.0000199999995");
        assert_eq!(s(1.0e-5), "9.99999975e-6");
        assert_eq!(s(100_000_000.0), "100000000");
        assert_eq!(s(1.0e9), "1.00000000e9");
    }

    #[test]
    fn reads_back_to_the_same_f32() {
        let mut x = 1.0e-20f32;
        while x < 1.0e20 {
            for y in [x, -x, x * 1.000_000_1] {
                assert_eq!(s(y).parse::<f32>().unwrap(), y, "{}", s(y));
            }
            x *= 1.37;
        }
    }
}
