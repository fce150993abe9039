//! Fresnel reflectance: dielectrics (exact and Schlick, spec section 2.1; from either
//! side, with total internal reflection), conductors (complex index) and the hemispherical
//! average of a dielectric's reflectance.
//!
//! Every function takes the relative index first and the incidence cosine second, as the
//! spec writes `F_r(eta, c)`.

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

/// Exact unpolarised reflectance of a dielectric interface of relative index `eta`
/// (inside over outside) from either side: `cos_i` is signed, negative when the light
/// arrives from inside, where the index is `1 / eta` and total internal reflection gives 1.
#[inline]
pub fn fr_dielectric(eta: f32, cos_i: f32) -> f32 {
    let (eta, cos_i) = if cos_i < 0.0 {
        (1.0 / eta, -cos_i)
    } else {
        (eta, cos_i)
    };
    let cos_i = cos_i.min(1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    fr_exact(eta, cos_i)
}

/// Fresnel reflectance of a conductor with complex index `eta + i k` at incidence cosine
/// `cos_i` (clamped to [0, 1]; pbrt-v4's `FrComplex`).
#[inline]
pub fn fr_complex(eta: f32, k: f32, cos_i: f32) -> f32 {
    #[derive(Clone, Copy)]
    struct C(f32, f32);
    let add = |a: C, b: C| C(a.0 + b.0, a.1 + b.1);
    let sub = |a: C, b: C| C(a.0 - b.0, a.1 - b.1);
    let mul = |a: C, b: C| C(a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: C, b: C| {
        let s = 1.0 / (b.0 * b.0 + b.1 * b.1);
        C((a.0 * b.0 + a.1 * b.1) * s, (a.1 * b.0 - a.0 * b.1) * s)
    };
    let sqrt = |z: C| {
        let n = (z.0 * z.0 + z.1 * z.1).sqrt();
        if n == 0.0 {
            return C(0.0, 0.0);
        }
        let t1 = (0.5 * (n + z.0.abs())).sqrt();
        let t2 = 0.5 * z.1 / t1;
        if z.0 >= 0.0 {
            C(t1, t2)
        } else {
            C(t2.abs(), t1.copysign(z.1))
        }
    };
    let norm = |z: C| z.0 * z.0 + z.1 * z.1;
    let cos_i = cos_i.clamp(0.0, 1.0);
    let e = C(eta, k);
    let ci = C(cos_i, 0.0);
    let sin2_i = C(1.0 - cos_i * cos_i, 0.0);
    let sin2_t = div(sin2_i, mul(e, e));
    let cos_t = sqrt(sub(C(1.0, 0.0), sin2_t));
    let r_parl = div(sub(mul(e, ci), cos_t), add(mul(e, ci), cos_t));
    let r_perp = div(sub(ci, mul(e, cos_t)), add(ci, mul(e, cos_t)));
    0.5 * (norm(r_parl) + norm(r_perp))
}

/// `2 * integral_0^1 F(mu) mu dmu`: the cosine-weighted hemispherical average of the
/// dielectric reflectance for light arriving from the side whose relative index is `eta`
/// (< 1 from inside a denser coat, where total internal reflection counts as 1).
pub fn fr_diffuse_reflectance(eta: f32) -> f32 {
    const N: u32 = 4096;
    let sum: f64 = (0..N)
        .map(|k| {
            let mu = (f64::from(k) + 0.5) / f64::from(N);
            2.0 * mu * f64::from(fr_dielectric(eta, mu as f32))
        })
        .sum();
    (sum / f64::from(N)) as f32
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

    /// The textbook two-sided formula, written out: `fr_dielectric` must give its bits.
    fn two_sided_reference(cos_i: f32, eta: f32) -> f32 {
        let (cos_i, eta) = if cos_i < 0.0 {
            (-cos_i, 1.0 / eta)
        } else {
            (cos_i, eta)
        };
        let cos_i = cos_i.min(1.0);
        let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
        let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
        let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
        0.5 * (r_parl * r_parl + r_perp * r_perp)
    }

    #[test]
    fn dielectric_from_both_sides_is_the_exact_formula_bit_for_bit() {
        for eta in [1.0001f32, 1.33, 1.5, 2.4, 1.0 / 1.5, 0.5, f32::NAN] {
            for k in -2000..=2000 {
                let c = k as f32 / 2000.0;
                for c in [c, -0.0, 0.0, f32::NAN, 1.5] {
                    let (a, b) = (fr_dielectric(eta, c), two_sided_reference(c, eta));
                    assert_eq!(a.to_bits(), b.to_bits(), "eta {eta} cos {c}: {a} vs {b}");
                }
            }
        }
        // Total internal reflection from inside a denser medium.
        assert_eq!(fr_dielectric(1.5, -0.1), 1.0);
        assert!((fr_dielectric(1.5, 1.0) - 0.04).abs() < 1e-3);
    }

    #[test]
    fn conductor_limits() {
        // A conductor with k = 0 is a dielectric.
        let c = fr_complex(1.5, 0.0, 0.7);
        assert!((c - fr_dielectric(1.5, 0.7)).abs() < 1e-4);
        let gold = fr_complex(0.2, 3.0, 1.0);
        assert!(gold > 0.9 && gold < 1.0);
    }

    #[test]
    fn diffuse_reflectance_of_glass() {
        // The internal diffuse reflectance of eta = 1.5 is about 0.596 (known value), the
        // external one 0.092; their transmittances obey (1 - ext) = eta^2 (1 - int).
        let (int, ext) = (
            fr_diffuse_reflectance(1.0 / 1.5),
            fr_diffuse_reflectance(1.5),
        );
        assert!(
            (int - 0.596).abs() < 0.002 && (ext - 0.092).abs() < 0.002,
            "{int} {ext}"
        );
        assert!(((1.0 - ext) - 2.25 * (1.0 - int)).abs() < 1e-3);
    }
}
