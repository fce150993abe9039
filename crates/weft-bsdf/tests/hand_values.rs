//! F at configurations worked out by hand from the spec (sections 2 and 4), asserted to
//! 1e-5 relative. Each derivation is in the comment above its test; the expected value is
//! the closed form it ends in, evaluated in f64 without the crate.

mod common;
use common::*;
use weft_bsdf::{Fabric, Rgb, Vec3};

const REL: f64 = 1e-5;

/// Case 1: warp only (a_1 = 1, a_2 = 0), offset 0, wi = wo = n.
///
/// t = u, n_t = n, b = v. Both directions are (t, n_t, b) = (0, 1, 0): theta = 0,
/// cos(phi) = cos(psi) = 1, phi_d = psi_d = 0, so u(0) = 1 and M = P = min(1, 1) = 1.
/// theta_h = theta_d = 0, cos_g = 1: F_r = F0 = ((eta - 1)/(eta + 1))^2.
/// Exit: eta' = eta (theta_o = 0), incidence cos(phi_o) = 1: F_t_out = 1 - F0.
/// f_s = F0 g(gamma_s, 0) + (1 - F0)^2 ((1 - kd) g(gamma_v, 0) + kd) / 2 * A.
/// S_1 = f_s (P = M = cos(theta_i) = 1, one node of weight 1); Q = a_1 P_o = 1; F = f_s.
#[test]
fn normal_incidence_and_view() {
    let p = fabric_params(flat_set(0.0, 1.0), flat_set(0.0, 0.0));
    let set = p.threads[0].clone();
    let fabric = Fabric::new(p).unwrap();
    let got = fabric.eval(Vec3::Z, Vec3::Z);

    let eta = f64::from(set.eta);
    let kd = f64::from(set.kd);
    let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
    let surface = f0 * gauss(10.0, 0.0);
    let volume = (1.0 - f0).powi(2) * ((1.0 - kd) * gauss(20.0, 0.0) + kd) / 2.0;
    let want = [0, 1, 2].map(|c| surface + volume * f64::from(set.albedo[c]));
    assert_close(got, want, REL, "wi = wo = n");
}

/// Case 2: the same warp-only fabric, an in-plane mirror pair in the (u, n) plane:
/// wi = (sin a, 0, cos a), wo = (-sin a, 0, cos a), a = 30 degrees.
///
/// In (t, n_t, b): wi = (sin a, cos a, 0), wo = (-sin a, cos a, 0).
/// theta_i = a, theta_o = -a: theta_h = 0, theta_d = a, cos(theta_i) = cos a.
/// Normal-plane projections are both (cos a, 0): phi_d = 0, M = 1, cos(phi_d/2) = 1.
/// (t, n_t)-plane projections (sin a, cos a), (-sin a, cos a): cos(psi) = cos a each,
/// psi_d = 2a, so P = (1 - u(2a)) cos^2 a + u(2a) cos a.
/// cos_g = cos a; exit index eta' = sqrt(eta^2 - sin^2 a) / cos a at normal incidence.
/// f_s = [F_r(eta, cos a) g_s(0) + (1 - F_r(eta, cos a)) (1 - F0(eta')) lobe_v(0) / (2 cos a) A] / cos^2 a.
/// S = P f_s cos a and Q = P_o = cos a, so F = P f_s.
#[test]
fn in_plane_specular_pair() {
    let p = fabric_params(flat_set(0.0, 1.0), flat_set(0.0, 0.0));
    let set = p.threads[0].clone();
    let fabric = Fabric::new(p).unwrap();
    let a = 30f64.to_radians();
    let wi = Vec3::new(a.sin() as f32, 0.0, a.cos() as f32);
    let wo = Vec3::new(-a.sin() as f32, 0.0, a.cos() as f32);
    let got = fabric.eval(wi, wo);

    let (eta, kd) = (f64::from(set.eta), f64::from(set.kd));
    let p_rw = (1.0 - blend(2.0 * a)) * a.cos().powi(2) + blend(2.0 * a) * a.cos();
    let fr_in = fresnel(eta, a.cos());
    let eta_exit = (eta * eta - a.sin().powi(2)).sqrt() / a.cos();
    let ft_out = 1.0 - ((eta_exit - 1.0) / (eta_exit + 1.0)).powi(2);
    let surface = fr_in * gauss(10.0, 0.0);
    let volume = (1.0 - fr_in) * ft_out * ((1.0 - kd) * gauss(20.0, 0.0) + kd) / (2.0 * a.cos());
    let want =
        [0, 1, 2].map(|c| p_rw * (surface + volume * f64::from(set.albedo[c])) / a.cos().powi(2));
    assert_close(got, want, REL, "in-plane mirror pair");
}

/// Case 3: weft only (a_2 = 1), offset 0, kd = 1 and gamma_s = 1e6 degrees so the
/// surface term is tiny and the volume term isotropic. wi = n, wo = (sin b, 0, cos b),
/// b = 40 degrees: wo leans along the weft's binormal u.
///
/// The weft's t = v, n_t = n, b = u. wi = (0, 1, 0), wo = (0, cos b, sin b) in (t, n_t, b).
/// theta_i = theta_o = 0 (theta_h = theta_d = 0, cos(theta) = 1 for both).
/// phi_i = 0, phi_o = b, phi_d = b: M = (1 - u(b)) cos b + u(b) min(1, cos b) = cos b.
/// (t, n_t) projections (0, 1) and (0, cos b): psi = 0 for both, P = 1.
/// cos_g = cos(b/2); exit eta' = eta at incidence cos b.
/// f_s = F_r(eta, cos(b/2)) cos(b/2) g_s(0) + (1 - F_r(eta, cos(b/2))) (1 - F_r(eta, cos b)) / 2 * A.
/// S_2 = cos b f_s, Q = 1: F = cos b f_s.
#[test]
fn isotropic_volume_scattering() {
    let mut weft = flat_set(0.0, 1.0);
    weft.kd = 1.0;
    weft.gamma_s = 1e6;
    let p = fabric_params(flat_set(0.0, 0.0), weft.clone());
    let fabric = Fabric::new(p).unwrap();
    let b = 40f64.to_radians();
    let wo = Vec3::new(b.sin() as f32, 0.0, b.cos() as f32);
    let got = fabric.eval(Vec3::Z, wo);

    let eta = f64::from(weft.eta);
    let half = (b / 2.0).cos();
    let fr_in = fresnel(eta, half);
    let surface = fr_in * half * gauss(1e6, 0.0);
    let volume = (1.0 - fr_in) * (1.0 - fresnel(eta, b.cos())) / 2.0;
    let want = [0, 1, 2].map(|c| b.cos() * (surface + volume * f64::from(weft.albedo[c])));
    assert_close(got, want, REL, "isotropic volume");
}

/// Case 4: warp only, offset +60 degrees (the tangent tilts towards n),
/// wi = normalise(1, 0, 0.3), wo = n.
///
/// n_t = (-sin 60, 0, cos 60), so wi.n_t = (-0.866 + 0.15) / |wi| < 0: cos(phi_i) < 0 and
/// M_i = 0, hence M = (1 - u) M_i M_o + u min(M_i, M_o) = 0 and F = 0, while Q = P_o =
/// cos(60) > 0. Mirroring wi to (-1, 0, 0.3) faces the thread normal and must not be 0.
#[test]
fn masked_thread_gives_zero() {
    let p = fabric_params(flat_set(60.0, 1.0), flat_set(0.0, 0.0));
    let fabric = Fabric::new(p).unwrap();
    let masked = Vec3::new(1.0, 0.0, 0.3).normalize();
    let facing = Vec3::new(-1.0, 0.0, 0.3).normalize();
    assert_eq!(fabric.eval(masked, Vec3::Z), Rgb::ZERO);
    assert!((fabric.visible_area(Vec3::Z) - 0.5).abs() < 1e-6);
    assert!(fabric.eval(facing, Vec3::Z).min_element() > 0.0);
}

/// Case 5: no threads (a_1 = a_2 = 0) and a gap colour G: Q = max(wo.n, 0) and
/// F = G / pi * wi.n * wo.n / Q = G wi.n / pi, a Lambertian surface.
#[test]
fn gaps_alone_are_lambertian() {
    let mut p = fabric_params(flat_set(0.0, 0.0), flat_set(0.0, 0.0));
    p.gap = Rgb::new(0.9, 0.5, 0.1);
    let fabric = Fabric::new(p).unwrap();
    let (wi, wo) = (dir(50.0, 20.0), dir(35.0, 200.0));
    let got = fabric.eval(wi, wo);
    let want = [0.9, 0.5, 0.1].map(|g: f64| g * f64::from(wi.z) / std::f64::consts::PI);
    assert_close(got, want, REL, "gap only");
    // The conventional BSDF divides the cosine back out: G / pi.
    let f = fabric.eval_conventional(wi, wo);
    assert_close(
        f,
        [0.9, 0.5, 0.1].map(|g: f64| g / std::f64::consts::PI),
        REL,
        "gap f",
    );
}

/// Directions below the surface give 0 (spec section 1).
#[test]
fn lower_hemisphere_gives_zero() {
    let fabric = Fabric::preset("linen-plain").unwrap();
    let below = Vec3::new(0.3, 0.2, -0.5).normalize();
    assert_eq!(fabric.eval(below, Vec3::Z), Rgb::ZERO);
    assert_eq!(fabric.eval(Vec3::Z, below), Rgb::ZERO);
    assert!(fabric.eval(Vec3::Z, Vec3::Z).min_element() > 0.0);
}
