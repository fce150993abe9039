//! Microfacet distributions as Mitsuba 3 defines them: Beckmann and GGX
//! (Trowbridge-Reitz), isotropic or anisotropic (`alpha_u` along the local x axis,
//! `alpha_v` along y), with Smith's *separable* masking-shadowing `G = G1(wo) G1(wi)`
//! (Beckmann's `G1` by Walter et al.'s rational approximation, as Mitsuba computes it),
//! and two samplers: visible normals (Heitz and d'Eon 2014; GGX by Heitz 2018, Beckmann by
//! Jakob's numerical inversion) or the plain `D(m) cos theta_m` density.
//!
//! Directions are in the local frame with the macro-surface normal +z; `wo` is the
//! direction the normals are seen from (z > 0).

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use weft_core::sample_disk_concentric;

use super::erf::{erf, erfinv};

/// The smallest roughness, as Mitsuba clamps it.
const MIN_ALPHA: f32 = 1e-4;

/// Which normal distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MicrofacetKind {
    /// Beckmann, from Gaussian random surfaces (Mitsuba's default).
    Beckmann,
    /// GGX / Trowbridge-Reitz, long-tailed.
    Ggx,
}

/// A microfacet distribution at one surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    /// Which distribution.
    pub kind: MicrofacetKind,
    /// Roughness along x (>= 1e-4).
    pub alpha_u: f32,
    /// Roughness along y (>= 1e-4).
    pub alpha_v: f32,
    /// Sample visible normals (else `D(m) cos theta_m`).
    pub sample_visible: bool,
}

impl Microfacet {
    /// The distribution `kind` of roughness `alpha_u`, `alpha_v` (clamped to 1e-4 as
    /// Mitsuba does).
    #[inline]
    pub fn new(kind: MicrofacetKind, alpha_u: f32, alpha_v: f32, sample_visible: bool) -> Self {
        Microfacet {
            kind,
            alpha_u: alpha_u.max(MIN_ALPHA),
            alpha_v: alpha_v.max(MIN_ALPHA),
            sample_visible,
        }
    }

    /// Density of microfacet normals `m` (0 below the horizon and where `D cos` < 1e-20,
    /// Mitsuba's guard).
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let cos2 = m.z * m.z;
        let (x, y) = (m.x / au, m.y / av);
        let r = match self.kind {
            MicrofacetKind::Beckmann => {
                (-(x * x + y * y) / cos2).exp() / (PI * au * av * cos2 * cos2)
            }
            MicrofacetKind::Ggx => {
                let s = x * x + y * y + cos2;
                1.0 / (PI * au * av * s * s)
            }
        };
        if r * m.z > 1e-20 { r } else { 0.0 }
    }

    /// Smith's masking of direction `v` by microfacets of normal `m`.
    #[inline]
    pub fn smith_g1(&self, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy2 = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
        if xy2 == 0.0 {
            return 1.0;
        }
        let tan2 = xy2 / (v.z * v.z);
        match self.kind {
            MicrofacetKind::Beckmann => {
                // Walter et al.'s rational fit (< 0.35% error), as Mitsuba.
                let a = 1.0 / tan2.sqrt();
                if a >= 1.6 {
                    1.0
                } else {
                    (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)
                }
            }
            MicrofacetKind::Ggx => 2.0 / (1.0 + (1.0 + tan2).sqrt()),
        }
    }

    /// Separable masking-shadowing of the pair.
    #[inline]
    pub fn g(&self, wo: Vec3, wi: Vec3, m: Vec3) -> f32 {
        self.smith_g1(wo, m) * self.smith_g1(wi, m)
    }

    /// Smith's masking of `v` in closed form: for Beckmann from the exact `Lambda`
    /// (with erf) rather than Mitsuba's rational fit, so that the visible normals'
    /// density it normalises integrates to 1 and matches what the sampler draws.
    #[inline]
    pub fn smith_g1_exact(&self, v: Vec3, m: Vec3) -> f32 {
        if self.kind == MicrofacetKind::Ggx || v.dot(m) * v.z <= 0.0 {
            return self.smith_g1(v, m);
        }
        let xy2 = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
        if xy2 == 0.0 {
            return 1.0;
        }
        // a = cot theta / alpha along v; Lambda = (erf(a) - 1) / 2 + e^(-a^2) / (2 a sqrt pi).
        let a = v.z.abs() / xy2.sqrt();
        let lambda = 0.5 * (erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * PI.sqrt());
        1.0 / (1.0 + lambda)
    }

    /// Density of [`Microfacet::sample`]'s normals `m` seen from `wo`. For visible
    /// normals `D(m) G1(wo) |wo.m| / wo.z`, with the closed-form `G1` (see
    /// [`Microfacet::smith_g1_exact`]; Mitsuba uses its rational fit here too, up to 0.35%
    /// away from what its sampler draws for Beckmann).
    #[inline]
    pub fn pdf(&self, wo: Vec3, m: Vec3) -> f32 {
        let d = self.d(m);
        if self.sample_visible {
            d * self.smith_g1_exact(wo, m) * wo.dot(m).abs() / wo.z
        } else {
            d * m.z
        }
    }

    /// Sample a normal seen from `wo` (z > 0); returns the normal and its density.
    #[inline]
    pub fn sample(&self, wo: Vec3, u: Vec2) -> (Vec3, f32) {
        let m = if self.sample_visible {
            match self.kind {
                MicrofacetKind::Ggx => self.sample_visible_ggx(wo, u),
                MicrofacetKind::Beckmann => self.sample_visible_beckmann(wo, u),
            }
        } else {
            self.sample_all(u)
        };
        (m, self.pdf(wo, m))
    }

    /// GGX visible normals (Heitz 2018): a stretched hemisphere's projected disk.
    fn sample_visible_ggx(&self, wo: Vec3, u: Vec2) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let wh = Vec3::new(au * wo.x, av * wo.y, wo.z).normalize();
        let t1 = if wh.z < 0.99999 {
            Vec3::Z.cross(wh).normalize()
        } else {
            Vec3::X
        };
        let t2 = wh.cross(t1);
        let mut p = sample_disk_concentric(u);
        let h = (1.0 - p.x * p.x).max(0.0).sqrt();
        let s = (1.0 + wh.z) / 2.0;
        p.y = h + s * (p.y - h);
        let pz = (1.0 - p.length_squared()).max(0.0).sqrt();
        let nh = p.x * t1 + p.y * t2 + pz * wh;
        Vec3::new(au * nh.x, av * nh.y, nh.z.max(1e-6)).normalize()
    }

    /// Beckmann visible normals: stretch to alpha = 1, sample the slope distribution seen
    /// at that angle (Jakob 2014, numerical inversion in the erf domain), rotate back and
    /// unstretch.
    fn sample_visible_beckmann(&self, wo: Vec3, u: Vec2) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let ws = Vec3::new(au * wo.x, av * wo.y, wo.z).normalize();
        let sin2 = (1.0 - ws.z * ws.z).max(0.0);
        let (sin_phi, cos_phi) = if sin2 <= 4.0 * f32::EPSILON {
            (0.0, 1.0)
        } else {
            let inv = 1.0 / sin2.sqrt();
            ((ws.y * inv).clamp(-1.0, 1.0), (ws.x * inv).clamp(-1.0, 1.0))
        };
        let slope = beckmann_slope_11(ws.z, u);
        let sx = (cos_phi * slope.x - sin_phi * slope.y) * au;
        let sy = (sin_phi * slope.x + cos_phi * slope.y) * av;
        Vec3::new(-sx, -sy, 1.0).normalize()
    }

    /// Normals of density `D(m) cos theta_m`: the azimuth by the anisotropic inversion,
    /// the polar angle from the distribution's closed-form cdf in `tan^2 theta`.
    fn sample_all(&self, u: Vec2) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let (sin_phi, cos_phi, alpha2) = if au == av {
            let (s, c) = (2.0 * PI * u.y).sin_cos();
            (s, c, au * au)
        } else {
            let t = av / au * (2.0 * PI * u.y).tan();
            let c = (1.0 / (1.0 + t * t).sqrt()).copysign((u.y - 0.5).abs() - 0.25);
            let s = c * t;
            (s, c, 1.0 / ((c / au).powi(2) + (s / av).powi(2)))
        };
        let tan2 = match self.kind {
            MicrofacetKind::Beckmann => -alpha2 * (1.0 - u.x).ln(),
            MicrofacetKind::Ggx => alpha2 * u.x / (1.0 - u.x),
        };
        let cos_theta = 1.0 / (1.0 + tan2).sqrt();
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        Vec3::new(cos_phi * sin_theta, sin_phi * sin_theta, cos_theta)
    }
}

/// The slope of a visible Beckmann normal of unit roughness seen at polar cosine
/// `cos_i`: the x slope by three Newton steps on the visible-slope cdf, parameterised in
/// the erf domain; the y slope is an independent Gaussian.
fn beckmann_slope_11(cos_i: f32, u: Vec2) -> Vec2 {
    const INV_SQRT_PI: f32 = 0.564_189_6;
    let tan_i = (1.0 - cos_i * cos_i).max(0.0).sqrt() / cos_i;
    let cot_i = 1.0 / tan_i;
    let maxval = erf(cot_i);
    let u = u.clamp(Vec2::splat(1e-6), Vec2::splat(1.0 - 1e-6));
    // Initial guess: the exact solution at grazing incidence.
    let mut x = maxval - (maxval + 1.0) * erf((-u.x.ln()).sqrt());
    // The cdf's normalisation.
    let target = u.x * (1.0 + maxval + INV_SQRT_PI * tan_i * (-cot_i * cot_i).exp());
    for _ in 0..3 {
        let slope = erfinv(x);
        let value = 1.0 + x + INV_SQRT_PI * tan_i * (-slope * slope).exp() - target;
        let derivative = 1.0 - slope * tan_i;
        x -= value / derivative;
    }
    Vec2::new(erfinv(x), erfinv(2.0 * u.y - 1.0))
}

/// Reflect `w` about `n` (both pointing away from the surface).
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    -w + 2.0 * w.dot(n) * n
}

#[cfg(test)]
mod tests {
    use super::*;
    use weft_stats::{ChiSquareTest, Pcg32, Quadrature};

    /// Every distribution of the tests: both kinds, isotropic and anisotropic, both
    /// samplers.
    fn distributions() -> Vec<Microfacet> {
        let mut v = Vec::new();
        for kind in [MicrofacetKind::Beckmann, MicrofacetKind::Ggx] {
            for (au, av) in [(0.3, 0.3), (0.1, 0.45), (0.8, 0.8)] {
                for vis in [true, false] {
                    v.push(Microfacet::new(kind, au, av, vis));
                }
            }
        }
        v
    }

    /// D(m) m.z integrates to 1 over the hemisphere, and the visible normals' density to
    /// 1 too (midpoint rule over (cos theta, phi)).
    #[test]
    fn distributions_and_visible_normals_are_normalised() {
        let wo = Vec3::new(0.5, -0.3, 0.6).normalize();
        for m in distributions() {
            let (n_t, n_p) = (800, 400);
            let (mut sum_d, mut sum_v) = (0.0f64, 0.0f64);
            for i in 0..n_t {
                let z = (i as f32 + 0.5) / n_t as f32;
                let r = (1.0 - z * z).sqrt();
                for j in 0..n_p {
                    let phi = 2.0 * PI * (j as f32 + 0.5) / n_p as f32;
                    let n = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                    let w = 2.0 * std::f64::consts::PI / (n_t * n_p) as f64;
                    sum_d += f64::from(m.d(n) * n.z) * w;
                    sum_v += f64::from(m.pdf(wo, n)) * w;
                }
            }
            assert!(
                (sum_d - 1.0).abs() < 2e-3,
                "{m:?}: integral of D cos {sum_d}"
            );
            assert!((sum_v - 1.0).abs() < 2e-3, "{m:?}: pdf integral {sum_v}");
            // Beckmann's rational G1 is within its 0.35% of the closed form.
            for n in [Vec3::Z, Vec3::new(0.3, 0.1, 0.9).normalize()] {
                let (g, ge) = (m.smith_g1(wo, n), m.smith_g1_exact(wo, n));
                assert!(
                    (g - ge).abs() <= 3.5e-3 * ge,
                    "{m:?}: G1 {g} vs closed form {ge}"
                );
            }
        }
    }

    /// Hand values: at normal incidence D(z) = 1 / (pi au av) for both kinds; G1 of the
    /// normal is 1.
    #[test]
    fn hand_values() {
        for kind in [MicrofacetKind::Beckmann, MicrofacetKind::Ggx] {
            let m = Microfacet::new(kind, 0.2, 0.5, true);
            assert!((m.d(Vec3::Z) - 1.0 / (PI * 0.1)).abs() < 1e-4);
            assert_eq!(m.smith_g1(Vec3::Z, Vec3::Z), 1.0);
            assert_eq!(m.smith_g1(Vec3::Z, -Vec3::Z), 0.0);
        }
        // GGX G1 at tan theta = 1 / alpha: 2 / (1 + sqrt 2).
        let m = Microfacet::new(MicrofacetKind::Ggx, 0.5, 0.5, true);
        let v = Vec3::new(2.0, 0.0, 1.0).normalize();
        assert!((m.smith_g1(v, Vec3::Z) - 2.0 / (1.0 + 2f32.sqrt())).abs() < 1e-6);
    }

    /// Chi-square of the plain normal sampler against `pdf` (1% family-wise, Sidak over
    /// the tests here). Visible normals are tested through the directions they reflect
    /// (the conductor's tests): their density ends at a great circle, which cuts cells
    /// into slivers that the quadrature's nodes can miss.
    #[test]
    fn normal_sampling_matches_pdf() {
        let all: Vec<_> = distributions()
            .into_iter()
            .filter(|m| !m.sample_visible)
            .collect();
        let wos = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.6, 0.3, 0.5).normalize(),
            Vec3::new(-0.9, 0.2, 0.12).normalize(),
        ];
        let count = (all.len() * wos.len()) as u32;
        let mut failed = Vec::new();
        for (k, m) in all.iter().enumerate() {
            for (j, &wo) in wos.iter().enumerate() {
                let test = ChiSquareTest {
                    resolution: (21, 41),
                    sample_count: 200_000,
                    quadrature: Quadrature::GaussLegendre(4),
                    test_count: count,
                    seed: (k * 7 + j) as u64,
                    ..Default::default()
                };
                let r = test.run_sphere(
                    |rng: &mut Pcg32| {
                        let u = Vec2::new(rng.next_f32(), rng.next_f32());
                        let (n, pdf) = m.sample(wo, u);
                        (pdf > 0.0).then(|| n.to_array().map(f64::from))
                    },
                    |d: [f64; 3]| {
                        let n = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
                        if n.z <= 0.0 {
                            0.0
                        } else {
                            f64::from(m.pdf(wo, n))
                        }
                    },
                );
                if !r.passed {
                    failed.push(format!("{m:?} wo {wo}: {r}"));
                }
            }
        }
        assert!(failed.is_empty(), "{}", failed.join("\n"));
    }
}
