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
        // Round to 9 significant digits once, in scientific form; the exponent after
        // rounding decides the form, and the fixed form is the same digits with the point
        // moved (so both forms are the same rounded value).
        let mut buf = [0u8; 32];
        let len = {
            let mut cursor = &mut buf[..];
            write!(cursor, "{x:.8e}").map_err(|_| fmt::Error)?;
            32 - cursor.len()
        };
        let scientific = std::str::from_utf8(&buf[..len]).map_err(|_| fmt::Error)?;
        let (mantissa, exponent) = scientific.split_once('e').ok_or(fmt::Error)?;
        let exponent: i32 = exponent.parse().map_err(|_| fmt::Error)?;
        if !(-5..=8).contains(&exponent) {
            return f.write_str(scientific);
        }
        let (sign, mantissa) = match mantissa.strip_prefix('-') {
            Some(m) => ("-", m),
            None => ("", mantissa),
        };
        // "d.dddddddd" -> the nine digits.
        let mut digits = [0u8; 9];
        for (d, c) in digits
            .iter_mut()
            .zip(mantissa.bytes().filter(u8::is_ascii_digit))
        {
            *d = c;
        }
        let digits = std::str::from_utf8(&digits).map_err(|_| fmt::Error)?;
        f.write_str(sign)?;
        if exponent >= 0 {
            let point = exponent as usize + 1;
            f.write_str(&digits[..point])?;
            if point < 9 {
                f.write_str(".")?;
                f.write_str(&digits[point..])?;
            }
            Ok(())
        } else {
            f.write_str("0.")?;
            for _ in 1..-exponent {
                f.write_str("0")?;
            }
            f.write_str(digits)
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
