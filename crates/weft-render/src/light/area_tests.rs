//! Area lights sampled by solid angle (`area.rs`, `spherical.rs`): solid angles derived
//! by hand, the sampler's inverse, chi-square of the sampled points against the density
//! (weft-stats harness, family-wise significance 0.01 over the configurations,
//! Sidak-corrected), the density's integral over the sphere, and the irradiance under a
//! light against Lambert's formula for a polygon.
//!
//! The chi-square runs on the unit square rather than the sphere: the density in solid
//! angle jumps at the light's edges, which no quadrature over (theta, phi) cells
//! integrates well, while mapped to the triangles' own parameters it is smooth. Strip
//! `i` of `k` equal strips in x is triangle `i`, by the map of uniform area
//! `b_j = 1 - sqrt(s)`, `b_(j+1) = t sqrt(s)` (s, t the strip's local coordinates, j the
//! vertex opposite the longest edge, so that the edge two triangles of a rectangle share
//! is s = 1, where the map does not magnify), and a solid-angle density `pdf` is
//! `k area_i pdf |cos_l| / d^2` there.

use std::f64::consts::PI;

use glam::{DVec3, Vec2, Vec3};
use weft_stats::{ChiSquareTest, Pcg32, Quadrature, RunningStats};

use super::spherical;
use super::{AreaLight, Emission, LightTarget};
use crate::Rgb;

/// A one-sided light of the triangles `tris`, radiance 1, sampled by solid angle
/// within 3 radii of its centre.
fn light(tris: Vec<[Vec3; 3]>) -> AreaLight {
    let mut l = AreaLight::new(
        tris,
        0,
        Emission {
            radiance: Rgb::ONE,
            two_sided: false,
        },
    );
    l.solid_angle_radii = 3.0;
    l
}

/// The unit square in z = 0, facing -z (the Cornell box's light faces down), as two
/// triangles: vertices (0,0), (0,1), (1,1) and (0,0), (1,1), (1,0).
fn square() -> Vec<[Vec3; 3]> {
    let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    vec![
        [v(0.0, 0.0), v(0.0, 1.0), v(1.0, 1.0)],
        [v(0.0, 0.0), v(1.0, 1.0), v(1.0, 0.0)],
    ]
}

/// The square with its second triangle folded up about the diagonal by 60 degrees, so
/// that it faces away from points below and to the left of it.
fn folded() -> Vec<[Vec3; 3]> {
    let mut t = square();
    let c = 60f32.to_radians().cos();
    let s = 60f32.to_radians().sin();
    // (1, 0) rotated about the diagonal (0,0)-(1,1), upwards.
    let mid = Vec3::new(0.5, 0.5, 0.0);
    let off = Vec3::new(0.5, -0.5, 0.0);
    t[1][2] = mid + off * c + Vec3::new(0.0, 0.0, off.length() * s);
    t
}

/// The square and a small triangle beside it, whose solid angle from near the square is
/// below [`super::area::MIN_SPHERICAL`]: picked by its solid angle, sampled by area.
fn with_a_small_one() -> Vec<[Vec3; 3]> {
    let mut t = square();
    let (c, h) = (Vec3::new(0.5, 1.4, 0.0), 0.03);
    t.push([c, c + Vec3::new(0.0, h, 0.0), c + Vec3::new(h, h, 0.0)]);
    t
}

/// Barycentrics of `p` in `t` (by least squares in its plane).
fn barycentrics(t: &[Vec3; 3], p: Vec3) -> [f64; 3] {
    let [a, b, c] = t.map(|v| v.as_dvec3());
    let (e1, e2, v) = (b - a, c - a, p.as_dvec3() - a);
    let (d00, d01, d11) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d20, d21) = (v.dot(e1), v.dot(e2));
    let den = d00 * d11 - d01 * d01;
    let b1 = (d11 * d20 - d01 * d21) / den;
    let b2 = (d00 * d21 - d01 * d20) / den;
    [1.0 - b1 - b2, b1, b2]
}

/// The vertex of `t` opposite its longest edge.
fn apex(t: &[Vec3; 3]) -> usize {
    let edge = |j: usize| (t[(j + 1) % 3] - t[(j + 2) % 3]).length_squared();
    (0..3).max_by(|&a, &b| edge(a).total_cmp(&edge(b))).unwrap()
}

/// The point of strip coordinates `x` on the light, and its triangle.
fn strip_point(tris: &[[Vec3; 3]], x: [f64; 2]) -> (usize, DVec3) {
    let k = tris.len();
    let i = ((x[0] * k as f64) as usize).min(k - 1);
    let s = x[0] * k as f64 - i as f64;
    let j = apex(&tris[i]);
    let v = tris[i].map(|v| v.as_dvec3());
    let point = v[j] * (1.0 - s.sqrt())
        + v[(j + 1) % 3] * (x[1] * s.sqrt())
        + v[(j + 2) % 3] * ((1.0 - x[1]) * s.sqrt());
    (i, point)
}

/// The strip coordinates of a sampled point (on the triangle it is nearest to).
fn strip_coords(tris: &[[Vec3; 3]], p: Vec3) -> [f64; 2] {
    let k = tris.len();
    let dist = |i: usize| {
        let t = &tris[i];
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize().as_dvec3();
        let b = barycentrics(t, p);
        (p.as_dvec3() - t[0].as_dvec3()).dot(n).abs() + (-b[0].min(b[1]).min(b[2])).max(0.0)
    };
    let i = (0..k).min_by(|&a, &b| dist(a).total_cmp(&dist(b))).unwrap();
    let b = barycentrics(&tris[i], p);
    let j = apex(&tris[i]);
    let s = (1.0 - b[j]).clamp(0.0, 1.0);
    let t = if s > 0.0 { b[(j + 1) % 3] / s } else { 0.0 };
    [
        ((i as f64 + s * s) / k as f64).min(1.0 - 1e-12),
        t.clamp(0.0, 1.0 - 1e-12),
    ]
}

/// Area of triangle `t` in f64.
fn area(t: &[Vec3; 3]) -> f64 {
    let [a, b, c] = t.map(|v| v.as_dvec3());
    0.5 * (b - a).cross(c - a).length()
}

/// The light's solid-angle density at `p` (normal `n`) converted to the strips.
fn strip_pdf(l: &AreaLight, p: Vec3, n: Vec3, x: [f64; 2]) -> f64 {
    let (i, q) = strip_point(&l.triangles, x);
    let nl = l.normals[i];
    let d = q - p.as_dvec3();
    let d2 = d.length_squared();
    let cos = nl.as_dvec3().dot(d).abs() / d2.sqrt();
    let pdf = l.pdf(p, n, q.as_vec3(), nl) as f64;
    l.triangles.len() as f64 * area(&l.triangles[i]) * pdf * cos / d2
}

/// Where the light is seen from: (name, light, point, receiver normal).
fn configurations() -> Vec<(&'static str, Vec<[Vec3; 3]>, Vec3, Vec3)> {
    let up = Vec3::Z;
    vec![
        ("near, warped", square(), Vec3::new(0.5, 0.4, -0.15), up),
        (
            "near, no normal",
            square(),
            Vec3::new(0.3, 0.6, -0.15),
            Vec3::ZERO,
        ),
        (
            "grazing, a wall facing the light",
            square(),
            Vec3::new(1.6, 0.5, -0.05),
            Vec3::NEG_X,
        ),
        (
            "grazing, tilted normal",
            square(),
            Vec3::new(-0.4, 1.3, -0.08),
            Vec3::new(0.6, -0.3, 0.5).normalize(),
        ),
        ("far: by area", square(), Vec3::new(0.5, 0.5, -20.0), up),
        (
            "a small triangle by area",
            with_a_small_one(),
            Vec3::new(0.4, 0.6, -0.1),
            up,
        ),
        (
            "folded, one triangle facing away",
            folded(),
            Vec3::new(0.1, 0.9, -0.3),
            Vec3::new(0.3, 0.0, 1.0).normalize(),
        ),
    ]
}

#[test]
fn octant_and_square_solid_angles_by_hand() {
    // The octant triangle seen from its centre: an eighth of the sphere, pi / 2, from
    // either side; the triple product is negative on the side the winding's normal
    // (1, 1, 1) points to.
    let t = [Vec3::X, Vec3::Y, Vec3::Z];
    let (omega, front) = spherical::solid_angle(&t, Vec3::ZERO);
    assert!((omega as f64 - PI / 2.0).abs() < 1e-6, "{omega}");
    assert!(!front);
    let (omega, front) = spherical::solid_angle(&t, Vec3::splat(0.9));
    assert!(front && omega > 0.0);
    // A 2 x 2 square at distance 1 over its centre: 4 asin(a b / sqrt((a^2 + 4 d^2)
    // (b^2 + 4 d^2))) = 4 asin(1/2) = 2 pi / 3, split over its two triangles.
    let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    let p = Vec3::new(0.0, 0.0, 1.0);
    let a = spherical::solid_angle(&[v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0)], p).0;
    let b = spherical::solid_angle(&[v(-1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)], p).0;
    assert!((a - b).abs() < 1e-6 && ((a + b) as f64 - 2.0 * PI / 3.0).abs() < 1e-5);
    // Far away the same square keeps its precision: 4 asin(4 / (4 + 4 d^2)) at d = 300.
    let p = Vec3::new(0.0, 0.0, 300.0);
    let far = spherical::solid_angle(&[v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0)], p).0;
    let want = 2.0 * (4.0f64 / (4.0 + 4.0 * 300.0 * 300.0)).asin();
    assert!((far as f64 / want - 1.0).abs() < 1e-4, "{far} {want}");
}

#[test]
fn inverting_a_sample_gives_back_its_square_point() {
    let t = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut rng = Pcg32::new(3);
    for p in [
        Vec3::ZERO,
        Vec3::new(-0.5, 0.2, 0.1),
        Vec3::new(0.1, 0.1, -3.0),
    ] {
        for _ in 0..2000 {
            let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
            let b = spherical::sample(&t, p, u).unwrap();
            let w = (t[0] * b[0] + t[1] * b[1] + t[2] * b[2] - p).normalize();
            let back = spherical::invert(&t, p, w);
            // u0 is lost where the arc from b degenerates (u1 near 0), and near 0
            // where cos of the arc a-c' cannot resolve it in f32.
            let tol = if u.y < 1e-2 || u.x < 1e-2 { 1.0 } else { 2e-3 };
            assert!(
                (back.x - u.x).abs() < tol && (back.y - u.y).abs() < 2e-3,
                "{u} {back}"
            );
        }
    }
}

#[test]
fn bilinear_warp_matches_its_density() {
    let w = [0.2, 1.0, 0.01, 0.6];
    let test = ChiSquareTest {
        resolution: (16, 16),
        sample_count: 200_000,
        seed: 4,
        ..Default::default()
    };
    let result = test.run_square(
        |rng: &mut Pcg32| {
            let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
            Some(spherical::sample_bilinear(u, w).to_array())
        },
        |x: [f64; 2]| spherical::bilinear_pdf(Vec2::new(x[0] as f32, x[1] as f32), w) as f64,
    );
    assert!(result.passed, "{result}");
}

#[test]
fn solid_angle_sampling_matches_its_density() {
    let configs = configurations();
    for (name, tris, p, n) in &configs {
        let l = light(tris.clone());
        let mismatches = std::cell::Cell::new(0u32);
        // Whole cells per strip; 16 Gauss-Legendre nodes a side, for the density's
        // steep rise near a close vertex.
        let test = ChiSquareTest {
            resolution: (16 * tris.len() / 2, 16),
            sample_count: 200_000,
            test_count: configs.len() as u32,
            quadrature: Quadrature::GaussLegendre(16),
            seed: 8,
            ..Default::default()
        };
        let result = test.run_square(
            |rng: &mut Pcg32| {
                let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
                let s = l.sample_li(*p, *n, u)?;
                let LightTarget::Point { p: pl, n: nl, .. } = s.target else {
                    panic!("an area light sample is a point");
                };
                // The sample's own density is the one pdf gives its point, but for
                // the few that f32 rounds onto an edge of two triangles (whose warps
                // differ) or whose direction it cannot invert exactly (thin views).
                let again = l.pdf(*p, *n, pl, nl);
                if (s.pdf / again - 1.0).abs() > 2e-3 {
                    mismatches.set(mismatches.get() + 1);
                }
                Some(strip_coords(&l.triangles, pl))
            },
            |x: [f64; 2]| strip_pdf(&l, *p, *n, x),
        );
        assert!(result.passed, "{name}: {result}");
        // 300 of 200 000 at the grazing, tilted view.
        assert!(
            mismatches.get() < 1000,
            "{name}: {} mismatches",
            mismatches.get()
        );
    }
}

/// The first triangle of `tris` that the ray from `p` in direction `w` meets (f64).
fn hit(tris: &[[Vec3; 3]], p: DVec3, w: DVec3) -> Option<(usize, DVec3)> {
    tris.iter().enumerate().find_map(|(i, t)| {
        let [a, b, c] = t.map(|v| v.as_dvec3());
        let (e1, e2) = (b - a, c - a);
        let s1 = w.cross(e2);
        let div = s1.dot(e1);
        let d = p - a;
        let b1 = d.dot(s1) / div;
        let b2 = w.dot(d.cross(e1)) / div;
        let s = e2.dot(d.cross(e1)) / div;
        (b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 && s > 0.0).then(|| (i, p + w * s))
    })
}

#[test]
fn density_integrates_to_one_over_the_sphere() {
    // Midpoints of a 1200 x 2400 grid in (cos theta, phi), equal solid angles; the far
    // configurations subtend too few cells. Off by the grid cells the light's edges cut.
    for (name, tris, p, n) in configurations().into_iter().take(4) {
        let l = light(tris.clone());
        let (nz, nphi) = (1200usize, 2400usize);
        let mut sum = 0.0f64;
        for i in 0..nz {
            let z = -1.0 + (i as f64 + 0.5) * 2.0 / nz as f64;
            let r = (1.0 - z * z).sqrt();
            for j in 0..nphi {
                let phi = (j as f64 + 0.5) * 2.0 * PI / nphi as f64;
                let w = DVec3::new(r * phi.cos(), r * phi.sin(), z);
                if let Some((k, q)) = hit(&tris, p.as_dvec3(), w) {
                    sum += l.pdf(p, n, q.as_vec3(), l.normals[k]) as f64;
                }
            }
        }
        let integral = sum * 4.0 * PI / (nz * nphi) as f64;
        assert!((integral - 1.0).abs() < 5e-3, "{name}: {integral}");
    }
}

/// Lambert's formula: the irradiance at `p` (normal `n`) from a polygon of radiance 1
/// above its horizon, half the sum over its edges of the edge's angle times the cosine
/// of the normal of the edge's plane.
fn lambert(poly: &[Vec3], p: Vec3, n: Vec3) -> f64 {
    let d: Vec<DVec3> = poly
        .iter()
        .map(|v| (v.as_dvec3() - p.as_dvec3()).normalize())
        .collect();
    let mut e = 0.0;
    for i in 0..d.len() {
        let (a, b) = (d[i], d[(i + 1) % d.len()]);
        e += 0.5 * a.dot(b).clamp(-1.0, 1.0).acos() * a.cross(b).normalize().dot(n.as_dvec3());
    }
    e.abs()
}

#[test]
fn irradiance_under_a_light_is_lamberts() {
    let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    let quad = [v(0.0, 0.0), v(0.0, 1.0), v(1.0, 1.0), v(1.0, 0.0)];
    // (point, normal); every one sees the whole square above its horizon.
    let cases = [
        (Vec3::new(0.5, 0.4, -0.15), Vec3::Z),
        (Vec3::new(0.5, 0.4, -0.15), Vec3::ZERO),
        (Vec3::new(1.6, 0.5, -0.05), Vec3::NEG_X),
        (
            Vec3::new(2.0, -1.0, -0.7),
            Vec3::new(-0.5, 0.3, 0.2).normalize(),
        ),
        (Vec3::new(0.5, 0.5, -20.0), Vec3::Z),
        (Vec3::new(0.7, 0.2, -60.0), Vec3::Z),
    ];
    let l = light(square());
    let mut rng = Pcg32::new(21);
    for (p, n) in cases {
        // The normal the irradiance is for; the sampler may be given none.
        let nr = if n == Vec3::ZERO { Vec3::Z } else { n };
        let want = lambert(&quad, p, nr);
        let stats: RunningStats = (0..100_000)
            .map(|_| {
                let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
                l.sample_li(p, n, u).map_or(0.0, |s| {
                    f64::from(s.li.y) * f64::from(nr.dot(s.wi).max(0.0)) / f64::from(s.pdf)
                })
            })
            .collect();
        let z = stats.compare_to_known(want, 4.0);
        assert!(z.agrees, "{p} {n}: {z}");
        // Within 0.5 % too, so that a small bias cannot hide in a large variance.
        assert!((stats.mean() / want - 1.0).abs() < 5e-3, "{p} {n}: {z}");
    }
}
