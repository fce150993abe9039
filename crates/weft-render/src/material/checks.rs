//! The property checks every material's tests run on its models, through [`Bsdf`] (with
//! its guards) in the identity frame: a chi-square test of `sample` against `pdf`,
//! `pdf > 0` wherever `eval > 0`, `weight x pdf = eval` for every sample with a density,
//! reciprocity of `eval / |cos theta_i|` and a white-furnace estimate of the albedo.
//!
//! Delta-lobe samples are the chi-square harness's failed samples (a category of their
//! own), so `pdf` must integrate to the share of samples with a density.

use glam::{Vec2, Vec3};
use weft_core::Frame;
use weft_stats::{ChiSquareTest, Pcg32, Quadrature, RunningStats};

use super::{Bsdf, BsdfScratch, MaterialBxdf};

/// The local frame as world frame.
const IDENTITY: Frame = Frame {
    x: Vec3::X,
    y: Vec3::Y,
    z: Vec3::Z,
};

/// The outgoing directions the checks look from: normal, oblique, grazing, and below the
/// surface (every material is two-sided).
pub(crate) fn outgoing() -> [Vec3; 4] {
    [
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.5, 0.3, 0.75).normalize(),
        Vec3::new(-0.8, 0.5, 0.15).normalize(),
        Vec3::new(0.3, -0.6, -0.6).normalize(),
    ]
}

fn uniform_sphere(rng: &mut Pcg32) -> Vec3 {
    weft_core::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()))
}

/// Chi-square test of `bxdf`'s sampler from `wo` against its pdf, one of `test_count`
/// tests (1% family-wise); panics with the report when it fails.
pub(crate) fn chi2(bxdf: MaterialBxdf, wo: Vec3, test_count: u32, seed: u64) {
    let mut scratch = BsdfScratch::default();
    let bsdf = Bsdf::new(bxdf, IDENTITY, wo, &mut scratch);
    let test = ChiSquareTest {
        resolution: (31, 61),
        sample_count: 300_000,
        // 6 x 6 nodes a cell: where a density ends at a curve (microfacets turning
        // away), fewer nodes can miss the sliver of a cell it covers.
        quadrature: Quadrature::GaussLegendre(6),
        test_count,
        seed,
        ..Default::default()
    };
    let r = test.run_sphere(
        |rng: &mut Pcg32| {
            let u = rng.next_f32();
            let s = bsdf.sample(u, Vec2::new(rng.next_f32(), rng.next_f32()))?;
            (!s.specular).then(|| s.wi.to_array().map(f64::from))
        },
        |d: [f64; 3]| f64::from(bsdf.pdf(Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32))),
    );
    assert!(r.passed, "{bxdf:?} wo {wo}: {r}");
}

/// `pdf > 0` wherever `eval > 0` (random pairs), and `weight x pdf = eval` for every
/// sample with a density (relative 1e-4, absolute 1e-6).
pub(crate) fn consistency(bxdf: MaterialBxdf, wo: Vec3) {
    let mut scratch = BsdfScratch::default();
    let bsdf = Bsdf::new(bxdf, IDENTITY, wo, &mut scratch);
    let mut rng = Pcg32::new(17);
    for _ in 0..4000 {
        let wi = uniform_sphere(&mut rng);
        let e = bsdf.eval(wi);
        assert!(
            e.is_finite() && e.min_element() >= 0.0,
            "{bxdf:?}: eval {e}"
        );
        if e.max_element() > 0.0 {
            let p = bsdf.pdf(wi);
            assert!(
                p > 0.0,
                "{bxdf:?}: eval {e} but pdf {p} at wi {wi}, wo {wo}"
            );
        }
        let u = rng.next_f32();
        let Some(s) = bsdf.sample(u, Vec2::new(rng.next_f32(), rng.next_f32())) else {
            continue;
        };
        assert!(
            s.weight.is_finite() && s.weight.min_element() >= 0.0,
            "{s:?}"
        );
        if s.specular {
            continue;
        }
        let (e, p) = (bsdf.eval(s.wi), bsdf.pdf(s.wi));
        assert!(
            (p - s.pdf).abs() <= 1e-4 * p.max(1.0),
            "{bxdf:?}: sampled pdf {} vs pdf {p} at wi {}, wo {wo}",
            s.pdf,
            s.wi
        );
        let diff = (s.weight * s.pdf - e).abs().max_element();
        assert!(
            diff <= 1e-4 * e.max_element() + 1e-6,
            "{bxdf:?}: weight x pdf {} vs eval {e} at wi {}, wo {wo}",
            s.weight * s.pdf,
            s.wi
        );
    }
}

/// `eval(wi, wo) / |wi.z| = eval(wo, wi) / |wo.z|` on random pairs (relative 1e-4).
pub(crate) fn reciprocity(bxdf: MaterialBxdf) {
    let mut rng = Pcg32::new(23);
    for _ in 0..4000 {
        let (a, b) = (uniform_sphere(&mut rng), uniform_sphere(&mut rng));
        let fab = bxdf.eval(a, b) / a.z.abs();
        let fba = bxdf.eval(b, a) / b.z.abs();
        let d = (fab - fba).abs().max_element();
        assert!(
            d <= 1e-4 * fab.max_element().max(fba.max_element()) + 1e-6,
            "{bxdf:?}: f({a}, {b}) = {fab} but f({b}, {a}) = {fba}"
        );
    }
}

/// The albedo seen from `wo`, by the mean sample weight (first channel) of `n` samples,
/// as (mean, standard error).
pub(crate) fn albedo(bxdf: MaterialBxdf, wo: Vec3, n: usize) -> (f64, f64) {
    let mut scratch = BsdfScratch::default();
    let bsdf = Bsdf::new(bxdf, IDENTITY, wo, &mut scratch);
    let mut rng = Pcg32::new(29);
    let stats: RunningStats = (0..n)
        .map(|_| {
            let u = rng.next_f32();
            bsdf.sample(u, Vec2::new(rng.next_f32(), rng.next_f32()))
                .map_or(0.0, |s| f64::from(s.weight.x))
        })
        .collect();
    (stats.mean(), stats.std_error())
}

/// Two estimates of the directional albedo seen from one direction, per channel, each
/// as (mean, standard error). Both measure energy: a sample that crosses an interface of
/// index `eta` (inside below the surface) has its radiance weight multiplied back by the
/// compression `(eta_wi / eta_wo)^2` it carries.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Furnace {
    /// The mean sample weight.
    pub sampled: [(f64, f64); 3],
    /// The same integral without the sampler's density: `eval` at uniformly distributed
    /// directions times 4 pi, plus the delta lobes' sample weights (which have no
    /// `eval`).
    pub integrated: [(f64, f64); 3],
}

impl Furnace {
    /// Whether both estimates are at most `1` within `k` standard errors (and 1e-6), in
    /// every channel.
    pub fn at_most_one(&self, k: f64) -> bool {
        self.sampled
            .iter()
            .chain(&self.integrated)
            .all(|&(a, se)| a <= 1.0 + k * se + 1e-6)
    }

    /// Whether both estimates equal `expect` within `k` standard errors (and 1e-6) in
    /// every channel.
    pub fn equals(&self, expect: [f64; 3], k: f64) -> bool {
        [self.sampled, self.integrated]
            .iter()
            .all(|e| (0..3).all(|c| (e[c].0 - expect[c]).abs() <= k * e[c].1 + 1e-6))
    }

    /// Whether the two estimates agree within `k` of their combined standard error.
    pub fn consistent(&self, k: f64) -> bool {
        (0..3).all(|c| {
            let ((a, sa), (b, sb)) = (self.sampled[c], self.integrated[c]);
            (a - b).abs() <= k * (sa * sa + sb * sb).sqrt() + 1e-6
        })
    }
}

/// [`Furnace`] of `bxdf` seen from `wo` with `n` samples of each estimator; `eta`: the
/// index of the interface the material is (`None` for a surface that does not bend
/// light into another medium: a thin sheet's transmission stays in the same medium).
pub(crate) fn furnace(bxdf: MaterialBxdf, wo: Vec3, eta: Option<f32>, n: usize) -> Furnace {
    let mut scratch = BsdfScratch::default();
    let bsdf = Bsdf::new(bxdf, IDENTITY, wo, &mut scratch);
    // Radiance leaving towards wi's side, in units of the radiance arriving from wo's.
    let compression = |wi: Vec3| match eta {
        Some(eta) if wi.z * wo.z < 0.0 => {
            let ratio = if wi.z < 0.0 { eta } else { 1.0 / eta };
            f64::from(ratio * ratio)
        }
        _ => 1.0,
    };
    let mut rng = Pcg32::new(31);
    let mut sampled = [RunningStats::default(); 3];
    let mut delta = [RunningStats::default(); 3];
    let mut uniform = [RunningStats::default(); 3];
    for _ in 0..n {
        let u = rng.next_f32();
        let s = bsdf.sample(u, Vec2::new(rng.next_f32(), rng.next_f32()));
        let (w, is_delta) = s.map_or((Vec3::ZERO, false), |s| {
            (s.weight * compression(s.wi) as f32, s.specular)
        });
        let wi = uniform_sphere(&mut rng);
        let e = bsdf.eval(wi) * (4.0 * std::f32::consts::PI * compression(wi) as f32);
        for c in 0..3 {
            sampled[c].push(f64::from(w[c]));
            delta[c].push(if is_delta { f64::from(w[c]) } else { 0.0 });
            uniform[c].push(f64::from(e[c]));
        }
    }
    let stats = |s: &RunningStats| (s.mean(), s.std_error());
    Furnace {
        sampled: sampled.each_ref().map(stats),
        integrated: [0, 1, 2].map(|c| {
            let ((a, sa), (b, sb)) = (stats(&delta[c]), stats(&uniform[c]));
            (a + b, (sa * sa + sb * sb).sqrt())
        }),
    }
}

/// Every check on `bxdf` (chi-square from each of [`outgoing`], as tests `seed..` of a
/// family of `test_count`): consistency, reciprocity if `reciprocal`, and an albedo
/// at most 1 (within 4 standard errors) from each direction.
pub(crate) fn all(bxdf: MaterialBxdf, reciprocal: bool, test_count: u32, seed: u64) {
    for (k, wo) in outgoing().into_iter().enumerate() {
        if bxdf.flags().has_density() {
            chi2(bxdf, wo, test_count, seed + k as u64);
        }
        consistency(bxdf, wo);
        let (a, se) = albedo(bxdf, wo, 50_000);
        assert!(
            a <= 1.0 + 4.0 * se + 1e-6,
            "{bxdf:?}: albedo {a} +- {se} from {wo}"
        );
    }
    if reciprocal {
        reciprocity(bxdf);
    }
}

/// How many chi-square tests [`all`] runs on a model with a density.
pub(crate) const TESTS_PER_MODEL: u32 = 4;
