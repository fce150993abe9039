//! Light selection at a shading point (`sampler.rs`): chi-square of the directions it
//! samples against its density (weft-stats harness, family-wise significance 0.01 over
//! the three tests, Sidak-corrected), and weights derived by hand.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};
use weft_core::sample_uniform_sphere;
use weft_stats::{ChiSquareTest, Pcg32};

use super::{AreaLight, Emission, EnvMap, Light, LightSampler, LightTarget, ShadingPoint};
use crate::Rgb;
use crate::texture::ImageTexture;

// The map of `tests/envmap_chi2.rs`: 24 x 14 texels, so 24 x 13 sampling cells whose
// edges (and so the tiles' edges) are edges of the 39 x 48 histogram.
#[path = "env_test_map.rs"]
mod env_test_map;
use env_test_map::map;

fn check(lights: &[Light], at: ShadingPoint, name: &str) {
    let sampler = LightSampler::new(lights, 1.0);
    let test = ChiSquareTest {
        resolution: (39, 48),
        sample_count: 400_000,
        test_count: 3,
        seed: 11,
        ..Default::default()
    };
    let result = test.run_sphere(
        |rng: &mut Pcg32| {
            let u_light = rng.next_f64() as f32;
            let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
            let mut at = at;
            sampler
                .sample_li(lights, &mut at, u_light, u)
                .map(|(_, _, ls)| ls.wi.to_array())
        },
        |d: [f64; 3]| {
            let w = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32).normalize();
            sampler.pdf_li(lights, &at, 0, w, &LightTarget::Infinite) as f64
        },
    );
    assert!(result.passed, "{name}: {result}");
}

/// [`check`] for the lights of `group` alone ([`LightSampler::sample_li_in`]), whose
/// light `i` is the only one that can give a direction on the sphere (the other lights
/// of its group none).
fn check_group(lights: &[Light], at: ShadingPoint, group: usize, i: usize, name: &str) {
    let sampler = LightSampler::new(lights, 1.0);
    assert!(sampler.splits_groups(), "{name}");
    let test = ChiSquareTest {
        resolution: (39, 48),
        sample_count: 400_000,
        test_count: 2,
        seed: 13,
        ..Default::default()
    };
    let result = test.run_sphere(
        |rng: &mut Pcg32| {
            let u_light = rng.next_f64() as f32;
            let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
            let mut at = at;
            sampler
                .sample_li_in(lights, &mut at, group, u_light, u)
                .map(|(_, _, ls)| ls.wi.to_array())
        },
        |d: [f64; 3]| {
            let w = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32).normalize();
            sampler.pdf_li_in(lights, &at, i, w, &LightTarget::Infinite) as f64
        },
    );
    assert!(result.passed, "{name}: {result}");
}

#[test]
fn the_maps_tiles_picked_by_the_first_number_of_a_group_sample_match_their_density() {
    // Beside an area light (so the map's group is sampled alone, the pick taking `u.x`
    // and the tile's sample its remainder): the map's directions against its group's
    // density, for a tilted normal and for a point with no side. The area light (light
    // 0) is of the other group.
    let lights = [
        square(1.5, 3.0),
        env(Mat3::from_rotation_z(TAU * 7.0 / 24.0)),
    ];
    let at = |n: Vec3| ShadingPoint::new(Vec3::new(0.3, -0.2, 0.0), n);
    check_group(
        &lights,
        at(Vec3::new(0.3, 0.5, 0.6).normalize()),
        1,
        1,
        "tilted",
    );
    check_group(&lights, at(Vec3::ZERO), 1, 1, "no side");
}

#[test]
fn a_tile_pick_passes_the_rest_of_its_number_to_the_tiles_sample() {
    // One map, a point with no side: every tile's weight is its energy E_t, so the fixed
    // quarter (u.x < 1/4, rescaled by 4) and the point's three quarters (u.x >= 1/4,
    // rescaled to (u.x - 1/4) / (3/4)) both pick tile t where the rescaled number r lies
    // in [C_t, C_t + p_t), C_t the energies before t over their sum and p_t = E_t / sum,
    // with probability p_t, and the tile samples at ((r - C_t) / p_t, u.y).
    let light = env(Mat3::IDENTITY);
    let Light::EnvMap(m) = &light else {
        unreachable!()
    };
    let lights = [light.clone()];
    let sampler = LightSampler::new(&lights, 1.0);
    let e: Vec<f64> = m.tile_energies().iter().map(|&x| f64::from(x)).collect();
    let sum: f64 = e.iter().sum();
    let mut at = ShadingPoint::new(Vec3::ZERO, Vec3::ZERO);
    let mut picked = 0;
    for k in 0..400 {
        let u = Vec2::new((k as f32 + 0.5) / 400.0, 0.37);
        let r = if u.x < 0.25 {
            f64::from(u.x) * 4.0
        } else {
            (f64::from(u.x) - 0.25) / 0.75
        };
        let (mut t, mut before) = (0, 0.0);
        while t + 1 < e.len() && before + e[t] / sum <= r {
            before += e[t] / sum;
            t += 1;
        }
        let p = e[t] / sum;
        let Some((i, pmf, ls)) = sampler.sample_li(&lights, &mut at, 0.9, u) else {
            continue;
        };
        picked += 1;
        assert_eq!(i, 0);
        assert!((f64::from(pmf) - p).abs() < 1e-4 * p, "{k}: {pmf} vs {p}");
        let rest = ((r - before) / p) as f32;
        let expect = m.sample_tile(t, Vec2::new(rest, u.y)).unwrap();
        assert!(
            ls.wi.dot(expect.wi) > 1.0 - 1e-5,
            "{k}: tile {t}, {} vs {}",
            ls.wi,
            expect.wi
        );
    }
    assert!(picked > 300, "{picked}");
}

fn env(rotation: Mat3) -> Light {
    Light::EnvMap(EnvMap::new(Arc::new(map()), rotation, 2.0).unwrap())
}

#[test]
fn an_env_map_sampled_by_tiles_at_a_point_matches_its_density() {
    let at = |n: Vec3| ShadingPoint::new(Vec3::new(0.3, -2.0, 1.0), n);
    check(&[env(Mat3::IDENTITY)], at(Vec3::ZERO), "no side");
    check(
        &[env(Mat3::IDENTITY)],
        at(Vec3::new(0.4, -0.2, 0.7).normalize()),
        "tilted normal",
    );
    // Rotated about z by five texels: cell edges stay on histogram edges; the normal in
    // the map's frame is another one.
    let r = Mat3::from_rotation_z(std::f32::consts::TAU * 5.0 / 24.0);
    check(
        &[env(r)],
        at(Vec3::new(-0.6, 0.1, -0.3).normalize()),
        "rotated",
    );
}

/// A square of side 2 at height `h` above the origin, emitting downwards (also used by
/// `group_tests.rs`).
pub(super) fn square(h: f32, radiance: f32) -> Light {
    let c = [
        Vec3::new(-1.0, -1.0, h),
        Vec3::new(1.0, -1.0, h),
        Vec3::new(1.0, 1.0, h),
        Vec3::new(-1.0, 1.0, h),
    ];
    // Wound so that the normal points down.
    let tris = vec![[c[0], c[2], c[1]], [c[0], c[3], c[2]]];
    Light::Area(AreaLight::new(
        tris,
        0,
        Emission {
            radiance: Rgb::splat(radiance),
            two_sided: false,
        },
    ))
}

/// The densities over the sphere of sampling `lights` (the square of [`square`] first,
/// then an environment) at `at`, per light: the square's where a ray from `at.p` hits it.
fn densities(
    sampler: &LightSampler,
    lights: &[Light],
    at: &ShadingPoint,
    w: Vec3,
    h: f32,
) -> [f32; 2] {
    let env = sampler.pdf_li(lights, at, 1, w, &LightTarget::Infinite);
    let mut area = 0.0;
    if w.z > 0.0 {
        let t = (h - at.p.z) / w.z;
        let q = at.p + w * t;
        if q.x.abs() < 1.0 && q.y.abs() < 1.0 {
            let target = LightTarget::Point {
                p: q,
                p_error: Vec3::ZERO,
                n: -Vec3::Z,
            };
            area = sampler.pdf_li(lights, at, 0, w, &target);
        }
    }
    [area, env]
}

#[test]
fn an_area_light_beside_an_env_map_the_density_integrates_to_one() {
    // Monte Carlo integral of the mixture's density over the sphere, and every sample's
    // density (pick times the light's) equals its light's density for its direction.
    let h = 1.5;
    let lights = [square(h, 3.0), env(Mat3::from_rotation_x(0.4))];
    let sampler = LightSampler::new(&lights, 1.0);
    let mut s = crate::rng::SampleStream::new(3, 0, 0, 0);
    for n in [Vec3::ZERO, Vec3::new(0.2, 0.1, 0.9).normalize()] {
        let mut at = ShadingPoint::new(Vec3::new(0.2, -0.3, 0.0), n);
        let count = 400_000;
        let sum: f64 = (0..count)
            .map(|_| {
                let w = sample_uniform_sphere(s.next_2d());
                let [a, e] = densities(&sampler, &lights, &at, w, h);
                f64::from(a + e) * 4.0 * std::f64::consts::PI
            })
            .sum();
        assert!(
            (sum / count as f64 - 1.0).abs() < 0.02,
            "{n}: {}",
            sum / count as f64
        );
        for _ in 0..2000 {
            let Some((i, pmf, ls)) = sampler.sample_li(&lights, &mut at, s.next_1d(), s.next_2d())
            else {
                continue;
            };
            // `at` now keeps the weights' sum: the density is the same, to the bit, as at
            // a point that does not.
            let expect = densities(&sampler, &lights, &at, ls.wi, h)[i];
            let fresh = densities(&sampler, &lights, &ShadingPoint::new(at.p, at.n), ls.wi, h)[i];
            assert_eq!(expect.to_bits(), fresh.to_bits());
            let got = pmf * ls.pdf;
            assert!(
                (got - expect).abs() <= 1e-3 * expect,
                "light {i}: {got} vs {expect}"
            );
        }
    }
}

#[test]
fn weights_at_a_point_follow_the_light_each_gives_it() {
    // A point light of intensity 4 at distance 2 straight above a point whose normal is
    // tilted by 60 degrees: I cos / d^2 = 4 * 0.5 / 4 = 0.5; a directional light of
    // irradiance 3 along the normal: 3. So 1/7 and 6/7 at the point; the fixed shares
    // are 1/2 each (one light at infinity, one finite), and a pick takes 1/4 of them:
    // 3/4 * 1/7 + 1/8 and 3/4 * 6/7 + 1/8.
    let n = Vec3::new((PI / 3.0).sin(), 0.0, 0.5);
    let lights = [
        Light::Point {
            position: Vec3::new(0.0, 0.0, 2.0),
            intensity: Rgb::splat(4.0),
        },
        Light::Directional {
            direction: n,
            irradiance: Rgb::splat(3.0),
        },
    ];
    let sampler = LightSampler::new(&lights, 1.0);
    let mut at = ShadingPoint::new(Vec3::ZERO, n);
    let expect = [0.75 / 7.0 + 0.125, 0.75 * 6.0 / 7.0 + 0.125];
    let mut picks = [0.0f32; 2];
    for k in 0..1000 {
        let u = (k as f32 + 0.5) / 1000.0;
        let (i, pmf, _) = sampler
            .sample_li(&lights, &mut at, u, Vec2::splat(0.5))
            .unwrap();
        picks[i] += 1.0;
        assert!((pmf - expect[i]).abs() < 1e-5, "{i}: {pmf}");
    }
    assert!((picks[0] - 1000.0 * expect[0]).abs() <= 1.0, "{picks:?}");
    // With the normal turned away from the point light, it is picked only by the fixed
    // shares: 1/8.
    let mut at = ShadingPoint::new(Vec3::ZERO, Vec3::new(0.0, 1.0, -0.01).normalize());
    let lights = [
        lights[0].clone(),
        Light::Directional {
            direction: Vec3::Y,
            irradiance: Rgb::splat(3.0),
        },
    ];
    let sampler = LightSampler::new(&lights, 1.0);
    let mut point = 0;
    for k in 0..1000 {
        let u = (k as f32 + 0.5) / 1000.0;
        let Some((i, pmf, _)) = sampler.sample_li(&lights, &mut at, u, Vec2::splat(0.5)) else {
            continue;
        };
        point += usize::from(i == 0);
        let expect = if i == 0 { 0.125 } else { 0.875 };
        assert!((pmf - expect).abs() < 1e-6, "{i}: {pmf}");
    }
    assert_eq!(point, 125);
}

#[test]
fn an_area_light_facing_away_gets_only_the_fixed_share_and_a_lone_light_all() {
    // The square emits downwards: from above, the point's weights pick only the sky; the
    // square's fixed share (1/2, of which a pick takes 1/4) gives samples that find its
    // back, which emits nothing.
    let lights = [
        square(1.0, 5.0),
        Light::ConstantEnv {
            radiance: Rgb::splat(0.1),
        },
    ];
    let sampler = LightSampler::new(&lights, 1.0);
    let mut above = ShadingPoint::new(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO);
    let mut sky = 0;
    for k in 0..200 {
        let u = (k as f32 + 0.5) / 200.0;
        if let Some((i, pmf, _)) = sampler.sample_li(&lights, &mut above, u, Vec2::splat(0.3)) {
            assert_eq!(i, 1);
            assert!((pmf - 0.875).abs() < 1e-6, "{pmf}");
            sky += 1;
        }
    }
    assert_eq!(sky, 175);
    // One light: the fixed shares (probability exactly 1), whatever the point.
    let one = [square(1.0, 5.0)];
    let sampler = LightSampler::new(&one, 1.0);
    let (_, pmf, _) = sampler
        .sample_li(
            &one,
            &mut ShadingPoint::new(Vec3::ZERO, Vec3::ZERO),
            0.7,
            Vec2::splat(0.4),
        )
        .unwrap();
    assert_eq!(pmf, 1.0);
}
