//! Colour maps for the lobe images: a perceptually ordered sequential map (viridis) and a
//! diverging map for differences.

use plotters::style::RGBColor;

/// Viridis sampled at ten evenly spaced points.
const VIRIDIS: [[u8; 3]; 10] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x28, 0x78],
    [0x3e, 0x49, 0x89],
    [0x31, 0x68, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x1f, 0x9e, 0x89],
    [0x35, 0xb7, 0x79],
    [0x6e, 0xce, 0x58],
    [0xb5, 0xde, 0x2b],
    [0xfd, 0xe7, 0x25],
];

/// Blue, white, red (after ColorBrewer's RdBu), from -1 to 1.
const DIVERGING: [[u8; 3]; 5] = [
    [0x31, 0x36, 0x95],
    [0x74, 0xad, 0xd1],
    [0xf7, 0xf7, 0xf7],
    [0xf4, 0x6d, 0x43],
    [0xa5, 0x00, 0x26],
];

fn lerp_table(table: &[[u8; 3]], t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (table.len() - 1) as f64;
    let k = (x.floor() as usize).min(table.len() - 2);
    let f = x - k as f64;
    let c = |i: usize| {
        let (a, b) = (f64::from(table[k][i]), f64::from(table[k + 1][i]));
        (a + (b - a) * f).round() as u8
    };
    RGBColor(c(0), c(1), c(2))
}

/// The sequential map at `t` in [0, 1] (clamped; NaN gives the low end).
pub fn sequential(t: f64) -> RGBColor {
    lerp_table(&VIRIDIS, t)
}

/// The diverging map at `t` in [-1, 1] (clamped): blue below 0, white at 0, red above.
pub fn diverging(t: f64) -> RGBColor {
    lerp_table(&DIVERGING, 0.5 * (t + 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle_are_the_table_entries() {
        assert_eq!(sequential(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(sequential(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(sequential(2.0), sequential(1.0));
        assert_eq!(sequential(f64::NAN), sequential(0.0));
        assert_eq!(diverging(0.0), RGBColor(0xf7, 0xf7, 0xf7));
        assert_eq!(diverging(-1.0), RGBColor(0x31, 0x36, 0x95));
        assert_eq!(diverging(1.0), RGBColor(0xa5, 0x00, 0x26));
    }

    #[test]
    fn sequential_brightens_monotonically() {
        // Viridis is ordered by lightness: the sum of channels must not fall.
        let sum = |c: RGBColor| u32::from(c.0) + u32::from(c.1) + u32::from(c.2);
        let mut last = 0;
        for k in 0..=100 {
            let s = sum(sequential(f64::from(k) / 100.0));
            assert!(s + 2 >= last, "step {k}: {s} after {last}");
            last = s;
        }
    }
}
