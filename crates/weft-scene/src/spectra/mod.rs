//! Spectra to linear sRGB as Mitsuba 3's `*_rgb` variants convert them when they read a
//! scene: a piecewise-linear spectrum (`wavelength:value` pairs) is integrated against the
//! CIE 1931 matching functions ([`cie1931`], linearly interpolated at 5 nm) with 1000
//! samples from 360 to 830 nm (zero outside the given wavelengths), scaled so a flat
//! spectrum of 1 has Y = 1, and taken to linear sRGB by the XYZ-to-sRGB matrix. A
//! reflectance is weighted by the D65 illuminant (so a flat reflectance of 1 is white) and
//! clamped to [0, 1]; an emission is not weighted and only clamped to >= 0. A uniform
//! emission spectrum of value c is c times the sRGB colour of XYZ (1, 1, 1), as Mitsuba 3.9
//! does ([`uniform_emission`]).

pub mod cie1931;

use glam::Vec3;

/// Samples of the integration, as Mitsuba takes them.
const STEPS: usize = 1000;

/// Linear sRGB from CIE XYZ (D65 white), Mitsuba's matrix (rows).
const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [3.240479, -1.53715, -0.498535],
    [-0.969256, 1.875991, 0.041556],
    [0.055648, -0.204043, 1.057311],
];

/// The D65 illuminant (normalised as Mitsuba's) at `w` nm, linear between the samples.
pub fn d65(w: f64) -> f64 {
    if !(cie1931::MIN..=cie1931::MAX).contains(&w) {
        return 0.0;
    }
    let t = (w - cie1931::MIN) / 5.0;
    let i = (t.floor() as usize).min(cie1931::D65.len() - 2);
    let f = t - i as f64;
    cie1931::D65[i] * (1.0 - f) + cie1931::D65[i + 1] * f
}

/// The linear sRGB of a uniform emission spectrum of value `c`: c times the sRGB of
/// XYZ (1, 1, 1), a slightly purple white (sRGB's white point is D65, not E).
pub fn uniform_emission(c: f32) -> Vec3 {
    let rgb = XYZ_TO_SRGB.map(|row| row[0] + row[1] + row[2]);
    Vec3::new(rgb[0] as f32, rgb[1] as f32, rgb[2] as f32) * c
}

/// The matching functions (x-bar, y-bar, z-bar) at `w` nm, linear between the 5 nm
/// samples, zero outside 360 ..= 830 nm.
pub fn cie1931_xyz(w: f64) -> [f64; 3] {
    if !(cie1931::MIN..=cie1931::MAX).contains(&w) {
        return [0.0; 3];
    }
    let t = (w - cie1931::MIN) / 5.0;
    let i = (t.floor() as usize).min(cie1931::XYZ.len() - 2);
    let f = t - i as f64;
    let (a, b) = (cie1931::XYZ[i], cie1931::XYZ[i + 1]);
    [0, 1, 2].map(|k| a[k] * (1.0 - f) + b[k] * f)
}

/// The colour of a spectrum, and whether it had to be clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Converted {
    /// Linear sRGB.
    pub rgb: Vec3,
    /// Whether the colour lay outside the allowed range and was clamped into it.
    pub clamped: bool,
}

/// Linear sRGB of the piecewise-linear spectrum through (`wavelengths[i]`, `values[i]`):
/// `wavelengths` strictly increasing, at least two. A reflectance (`reflectance` true) is
/// weighted by D65 and clamped to [0, 1]; an emission only has negative channels clamped.
pub fn spectrum_list_to_srgb(wavelengths: &[f64], values: &[f64], reflectance: bool) -> Converted {
    assert!(wavelengths.len() >= 2 && wavelengths.len() == values.len());
    let (first, last) = (wavelengths[0], wavelengths[wavelengths.len() - 1]);
    integrate(reflectance, |w| {
        if w < first || w > last {
            return None;
        }
        // The interval [w0, w1] holding w (the last one for w = last).
        let j = wavelengths
            .partition_point(|&x| x <= w)
            .clamp(1, wavelengths.len() - 1)
            - 1;
        let (w0, w1, v0, v1) = (wavelengths[j], wavelengths[j + 1], values[j], values[j + 1]);
        Some(((w - w1) * v0 + (w0 - w) * v1) / (w0 - w1))
    })
}

/// The 1000-sample integral of the spectrum `value` (None: zero there) against the
/// matching functions, to linear sRGB, weighted and clamped as a reflectance or not.
fn integrate(reflectance: bool, value: impl Fn(f64) -> Option<f64>) -> Converted {
    let bounded = reflectance;
    let mut xyz = [0.0f64; 3];
    for i in 0..STEPS {
        let w = cie1931::MIN + (i as f64 / (STEPS - 1) as f64) * (cie1931::MAX - cie1931::MIN);
        let Some(v) = value(w) else { continue };
        let c = cie1931_xyz(w);
        let weight = if reflectance { d65(w) } else { 1.0 };
        for k in 0..3 {
            xyz[k] += c[k] * cie1931::Y_NORMALIZATION * v * weight;
        }
    }
    let scale = (cie1931::MAX - cie1931::MIN) / STEPS as f64;
    let xyz = xyz.map(|x| x * scale);
    let rgb = XYZ_TO_SRGB.map(|row| row[0] * xyz[0] + row[1] * xyz[1] + row[2] * xyz[2]);
    let rgb = Vec3::new(rgb[0] as f32, rgb[1] as f32, rgb[2] as f32);
    let clamped_rgb = if bounded {
        rgb.clamp(Vec3::ZERO, Vec3::ONE)
    } else {
        rgb.max(Vec3::ZERO)
    };
    Converted {
        rgb: clamped_rgb,
        clamped: clamped_rgb != rgb,
    }
}

/// Planck's law at `w` nm for `kelvin`, in W m^-2 sr^-1 nm^-1, with the constants
/// Mitsuba 3's `blackbody` plugin uses.
pub fn planck(w: f64, kelvin: f64) -> f64 {
    const C: f64 = 2.997_924_58e8;
    const H: f64 = 6.626_070_04e-34;
    const K: f64 = 1.380_648_52e-23;
    let l = w * 1e-9;
    1e-9 * 2.0 * H * C * C / (l.powi(5) * ((H * C / (K * l * kelvin)).exp() - 1.0))
}

/// Linear sRGB of a `<spectrum type="blackbody">` emission at `kelvin`: Planck's law over
/// 360 ..= 830 nm integrated as an emission spectrum. Mitsuba 3's RGB variants load such a
/// spectrum but refuse to evaluate it; this is the colour its spectral variants converge to.
pub fn blackbody_to_srgb(kelvin: f64) -> Converted {
    integrate(false, |w| Some(planck(w, kelvin)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sum the integration takes, written out by hand for a spectrum that is `value`
    /// on [lo, hi] nm: the matching functions at the sample wavelengths inside it, times
    /// the step (830 - 360) / 1000 nm and the Y normalisation.
    fn flat_xyz(lo: f64, hi: f64, value: f64) -> [f64; 3] {
        let mut s = [0.0; 3];
        for i in 0..1000 {
            let w = 360.0 + 470.0 * i as f64 / 999.0;
            if (lo..=hi).contains(&w) {
                let c = cie1931_xyz(w);
                (0..3).for_each(|k| s[k] += c[k]);
            }
        }
        s.map(|x| x * 0.47 * cie1931::Y_NORMALIZATION * value)
    }

    #[test]
    fn a_flat_spectrum_over_the_visible_range_is_white_of_equal_energy() {
        // Flat 1 over 360..830 nm: Y = 1 up to the sampling (the table's own normalisation),
        // and the colour of illuminant E in sRGB: (1.2049, 0.9482, 0.9093), the values
        // Mitsuba 3.9's spectrum_list_to_srgb prints for it.
        let c = spectrum_list_to_srgb(&[360.0, 830.0], &[1.0, 1.0], false);
        let y = flat_xyz(360.0, 830.0, 1.0)[1];
        assert!((y - 1.0).abs() < 2e-3, "{y}");
        assert!(
            (c.rgb - Vec3::new(1.204_88, 0.948_229, 0.909_267))
                .abs()
                .max_element()
                < 1e-4,
            "{c:?}"
        );
        assert!(!c.clamped);
        // As a reflectance it is weighted by D65, whose sRGB is white: Mitsuba 3.9 gives
        // (0.998983, 0.998872, 0.998802).
        let r = spectrum_list_to_srgb(&[360.0, 830.0], &[1.0, 1.0], true);
        assert!(
            (r.rgb - Vec3::splat(0.9989)).abs().max_element() < 2e-4,
            "{r:?}"
        );
        assert!(!r.clamped);
        // A uniform emission of 1 is the sRGB of XYZ (1, 1, 1), Mitsuba's (1.20479, 0.948291, 0.908916).
        let u = uniform_emission(1.0);
        assert!(
            (u - Vec3::new(1.204_79, 0.948_291, 0.908_916))
                .abs()
                .max_element()
                < 1e-5,
            "{u}"
        );
    }

    #[test]
    fn a_peaked_spectrum_is_the_matching_functions_at_its_peak() {
        // A triangle of height 5 from 500 to 520 nm: its samples (every 0.47 nm) add up to
        // the matching functions near 510 nm times the triangle's area (50 nm); by hand,
        // x-bar(510) = 0.0093, y-bar(510) = 0.5030, z-bar(510) = 0.1582 (CIE 1931 table),
        // so XYZ ~ 50 * (0.0093, 0.503, 0.1582) / 106.857.
        let c = spectrum_list_to_srgb(&[500.0, 510.0, 520.0], &[0.0, 5.0, 0.0], false);
        let n = 50.0 / 106.857;
        let xyz = [0.0093 * n, 0.503 * n, 0.1582 * n];
        let by_hand = XYZ_TO_SRGB.map(|r| r[0] * xyz[0] + r[1] * xyz[1] + r[2] * xyz[2]);
        // Red is negative (out of gamut) and clamped for an emission; the others agree
        // with the hand value to the curvature of the matching functions over the peak.
        assert!(by_hand[0] < 0.0 && c.rgb.x == 0.0 && c.clamped);
        assert!(
            (c.rgb.y as f64 - by_hand[1]).abs() < 0.01,
            "{c:?} {by_hand:?}"
        );
        assert!(
            (c.rgb.z as f64 - by_hand[2]).abs() < 0.01,
            "{c:?} {by_hand:?}"
        );
        // Mitsuba 3.9 gives (0, 0.441121, 0.0319398) for the same list.
        assert!(
            (c.rgb - Vec3::new(0.0, 0.441_121, 0.031_939_8))
                .abs()
                .max_element()
                < 1e-4
        );
    }

    #[test]
    fn a_blackbody_is_plancks_law_integrated_as_mitsuba_spectral_variants_do() {
        // Planck by hand at 500 nm, 6500 K: hc / (lambda k T) = 1.438777e-2 / 3.25e-3 =
        // 4.42701, exp - 1 = 82.6905; 2hc^2 / lambda^5 = 1.191043e-16 / 3.125e-32 =
        // 3.811338e15 W m^-3 sr^-1, so 4.609e4 per nm (Mitsuba's scalar_spectral: 46097.1).
        assert!((planck(500.0, 6500.0) / 46_097.1 - 1.0).abs() < 1e-4);
        // Mitsuba 3.9 (scalar_spectral blackbody evaluated every nm from 360 to 830, through
        // mi.spectrum_list_to_srgb unbounded): 3000 K (733.109, 349.569, 112.711), 6500 K
        // (43918.5, 41407.1, 43582.7).
        for (t, m) in [
            (3000.0, [733.109, 349.569, 112.711]),
            (6500.0, [43918.5, 41407.1, 43582.7]),
        ] {
            let c = blackbody_to_srgb(t);
            let rel = (c.rgb / Vec3::from(m) - Vec3::ONE).abs().max_element();
            assert!(rel < 1e-3, "{t} K: {c:?}");
            assert!(!c.clamped);
        }
    }
}
