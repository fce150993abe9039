//! The footprint filter of weave spec section 5 (check 9 of its section 11): its limits,
//! the preserved mean, and the far field returned bit for bit once a footprint covers a
//! repeat.

use weft_bsdf::weave::{
    Footprint, PatternPoint, SatinFace, TwillDirection, WeaveMatrix, WeaveParams, WovenFace,
};
use weft_bsdf::{Fabric, FabricParams, Rgb, Vec3};
use weft_core::Pcg32;

fn hemisphere(rng: &mut Pcg32) -> Vec3 {
    let z = rng.next_f64();
    let phi = std::f64::consts::TAU * rng.next_f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
}

const NU: [f64; 2] = [7.0, 5.0];

fn face(key: &str, matrix: WeaveMatrix) -> (FabricParams, WovenFace) {
    let params = weft_bsdf::preset(key).unwrap();
    let weave = WeaveParams::new(matrix, NU[0], NU[1]);
    let face = WovenFace::new(&params, &weave, false, None).unwrap();
    (params, face)
}

/// A footprint at (u, v) whose box is `dx` by `dy` cells.
fn footprint(u: f64, v: f64, dx: f64, dy: f64) -> Footprint {
    Footprint {
        duv: Some([(dx / NU[1]) as f32, 0.0, 0.0, (dy / NU[0]) as f32]),
        ..Footprint::point(u, v)
    }
}

fn bits(c: Rgb) -> [u32; 3] {
    c.to_array().map(f32::to_bits)
}

#[test]
fn limits_are_bit_exact() {
    let mut rng = Pcg32::new(11);
    for key in weft_bsdf::PRESET_KEYS {
        for matrix in [
            WeaveMatrix::plain(),
            WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
            WeaveMatrix::satin(5, None, SatinFace::Warp).unwrap(),
        ] {
            let (params, face) = face(key, matrix.clone());
            let plain = Fabric::new(params).unwrap();
            let (n1, n2) = (matrix.rows() as f64, matrix.cols() as f64);
            for _ in 0..50 {
                let (wi, wo) = (hemisphere(&mut rng), hemisphere(&mut rng));
                let (u, v) = (rng.next_f64() * 3.0 - 1.0, rng.next_f64() * 3.0 - 1.0);
                let point = PatternPoint {
                    x: NU[1] * u,
                    y: NU[0] * v,
                    sigma: [1.0, 1.0],
                };
                let f_pt = face.eval_point(point, wi, wo);
                // (a) all derivatives 0: the point model, bitwise.
                let zero = face.eval(&Footprint::point(u, v), wi, wo);
                assert_eq!(bits(zero), bits(f_pt), "{key} (a)");
                // (c) at most 1/8 cell: one node, bitwise.
                let small = face.eval(&footprint(u, v, 0.124, 0.1), wi, wo);
                assert_eq!(bits(small), bits(f_pt), "{key} (c) small");
                // (b) a repeat covered, or no differentials: the fabric without a weave.
                for fp in [
                    footprint(u, v, n2, n1),
                    footprint(u, v, 3.0 * n2, 1.5 * n1),
                    Footprint {
                        duv: None,
                        ..Footprint::point(u, v)
                    },
                ] {
                    let got = face.eval(&fp, wi, wo);
                    assert_eq!(bits(got), bits(plain.eval(wi, wo)), "{key} (b)");
                    // The sampler too: the far field's own, draw for draw.
                    let (s, p) = (face.sampler(&fp, wo), plain.sampler(wo));
                    let (ul, ud) = (
                        rng.next_f32(),
                        weft_bsdf::Vec2::new(rng.next_f32(), rng.next_f32()),
                    );
                    assert_eq!(s.sample(ul, ud), p.sample(ul, ud), "{key} (b) sample");
                    assert_eq!(s.pdf(wi).to_bits(), p.pdf(wi).to_bits(), "{key} (b) pdf");
                }
                // (e) just below one repeat: continuous in beta.
                let near = face.eval(
                    &footprint(u, v, n2 * (1.0 - 1e-4), n1 * (1.0 - 1e-4)),
                    wi,
                    wo,
                );
                let far = plain.eval(wi, wo);
                for (g, w) in near.to_array().into_iter().zip(far.to_array()) {
                    assert!(
                        (g - w).abs() <= 1e-5 * w.abs() + 1e-12,
                        "{key} (e): {g} vs {w}"
                    );
                }
            }
        }
    }
}

/// (c) Delta_X = 0.3, Delta_Y = 0.2 cells: K = 3 and 2, the mean of the six nodes.
#[test]
fn six_node_footprint_is_the_mean_of_its_nodes() {
    let mut rng = Pcg32::new(12);
    let (_, face) = face(
        "polyester-satin-charmeuse",
        WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap(),
    );
    for _ in 0..100 {
        let (wi, wo) = (hemisphere(&mut rng), hemisphere(&mut rng));
        let (u, v) = (rng.next_f64(), rng.next_f64());
        let got = face.eval(&footprint(u, v, 0.3, 0.2), wi, wo);
        let (x, y) = (NU[1] * u, NU[0] * v);
        let mut want = [0.0f64; 3];
        for l in 0..2 {
            for k in 0..3 {
                let p = PatternPoint {
                    x: x - 0.15 + (k as f64 + 0.5) * 0.1,
                    y: y - 0.1 + (l as f64 + 0.5) * 0.1,
                    sigma: [1.0, 1.0],
                };
                for (s, c) in want.iter_mut().zip(face.eval_point(p, wi, wo).to_array()) {
                    *s += f64::from(c) / 6.0;
                }
            }
        }
        for (g, w) in got.to_array().into_iter().zip(want) {
            assert!(
                (f64::from(g) - w).abs() <= 1e-6 * w.abs() + 1e-12,
                "{wi:?} {wo:?}: {g} vs {w}"
            );
        }
    }
}

/// (d) The mean of F_R over positions is F at every footprint (weave spec 5.5).
#[test]
fn mean_is_preserved_at_every_footprint() {
    let twill = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
    let cases = [
        ("linen-plain", WeaveMatrix::plain(), [0.5, 0.5]),
        ("linen-plain", twill, [0.5, 0.75]),
    ];
    // A 32 x 32 grid per cell (check 7's is 64 x 64): band edges and node offsets
    // still fall on grid lines, in a quarter of the time.
    let m = 32usize;
    for (key, matrix, widths) in cases {
        let mut params = weft_bsdf::preset(key).unwrap();
        let c = matrix.warp_share();
        let [l1, l2] = widths;
        params.threads[0].coverage = (l1 * (1.0 - (1.0 - c) * l2)) as f32;
        params.threads[1].coverage = (l2 * (1.0 - c * l1)) as f32;
        // As in check 7: the grid integrates the curve nearly exactly, so compare with
        // the far field's converged quadrature.
        params.tangent_samples = Some(64);
        let weave = WeaveParams::new(matrix.clone(), NU[0], NU[1]);
        let face = WovenFace::new(&params, &weave, false, Some(widths)).unwrap();
        let (n1, n2) = (matrix.rows(), matrix.cols());
        let mut sizes: Vec<[f64; 2]> = [0.0, 1.0 / 16.0, 0.25, 1.0, 2.0]
            .iter()
            .map(|&d| [d, d])
            .collect();
        for mu in [0.5, 0.75, 0.875] {
            sizes.push([mu * n2 as f64, mu * n1 as f64]);
        }
        let mut rng = Pcg32::new(13);
        let pairs: Vec<(Vec3, Vec3)> = (0..2)
            .map(|_| (hemisphere(&mut rng), hemisphere(&mut rng)))
            .collect();
        for [dx, dy] in sizes {
            let (mut num, mut den) = (0.0f64, 0.0f64);
            for &(wi, wo) in &pairs {
                let mut sum = [0.0f64; 3];
                for gy in 0..n1 * m {
                    for gx in 0..n2 * m {
                        let u = (gx as f64 + 0.5) / m as f64 / NU[1];
                        let v = (gy as f64 + 0.5) / m as f64 / NU[0];
                        let f = face.eval(&footprint(u, v, dx, dy), wi, wo).to_array();
                        for (s, c) in sum.iter_mut().zip(f) {
                            *s += f64::from(c);
                        }
                    }
                }
                let count = (n1 * n2 * m * m) as f64;
                let want = face.far().eval(wi, wo).to_array();
                for k in 0..3 {
                    num += (sum[k] / count - f64::from(want[k])).abs();
                    den += f64::from(want[k]).abs();
                }
            }
            let l1 = num / den;
            println!("{key} footprint {dx} x {dy} cells: relative L1 {l1:.2e}");
            assert!(l1 < 2e-3, "{key} footprint {dx} x {dy}: relative L1 {l1}");
        }
    }
}

/// Check 10 (b): the repeat average of tau_pt is tau_far, here on a midpoint grid whose
/// lines hold the band edges (widths 1/2 and 3/4); and tau_R at mu = 1 is tau_far.
#[test]
fn transmission_averages_to_the_far_field() {
    let twill = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
    let widths = [0.5, 0.75];
    let mut params = weft_bsdf::preset("linen-plain").unwrap();
    let c = twill.warp_share();
    params.threads[0].coverage = (widths[0] * (1.0 - (1.0 - c) * widths[1])) as f32;
    params.threads[1].coverage = (widths[1] * (1.0 - c * widths[0])) as f32;
    let weave = WeaveParams::new(twill, NU[0], NU[1]);
    let face = WovenFace::new(&params, &weave, false, Some(widths)).unwrap();
    let mut rng = Pcg32::new(21);
    let m = 16;
    for _ in 0..20 {
        let wo = hemisphere(&mut rng);
        let mut sum = 0.0f64;
        for gy in 0..3 * m {
            for gx in 0..3 * m {
                let p = PatternPoint {
                    x: (gx as f64 + 0.5) / m as f64,
                    y: (gy as f64 + 0.5) / m as f64,
                    sigma: [1.0, 1.0],
                };
                sum += f64::from(face.transmittance_point(p, wo));
            }
        }
        let mean = sum / (9 * m * m) as f64;
        let far = f64::from(face.transmittance_far(wo));
        assert!((mean - far).abs() <= 1e-5 * far, "{wo:?}: {mean} vs {far}");
        let full = face.transmittance(&footprint(0.1, 0.2, 3.0, 3.0), wo);
        assert_eq!(full.to_bits(), face.transmittance_far(wo).to_bits());
    }
}

/// Check 8, second half: for a warp point, mirroring both directions across the (u, n)
/// plane and negating h gives the same numerator (the across kernel is symmetric).
#[test]
fn across_highlight_mirrors_with_h() {
    let mut rng = Pcg32::new(31);
    for key in weft_bsdf::PRESET_KEYS {
        let params = weft_bsdf::preset(key).unwrap();
        let weave = WeaveParams::new(WeaveMatrix::plain(), 1.0, 1.0);
        let face = WovenFace::new(&params, &weave, false, None).unwrap();
        let albedo = params.threads[0].albedo;
        let mirror = |w: Vec3| Vec3::new(w.x, -w.y, w.z);
        for _ in 0..200 {
            let (wi, wo) = (hemisphere(&mut rng), hemisphere(&mut rng));
            let (s, h) = (rng.next_f64(), 2.0 * rng.next_f64() - 1.0);
            let a = face.thread_numerator(0, s, h, albedo, wi, wo).to_array();
            let b = face
                .thread_numerator(0, s, -h, albedo, mirror(wi), mirror(wo))
                .to_array();
            for c in 0..3 {
                assert!(
                    (a[c] - b[c]).abs() <= 1e-6 * a[c].abs() + 1e-12,
                    "{key}: {a:?} vs mirrored {b:?}"
                );
            }
        }
    }
}
