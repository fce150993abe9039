//! Chi-square goodness-of-fit tests of `Fabric::sample` against `Fabric::pdf` (issue 3),
//! in the style of pbrt-v4 and Mitsuba 3, with `weft_stats`'s harness: 10^6 sampler calls
//! per test into an odd-resolution (theta, phi) histogram over the sphere, expected counts
//! from `pdf` integrated over each cell with Gauss-Legendre sub-cell quadrature, cells
//! expected below 5 pooled, failed samples (`None`) as a category of their own (so `pdf`
//! must integrate to the share of calls that return a direction), and a Sidak-corrected
//! family-wise significance of 1% over every positive test in this file.
//!
//! The samples come from `Fabric::sampler(wo)`, which precomputes the per-node table
//! once; `sampler_matches_fabric_sample` proves it returns bit for bit what
//! `Fabric::sample` and `Fabric::pdf` return, so the test covers both.
//!
//! Negative controls run the same harness with a pdf that is wrong by a factor 1.1, or
//! built with `gamma_s` 20% too wide, and must fail: the harness can reject.

use weft_bsdf::{Cloth, Fabric, PRESET_KEYS, Vec2, Vec3};
use weft_stats::{ChiSquareResult, ChiSquareTest, Pcg32, Quadrature};

/// Polar angles of `wo`, degrees, at the azimuth [`WO_PHI`].
const WO_THETA: [f64; 5] = [0.0, 30.0, 60.0, 75.0, 85.0];
/// An azimuth off every axis of the thread frame, degrees.
const WO_PHI: f64 = 20.0;
/// Positive tests in the Sidak family: every preset at every polar angle, and the cloth
/// tests.
const TEST_COUNT: u32 = (PRESET_KEYS.len() * WO_THETA.len()) as u32 + CLOTH_TESTS;
const CLOTH_TESTS: u32 = 2;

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
        // Cells of 4.6 x 4.6 degrees: the sharpest lobe (satin, gamma_s = 2.5 degrees,
        // so 5 degrees in theta_i) spans several cells, and Gauss-Legendre 6 x 6 per cell
        // integrates it to far below the counting noise.
        resolution: (39, 79),
        sample_count: 1_000_000,
        quadrature: Quadrature::GaussLegendre(6),
        significance: 0.01,
        test_count: TEST_COUNT,
        seed,
        ..Default::default()
    }
}

fn draw(rng: &mut Pcg32) -> (f32, Vec2) {
    let u = rng.next_f32();
    let v = Vec2::new(rng.next_f32(), rng.next_f32());
    (u, v)
}

fn run_fabric(
    fabric: &Fabric,
    pdf_of: &Fabric,
    scale: f64,
    wo: Vec3,
    seed: u64,
) -> ChiSquareResult {
    let sampler = fabric.sampler(wo);
    let pdf_sampler = pdf_of.sampler(wo);
    harness(seed).run_sphere(
        |rng: &mut Pcg32| {
            let (u, v) = draw(rng);
            sampler.sample_wi(u, v).map(|w| w.to_array())
        },
        |d: [f64; 3]| {
            let wi = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
            scale * f64::from(pdf_sampler.pdf(wi))
        },
    )
}

fn check_preset(key: &str, index: u64) {
    let fabric = Fabric::preset(key).unwrap();
    let mut failures = Vec::new();
    for (k, &theta) in WO_THETA.iter().enumerate() {
        let wo = dir(theta, WO_PHI);
        let result = run_fabric(&fabric, &fabric, 1.0, wo, 1000 * index + k as u64);
        if !result.passed {
            failures.push(format!(
                "{key}, wo at theta = {theta} deg, phi = {WO_PHI} deg:\n{result}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn chi2_linen_plain() {
    check_preset("linen-plain", 0);
}

#[test]
fn chi2_silk_crepe_de_chine() {
    check_preset("silk-crepe-de-chine", 1);
}

#[test]
fn chi2_polyester_satin_charmeuse() {
    check_preset("polyester-satin-charmeuse", 2);
}

#[test]
fn chi2_polyester_satin_charmeuse_back() {
    check_preset("polyester-satin-charmeuse-back", 3);
}

#[test]
fn chi2_silk_shot() {
    check_preset("silk-shot", 4);
}

#[test]
fn chi2_velvet() {
    check_preset("velvet", 5);
}

#[test]
fn every_preset_has_a_chi2_test() {
    // The tests above are one per preset; a new preset must get one.
    assert_eq!(
        PRESET_KEYS.len(),
        6,
        "add a chi2_<preset> test for the new preset"
    );
}

fn satin_cloth() -> Cloth {
    let mut cloth = Cloth::new(Fabric::preset("polyester-satin-charmeuse").unwrap());
    cloth.back = Fabric::preset("polyester-satin-charmeuse-back").unwrap();
    cloth.rotation = 35f32.to_radians();
    cloth
}

/// Shading-frame `wo` of the cloth tests: one on the back side, one on the front.
const CLOTH_WO: [(&str, [f32; 3]); CLOTH_TESTS as usize] =
    [("back", [0.3, -0.4, -0.866]), ("front", [-0.5, 0.2, 0.7])];

/// The cloth's samples on the back side and with a rotated thread frame, against
/// `Cloth::pdf` (which maps with `Cloth::side`): the inverse frame map must be right for
/// the density to match. The samples are the facing fabric's mapped with
/// `Cloth::from_local`, which `cloth_sample_is_the_mapped_fabric_sample` proves is what
/// `Cloth::sample` returns.
#[test]
fn chi2_cloth_back_side_and_rotation() {
    let cloth = satin_cloth();
    let mut failures = Vec::new();
    for (k, (side, wo)) in CLOTH_WO.into_iter().enumerate() {
        let wo = Vec3::from_array(wo).normalize();
        let back = wo.z < 0.0;
        let (fabric, to_local) = cloth.side(wo, wo).unwrap();
        let sampler = fabric.sampler(to_local(wo));
        let result = harness(7000 + k as u64).run_sphere(
            |rng: &mut Pcg32| {
                let (u, v) = draw(rng);
                sampler
                    .sample_wi(u, v)
                    .map(|w| cloth.from_local(back, w).to_array())
            },
            |d: [f64; 3]| {
                let wi = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
                f64::from(cloth.pdf(wi, wo))
            },
        );
        if !result.passed {
            failures.push(format!("cloth, {side}, wo = {wo}:\n{result}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn cloth_sample_is_the_mapped_fabric_sample() {
    let cloth = satin_cloth();
    let mut rng = Pcg32::new(11);
    for (side, wo) in CLOTH_WO {
        let wo = Vec3::from_array(wo).normalize();
        let back = wo.z < 0.0;
        let (fabric, to_local) = cloth.side(wo, wo).unwrap();
        for _ in 0..5000 {
            let (u, v) = draw(&mut rng);
            let got = cloth.sample(wo, u, v);
            let want = fabric
                .sample(to_local(wo), u, v)
                .map(|s| weft_bsdf::BsdfSample {
                    wi: cloth.from_local(back, s.wi),
                    ..s
                });
            assert_eq!(got, want, "{side}");
            if let Some(s) = got {
                // On the side of wo, mapped back exactly, and consistent with eval and pdf.
                assert!(
                    s.wi.z * wo.z >= 0.0,
                    "{side}: wi = {} on the other side",
                    s.wi
                );
                assert!(
                    (to_local(s.wi) - fabric.sample(to_local(wo), u, v).unwrap().wi).length()
                        < 1e-6
                );
                let pdf = cloth.pdf(s.wi, wo);
                assert!(
                    (pdf - s.pdf).abs() <= 1e-4 * s.pdf,
                    "{side}: pdf {pdf} vs {}",
                    s.pdf
                );
                let f = cloth.eval(s.wi, wo);
                assert!(
                    (f - s.weight * s.pdf).abs().max_element() <= 1e-4 * f.max_element() + 1e-12
                );
            }
        }
    }
}

/// Negative control: the right sampler against its pdf times 1.1 must fail.
#[test]
fn chi2_rejects_pdf_scaled_by_1_1() {
    for key in ["linen-plain", "polyester-satin-charmeuse"] {
        let fabric = Fabric::preset(key).unwrap();
        let result = run_fabric(&fabric, &fabric, 1.1, dir(30.0, WO_PHI), 99);
        assert!(
            !result.passed,
            "{key}: a pdf scaled by 1.1 passed:\n{result}"
        );
    }
}

/// Negative control: the pdf of a fabric whose `gamma_s` is 20% wider than the sampled
/// one's must fail. Not linen: its surface lobe (gamma_s = 12 degrees) is a quarter of
/// its energy and barely narrower than the foreshortening, so 20% there is within the
/// noise of 10^6 samples (p = 2e-3 against the threshold 3e-4).
#[test]
fn chi2_rejects_gamma_s_off_by_20_percent() {
    for key in [
        "silk-crepe-de-chine",
        "polyester-satin-charmeuse",
        "silk-shot",
    ] {
        let fabric = Fabric::preset(key).unwrap();
        let mut params = weft_bsdf::preset(key).unwrap();
        for t in &mut params.threads {
            t.gamma_s *= 1.2;
        }
        let wrong = Fabric::new(params).unwrap();
        let result = run_fabric(&fabric, &wrong, 1.0, dir(30.0, WO_PHI), 98);
        assert!(
            !result.passed,
            "{key}: a pdf with gamma_s x 1.2 passed:\n{result}"
        );
    }
}

/// `Fabric::sampler(wo)` is a cache, not another sampler: the same random numbers give
/// the same samples, bit for bit, and the same pdf. Every preset (whose nodes
/// `Fabric::sample` keeps on the stack) and a fabric with too many nodes for that (which
/// it recomputes in each pass).
#[test]
fn sampler_matches_fabric_sample() {
    let mut rng = Pcg32::new(5);
    let mut fabrics: Vec<(String, Fabric)> = PRESET_KEYS
        .iter()
        .map(|key| (key.to_string(), Fabric::preset(key).unwrap()))
        .collect();
    let mut many = weft_bsdf::preset("polyester-satin-charmeuse").unwrap();
    many.tangent_samples = Some(40);
    let many = Fabric::new(many).unwrap();
    assert!(many.nodes(0).len() + many.nodes(1).len() > 100);
    fabrics.push(("satin with 40 nodes per segment".into(), many));
    for (key, fabric) in &fabrics {
        for &theta in &WO_THETA {
            let wo = dir(theta, WO_PHI);
            let sampler = fabric.sampler(wo);
            for _ in 0..2000 {
                let (u, v) = draw(&mut rng);
                let a = fabric.sample(wo, u, v);
                let b = sampler.sample(u, v);
                assert_eq!(a, b, "{key}, wo = {wo}, u = {u}, v = {v}");
                assert_eq!(sampler.sample_wi(u, v), a.map(|s| s.wi));
                if let Some(s) = a {
                    assert_eq!(
                        fabric.pdf(s.wi, wo),
                        s.pdf,
                        "{key}, wo = {wo}, wi = {}",
                        s.wi
                    );
                    assert_eq!(sampler.pdf(s.wi), s.pdf);
                }
            }
        }
    }
}
