//! The error function and its inverse in f32, for Beckmann's visible-normal sampler.
//!
//! `erf` goes through the complementary function's Chebyshev-fitted form (Numerical
//! Recipes' `erfcc`, fractional error < 1.2e-7, evaluated in f64); `erfinv` is Giles'
//! single-precision approximation ("Approximating the erfinv function", GPU Computing
//! Gems, 2011), a few ulps over (-1, 1).

/// The error function.
#[inline]
pub fn erf(x: f32) -> f32 {
    let z = f64::from(x).abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    let r = (1.0 - erfc) as f32;
    if x < 0.0 { -r } else { r }
}

/// The inverse error function on (-1, 1) (infinite at +-1).
#[inline]
pub fn erfinv(x: f32) -> f32 {
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        let mut p = 2.810_226_4e-8;
        p = 3.432_739_4e-7 + p * w;
        p = -3.523_387_7e-6 + p * w;
        p = -4.391_506_5e-6 + p * w;
        p = 0.000_218_580_87 + p * w;
        p = -0.001_253_725 + p * w;
        p = -0.004_177_681_6 + p * w;
        p = 0.246_640_73 + p * w;
        1.501_409_4 + p * w
    } else {
        let w = w.sqrt() - 3.0;
        let mut p = -0.000_200_214_26;
        p = 0.000_100_950_56 + p * w;
        p = 0.001_349_343_2 + p * w;
        p = -0.003_673_428_4 + p * w;
        p = 0.005_739_507_7 + p * w;
        p = -0.007_622_461 + p * w;
        p = 0.009_438_870_5 + p * w;
        p = 1.001_674 + p * w;
        2.832_976_8 + p * w
    };
    p * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_matches_hand_values_and_erfinv_inverts_it() {
        // erf(0.5), erf(1), erf(2) to 9 digits (Abramowitz and Stegun, table 7.1).
        for (x, want) in [
            (0.5f32, 0.520_499_9f32),
            (1.0, 0.842_700_8),
            (2.0, 0.995_322_3),
        ] {
            assert!((erf(x) - want).abs() < 2e-7, "erf({x}) = {}", erf(x));
            assert!((erf(-x) + want).abs() < 2e-7);
        }
        for i in -99..=99 {
            let y = i as f32 / 100.0;
            let x = erfinv(y);
            assert!((erf(x) - y).abs() < 1e-6, "erf(erfinv({y})) = {}", erf(x));
        }
    }
}
