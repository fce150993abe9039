//! Consistency of `Fabric::sample` / `Fabric::pdf` with `Fabric::eval` (issue 3): the
//! density is positive wherever F is, samples are well formed, and the albedo estimated
//! with the sampler agrees with independent estimates.
//!
//! The z-tests use a 4-sigma tolerance each (two-sided 6.3e-5); over the 36 comparisons
//! in this file that is a family-wise false-alarm rate below 0.3%. All seeded.

use weft_bsdf::{Cloth, Fabric, PRESET_KEYS, Vec2, Vec3, directional_albedo};
use weft_stats::{Pcg32, RunningStats, compare_estimates};

fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    )
}

fn uniform_hemisphere(rng: &mut Pcg32) -> Vec3 {
    let z = rng.next_f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * rng.next_f64();
    Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
}

/// Directions where the model's conventions bite: along the axes, in the surface plane,
/// along the tilted thread tangents of the presets.
fn special_directions() -> Vec<Vec3> {
    let mut dirs = vec![Vec3::Z, Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y];
    for a in [-90.0f32, -55.0, -32.0, -25.0, 0.0, 25.0, 32.0, 50.0, 90.0] {
        let (s, c) = a.to_radians().sin_cos();
        for w in [
            Vec3::new(c, 0.0, s),
            Vec3::new(0.0, c, s),
            Vec3::new(-c, 0.0, -s),
        ] {
            if w.z >= 0.0 {
                dirs.push(w);
            }
        }
    }
    for k in 0..8 {
        dirs.push(dir(90.0, 45.0 * f64::from(k) + 10.0));
        dirs.push(dir(89.9, 45.0 * f64::from(k) + 10.0));
    }
    dirs
}

#[test]
fn pdf_is_positive_wherever_f_is() {
    let mut rng = Pcg32::new(21);
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap();
        let mut pairs: Vec<(Vec3, Vec3)> = (0..20_000)
            .map(|_| (uniform_hemisphere(&mut rng), uniform_hemisphere(&mut rng)))
            .collect();
        let special = special_directions();
        for &a in &special {
            for &b in &special {
                pairs.push((a, b));
            }
        }
        let mut positive = 0;
        for (wi, wo) in pairs {
            let f = fabric.eval(wi, wo);
            let pdf = fabric.pdf(wi, wo);
            assert!(
                pdf.is_finite() && pdf >= 0.0,
                "{key}: pdf({wi}, {wo}) = {pdf}"
            );
            if f.max_element() > 0.0 {
                positive += 1;
                assert!(pdf > 0.0, "{key}: F({wi}, {wo}) = {f} but pdf = 0");
            }
        }
        assert!(positive > 1000, "{key}: only {positive} pairs with F > 0");
    }
}

#[test]
fn pdf_is_zero_below_the_surface_and_for_bad_input() {
    let fabric = Fabric::preset("silk-shot").unwrap();
    let wo = dir(30.0, 20.0);
    assert_eq!(fabric.pdf(dir(120.0, 0.0), wo), 0.0);
    assert_eq!(fabric.pdf(wo, dir(100.0, 0.0)), 0.0);
    assert_eq!(fabric.pdf(Vec3::new(f32::NAN, 0.0, 1.0), wo), 0.0);
    assert_eq!(fabric.pdf(wo, Vec3::new(0.0, f32::INFINITY, 1.0)), 0.0);
    assert!(
        fabric
            .sample(dir(100.0, 0.0), 0.5, Vec2::splat(0.5))
            .is_none()
    );
    assert!(
        fabric
            .sample(Vec3::new(f32::NAN, 0.0, 1.0), 0.5, Vec2::splat(0.5))
            .is_none()
    );
}

/// Every returned sample: a unit direction above the surface, a finite positive pdf equal
/// to `pdf(wi, wo)`, a finite non-negative weight with `weight * pdf = F`. Extreme random
/// numbers included. The same numbers give the same sample.
#[test]
fn samples_are_well_formed() {
    let mut rng = Pcg32::new(22);
    let edges = [0.0f32, 1e-7, 0.5, 1.0 - 1e-7, 0.999_999_94];
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap();
        let mut wos: Vec<Vec3> = special_directions();
        wos.extend((0..20).map(|_| uniform_hemisphere(&mut rng)));
        for wo in wos {
            let mut inputs: Vec<(f32, Vec2)> = (0..300)
                .map(|_| (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())))
                .collect();
            for &a in &edges {
                for &b in &edges {
                    inputs.push((a, Vec2::new(b, a)));
                    inputs.push((b, Vec2::new(a, b)));
                }
            }
            for (u, v) in inputs {
                let Some(s) = fabric.sample(wo, u, v) else {
                    continue;
                };
                let what = || format!("{key}, wo = {wo}, u = {u}, v = {v}: {s:?}");
                assert!(
                    (s.wi.length() - 1.0).abs() < 1e-5 && s.wi.z >= 0.0,
                    "{}",
                    what()
                );
                assert!(s.pdf.is_finite() && s.pdf > 0.0, "{}", what());
                assert!(
                    s.weight.is_finite() && s.weight.min_element() >= 0.0,
                    "{}",
                    what()
                );
                assert_eq!(fabric.pdf(s.wi, wo), s.pdf, "{}", what());
                let f = fabric.eval(s.wi, wo);
                let err = (s.weight * s.pdf - f).abs().max_element();
                assert!(err <= 1e-5 * f.max_element() + 1e-30, "{}: F = {f}", what());
                assert_eq!(fabric.sample(wo, u, v), Some(s), "not deterministic");
            }
        }
    }
}

fn sampled_albedo(fabric: &Fabric, wo: Vec3, n: u32, seed: u64) -> RunningStats {
    let mut rng = Pcg32::new(seed);
    let sampler = fabric.sampler(wo);
    let mut stats = RunningStats::new();
    for _ in 0..n {
        let u = rng.next_f32();
        let v = Vec2::new(rng.next_f32(), rng.next_f32());
        let x = sampler
            .sample(u, v)
            .map_or(0.0, |s| f64::from(s.weight.element_sum()) / 3.0);
        stats.push(x);
    }
    stats
}

fn uniform_albedo(fabric: &Fabric, wo: Vec3, n: u32, seed: u64) -> RunningStats {
    let mut rng = Pcg32::new(seed);
    let mut stats = RunningStats::new();
    for _ in 0..n {
        let wi = uniform_hemisphere(&mut rng);
        let f = f64::from(fabric.eval(wi, wo).element_sum()) / 3.0;
        stats.push(f * std::f64::consts::TAU);
    }
    stats
}

/// The albedo (mean of the channels) with this sampler agrees with uniform hemisphere
/// sampling within their combined 4 sigma, and with the deterministic grid integral
/// `directional_albedo` (its error estimate as a sigma, plus the sampler's).
#[test]
fn albedo_with_the_sampler_agrees_with_independent_estimates() {
    let mut failures = Vec::new();
    for (index, key) in PRESET_KEYS.iter().enumerate() {
        let fabric = Fabric::preset(key).unwrap();
        for (k, theta) in [0.0, 45.0, 75.0].into_iter().enumerate() {
            let wo = dir(theta, 20.0);
            let seed = 100 * index as u64 + k as u64;
            let ours = sampled_albedo(&fabric, wo, 50_000, seed);
            let uniform = uniform_albedo(&fabric, wo, 200_000, seed + 50);
            let z = ours.compare(&uniform, 4.0);
            if !z.agrees {
                failures.push(format!("{key}, theta_o = {theta}: sampler vs uniform: {z}"));
            }
            let grid = directional_albedo(&fabric, wo, (128, 256));
            let z = compare_estimates(
                ours.mean(),
                ours.std_error(),
                f64::from(grid.value.element_sum()) / 3.0,
                f64::from(grid.error.element_sum()) / 3.0,
                4.0,
            );
            if !z.agrees {
                failures.push(format!("{key}, theta_o = {theta}: sampler vs grid: {z}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `Cloth::from_local` inverts the map of `Cloth::side` on both sides, at any rotation.
#[test]
fn cloth_from_local_inverts_side() {
    let mut rng = Pcg32::new(23);
    let mut cloth = Cloth::new(Fabric::preset("velvet").unwrap());
    for rotation in [0.0f32, 0.3, -2.0, 3.1] {
        cloth.rotation = rotation;
        for _ in 0..1000 {
            let mut w = uniform_hemisphere(&mut rng);
            if rng.next_f32() < 0.5 {
                w = -w;
            }
            let back = w.z < 0.0;
            let (_, to_local) = cloth.side(w, w).unwrap();
            let local = to_local(w);
            assert!(local.z >= 0.0);
            let back_again = cloth.from_local(back, local);
            assert!(
                (back_again - w).length() < 1e-6,
                "{w} -> {local} -> {back_again}"
            );
        }
    }
}

/// A cloth's pdf is the facing fabric's, 0 across the surface; its samples stay on the
/// side of wo.
#[test]
fn cloth_pdf_and_sides() {
    let mut cloth = Cloth::new(Fabric::preset("polyester-satin-charmeuse").unwrap());
    cloth.back = Fabric::preset("polyester-satin-charmeuse-back").unwrap();
    cloth.rotation = 0.4;
    let wo = Vec3::new(0.2, 0.3, -0.9).normalize();
    let mut rng = Pcg32::new(24);
    let mut returned = 0;
    for _ in 0..2000 {
        let u = rng.next_f32();
        let v = Vec2::new(rng.next_f32(), rng.next_f32());
        if let Some(s) = cloth.sample(wo, u, v) {
            returned += 1;
            assert!(s.wi.z <= 0.0, "a back-side wo gave wi = {}", s.wi);
            // Mapping wi to the shading frame and back rounds it, so not bit for bit.
            let pdf = cloth.pdf(s.wi, wo);
            assert!((pdf - s.pdf).abs() <= 1e-3 * s.pdf, "{pdf} vs {}", s.pdf);
            if s.wi.z < 0.0 {
                assert_eq!(cloth.pdf(-s.wi, wo), 0.0);
            }
        }
    }
    assert!(returned > 1000);
}
