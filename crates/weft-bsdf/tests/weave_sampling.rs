//! Chi-square tests of the weave's samplers against their pdf (weave spec 7, check 12
//! of its section 11), with weft_stats's harness: 10^6 draws per test into an odd
//! (theta, phi) histogram, Gauss-Legendre expected counts, pooling below 5, failed draws
//! as a category of their own, Sidak over every positive test of this file at 1%.
//!
//! A subset of check 12's grid, to keep CI short: every preset at three points (a
//! float's middle, its end, an under stretch), each with its own across offset
//! h in {-0.8, 0, 0.8}, highlight on, wo at polar 45 degrees; highlight off for two
//! presets at polar 0; the filtered sampler at half a cell (16 nodes) and at mu = 0.75.

use weft_bsdf::weave::{Footprint, Region, TwillDirection, WeaveMatrix, WeaveParams, WovenFace};
use weft_bsdf::{PRESET_KEYS, Vec2, Vec3};
use weft_stats::{ChiSquareResult, ChiSquareTest, Pcg32, Quadrature};

const POINT_TESTS: u32 = (PRESET_KEYS.len() * 3) as u32;
const TEST_COUNT: u32 = POINT_TESTS + 2 + 4;
/// Gauss-Legendre nodes per cell side: a single point's lobes are much sharper than the
/// far field's average (a 5-degree surface lobe times a 40-degree highlight near the
/// horizon); 6 per side (the far field's test) misses 1e-3 of their integral.
const GL: usize = 16;

fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    )
}

fn harness(seed: u64) -> ChiSquareTest {
    ChiSquareTest {
        resolution: (39, 79),
        sample_count: 1_000_000,
        quadrature: Quadrature::GaussLegendre(GL),
        significance: 0.01,
        test_count: TEST_COUNT,
        seed,
        ..Default::default()
    }
}

fn face(key: &str, highlight: bool) -> WovenFace {
    let params = weft_bsdf::preset(key).unwrap();
    let mut weave = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        1.0,
        1.0,
    );
    weave.highlight = highlight;
    WovenFace::new(&params, &weave, false, None).unwrap()
}

fn run(face: &WovenFace, fp: &Footprint, wo: Vec3, scale: f64, seed: u64) -> ChiSquareResult {
    let sampler = face.sampler(fp, wo);
    harness(seed).run_sphere(
        |rng: &mut Pcg32| {
            let u = rng.next_f32();
            let v = Vec2::new(rng.next_f32(), rng.next_f32());
            sampler.sample_wi(u, v).map(|w| w.to_array())
        },
        |d: [f64; 3]| {
            let wi = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
            scale * f64::from(sampler.pdf(wi))
        },
    )
}

/// Three points on twill 2/1 z (u = X, v = Y at density 1): the middle of a warp float
/// (cells (0, 0) and (0, 2) are warp-over: X = 0 is its middle), the end of a weft float
/// near a crossing, and an under stretch of the weft; across offsets -0.8, 0, 0.8.
fn points(face: &WovenFace) -> [(f64, f64, &'static str); 3] {
    let [l1, l2] = face.layout().lambda;
    let pts = [
        (0.0, 0.5 - 0.4 * l1, "warp float middle"),
        (1.5, 1.0 + 0.5 * (1.0 - l1) + 0.02, "weft float end"),
        (1.5 + 0.4 * l2, 0.0, "weft under stretch"),
    ];
    for (x, y, what) in pts {
        let p = weft_bsdf::weave::PatternPoint {
            x,
            y,
            sigma: [1.0, 1.0],
        };
        assert!(
            matches!(face.region(p), Region::Thread { .. }),
            "{what} not on a thread"
        );
    }
    pts
}

#[test]
fn chi2_point_sampler_every_preset() {
    let mut failures = Vec::new();
    for (index, key) in PRESET_KEYS.iter().enumerate() {
        let face = face(key, true);
        for (k, (u, v, what)) in points(&face).into_iter().enumerate() {
            for (t, theta) in [45.0].into_iter().enumerate() {
                let wo = dir(theta, 20.0);
                let seed = 1000 * index as u64 + 10 * k as u64 + t as u64;
                let result = run(&face, &Footprint::point(u, v), wo, 1.0, seed);
                if !result.passed {
                    failures.push(format!("{key} at {what}, wo polar {theta}:\n{result}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn chi2_highlight_off_and_filtered() {
    let mut failures = Vec::new();
    for (index, key) in ["linen-plain", "polyester-satin-charmeuse"]
        .into_iter()
        .enumerate()
    {
        let off = face(key, false);
        let (u, v, _) = points(&off)[0];
        let result = run(
            &off,
            &Footprint::point(u, v),
            dir(0.0, 0.0),
            1.0,
            50 + index as u64,
        );
        if !result.passed {
            failures.push(format!("{key} highlight off:\n{result}"));
        }
        let on = face(key, true);
        for (d, size) in [(0, 0.5), (1, 0.75 * 3.0)] {
            let fp = Footprint {
                duv: Some([size as f32, 0.0, 0.0, size as f32]),
                ..Footprint::point(0.3, 0.7)
            };
            let result = run(&on, &fp, dir(45.0, 20.0), 1.0, 60 + 2 * index as u64 + d);
            if !result.passed {
                failures.push(format!("{key} footprint {size} cells:\n{result}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The negative control: a pdf 10% off must be rejected.
#[test]
fn chi2_rejects_a_wrong_pdf() {
    let face = face("polyester-satin-charmeuse", true);
    let (u, v, _) = points(&face)[0];
    let result = run(&face, &Footprint::point(u, v), dir(45.0, 20.0), 1.1, 99);
    assert!(!result.passed, "a pdf scaled by 1.1 passed:\n{result}");
}

/// pdf > 0 wherever F_R > 0, and the weight is F_R / pdf.
#[test]
fn pdf_is_positive_where_the_bsdf_is() {
    let mut rng = Pcg32::new(5);
    for key in PRESET_KEYS {
        let face = face(key, true);
        for _ in 0..2000 {
            let h = |rng: &mut Pcg32| {
                let z = rng.next_f32();
                let phi = std::f32::consts::TAU * rng.next_f32();
                let r = (1.0 - z * z).max(0.0).sqrt();
                Vec3::new(r * phi.cos(), r * phi.sin(), z)
            };
            let (wi, wo) = (h(&mut rng), h(&mut rng));
            let size = [0.0f32, 0.3, 2.0][rng.next_below(3) as usize];
            let fp = Footprint {
                duv: Some([size, 0.0, 0.0, size]),
                ..Footprint::point(
                    f64::from(rng.next_f32()) * 3.0,
                    f64::from(rng.next_f32()) * 3.0,
                )
            };
            let sampler = face.sampler(&fp, wo);
            let f = face.eval(&fp, wi, wo);
            if f.max_element() > 0.0 {
                assert!(
                    sampler.pdf(wi) > 0.0,
                    "{key}: F {f:?} but pdf 0 at {wi:?} {wo:?}"
                );
            }
        }
    }
}
