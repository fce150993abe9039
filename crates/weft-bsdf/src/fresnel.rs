//! Dielectric Fresnel reflectance, exact and Schlick (spec section 2.1).

use crate::params::FresnelMode;

/// Exact unpolarised Fresnel reflectance of a dielectric of relative index `eta` > 1 for
/// light arriving from outside at incidence cosine `cos_i` in [0, 1]. `fr_exact(eta, 0) = 1`.
#[inline]
pub fn fr_exact(eta: f32, cos_i: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    // Snell: sin_t = sin_i / eta; real for eta > 1.
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Schlick's approximation with `F0 = ((eta - 1) / (eta + 1))^2`.
#[inline]
pub fn fr_schlick(eta: f32, cos_i: f32) -> f32 {
    let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
    let m = 1.0 - cos_i.clamp(0.0, 1.0);
    let m2 = m * m;
    f0 + (1.0 - f0) * m2 * m2 * m
}

/// `F_r(eta, c)` in the chosen mode; an infinite `eta` reflects everything.
#[inline]
pub fn fr(mode: FresnelMode, eta: f32, cos_i: f32) -> f32 {
    if !eta.is_finite() {
        return 1.0;
    }
    match mode {
        FresnelMode::Exact => fr_exact(eta, cos_i),
        FresnelMode::Schlick => fr_schlick(eta, cos_i),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_matches_closed_form() {
        // At normal incidence both polarisations give ((eta - 1) / (eta + 1))^2.
        for eta in [1.33f32, 1.5, 2.4] {
            let want = ((eta - 1.0) / (eta + 1.0)).powi(2);
            assert!((fr_exact(eta, 1.0) - want).abs() < 1e-7);
            assert!((fr_schlick(eta, 1.0) - want).abs() < 1e-7);
        }
    }

    #[test]
    fn grazing_incidence_reflects_everything() {
        assert_eq!(fr_exact(1.5, 0.0), 1.0);
        assert_eq!(fr_schlick(1.5, 0.0), 1.0);
        assert_eq!(fr(FresnelMode::Exact, f32::INFINITY, 0.7), 1.0);
    }

    #[test]
    fn brewster_angle_zeroes_p_polarisation() {
        // At Brewster's angle tan(theta_B) = eta, r_p = 0 and F = r_s^2 / 2, with
        // r_s = (cos_i - eta cos_t) / (cos_i + eta cos_t), cos_t = sin_i (theta_t = 90 - theta_B).
        let eta = 1.5f64;
        let theta_b = eta.atan();
        let (ci, ct) = (theta_b.cos(), theta_b.sin());
        let rs = (ci - eta * ct) / (ci + eta * ct);
        let want = 0.5 * rs * rs;
        let got = fr_exact(eta as f32, ci as f32) as f64;
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    }

    #[test]
    fn monotone_in_incidence() {
        let mut last = fr_exact(1.46, 1.0);
        for k in (0..100).rev() {
            let f = fr_exact(1.46, k as f32 / 100.0);
            assert!(f >= last - 1e-6, "F_r must grow towards grazing");
            last = f;
        }
    }
}
