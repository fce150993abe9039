//! Importance sampling of the point model and of the filtered BSDF (weave spec section
//! 7), with the exact density of what is drawn.
//!
//! A thread node has four lobes, each chosen in proportion to an energy estimate: the
//! surface lobe (`theta_i` a truncated normal about the mirror angle `-theta_o` of width
//! `2 gamma_s`; the azimuth from the across highlight, `gamma*` a truncated normal about
//! `gamma(h)` of width `sigma_h` and `phi_i = 2 gamma* - phi_o`, or `cos(phi_i) / 2`
//! without the highlight), the volume lobe (`2 gamma_v`, azimuth `cos(phi_i) / 2`), the
//! diffuse lobe (cosine about the thread normal) and the defensive cosine about `n`
//! (share [`crate::DEFENSIVE_SHARE`]). A gap node samples the cosine about `n`. The
//! filtered sampler is the mixture of weave spec 7.3 over the footprint's nodes and the
//! far field's own sampler. Draws below the surface fail (`None`), as in the far field.

use super::curve::erf64;
use super::face::{PatternPoint, WovenFace};
use super::filter::Footprint;
use super::layout::Region;
use crate::fabric::FabricSampler;
use crate::frame::{NodeDir, NodeFrame, SetDir};
use crate::warp::{TruncatedNormal, cosine_hemisphere};
use crate::{BsdfSample, DEFENSIVE_SHARE, Rgb, Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2};

/// Below this `cos(theta_i)` a Gaussian draw is thinned by `cos(theta_i) / COS_ACCEPT`,
/// which keeps the densities bounded near the thread tangent (as the far field does).
const COS_ACCEPT: f32 = 0.173_648_18;
/// A highlight azimuth whose truncated mass is below this is not sampled (the surface
/// lobe then draws `cos(phi_i) / 2`); its energy there is below 1e-6 of the lobe's.
const MIN_HIGHLIGHT_MASS: f64 = 1e-6;
/// The most footprint nodes: K_max = 8 along both axes.
pub const MAX_NODES: usize = 64;

/// The highlight azimuth: `gamma*` normal about `mean` of width `sigma`, truncated to
/// `[lo, hi]`, in f64.
#[derive(Debug, Clone, Copy, Default)]
struct Highlight {
    mean: f64,
    sigma: f64,
    lo: f64,
    erf_lo: f64,
    erf_span: f64,
}

impl Highlight {
    fn new(mean: f64, sigma: f64, lo: f64, hi: f64) -> Option<Highlight> {
        let r = sigma * std::f64::consts::SQRT_2;
        let erf_lo = erf64((lo - mean) / r);
        let erf_span = erf64((hi - mean) / r) - erf_lo;
        (0.5 * erf_span >= MIN_HIGHLIGHT_MASS).then_some(Highlight {
            mean,
            sigma,
            lo,
            erf_lo,
            erf_span,
        })
    }

    fn density(&self, g: f64) -> f64 {
        let d = (g - self.mean) / self.sigma;
        (-0.5 * d * d).exp()
            / (self.sigma * (2.0 * std::f64::consts::PI).sqrt() * 0.5 * self.erf_span)
    }

    fn sample(&self, u: f64) -> f64 {
        let y = self.erf_lo + u * self.erf_span;
        // erf^-1(y) by Newton's method from the f32 approximation, kept inside a
        // bisection bracket so that it cannot run off where erf is flat.
        let (mut lo, mut hi) = (-6.0f64, 6.0f64);
        let guess = f64::from(crate::warp::erf_inv(y as f32));
        let mut x = if guess.is_finite() {
            guess.clamp(lo, hi)
        } else {
            0.0
        };
        for _ in 0..60 {
            let f = erf64(x) - y;
            if f > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let next = x - f / (std::f64::consts::FRAC_2_SQRT_PI * (-x * x).exp());
            let next = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if (next - x).abs() < 1e-13 {
                x = next;
                break;
            }
            x = next;
        }
        let g = self.mean + x * self.sigma * std::f64::consts::SQRT_2;
        g.clamp(self.lo, self.lo + std::f64::consts::FRAC_PI_2)
    }
}

/// One node of a footprint seen from `wo`: its lobes and their energies.
#[derive(Debug, Clone, Copy)]
struct NodeSampler {
    /// `None` for a gap node.
    thread: Option<ThreadLobes>,
    /// Total energy estimate E_m.
    energy: f32,
}

#[derive(Debug, Clone, Copy)]
struct ThreadLobes {
    set: usize,
    frame: NodeFrame,
    phi_o: f32,
    theta_mean: f32,
    theta: [TruncatedNormal; 2],
    highlight: Option<Highlight>,
    /// Surface, volume, diffuse energies; the defensive share comes on top.
    energy: [f32; 3],
}

const EMPTY_NODE: NodeSampler = NodeSampler {
    thread: None,
    energy: 0.0,
};

impl WovenFace {
    fn node_sampler(&self, p: PatternPoint, wo: Vec3) -> NodeSampler {
        let Region::Thread { set, stretch } = self.region(p) else {
            // A gap: its Lambertian term, if it has a colour.
            let e = self.gap_colour().element_sum() / 3.0 * wo.z.max(0.0);
            return NodeSampler {
                thread: None,
                energy: e
                    * (1.0
                        - self
                            .far()
                            .params()
                            .threads
                            .iter()
                            .map(|t| t.coverage)
                            .sum::<f32>())
                    .max(0.0)
                    + 1e-3,
            };
        };
        let (s, h) = self.thread_coordinates(p, set, stretch);
        let a = self.offset(set, s).to_radians();
        let frame = NodeFrame {
            cos_a: a.cos() as f32,
            sin_a: a.sin() as f32,
        };
        let o = frame.to_node(SetDir::new(set, wo));
        let cos_theta_o = o.cos_theta();
        let len_tn = o.len_tn();
        let p_o = if len_tn > 0.0 {
            (o.n / len_tn).max(0.0)
        } else {
            0.0
        };
        let params = &self.far().params().threads[set];
        let mut lobes = ThreadLobes {
            set,
            frame,
            phi_o: 0.0,
            theta_mean: 0.0,
            theta: [TruncatedNormal::UNUSED; 2],
            highlight: None,
            energy: [0.0; 3],
        };
        if !(cos_theta_o > 0.0 && o.n > 0.0 && p_o > 0.0) {
            return NodeSampler {
                thread: Some(lobes),
                energy: 0.0,
            };
        }
        let m_o = o.n / cos_theta_o;
        let theta_o = o.t.atan2(cos_theta_o);
        lobes.phi_o = o.b.atan2(o.n);
        lobes.theta_mean = -theta_o;
        for (k, gamma) in [params.gamma_s, params.gamma_v].into_iter().enumerate() {
            lobes.theta[k] = TruncatedNormal::new(
                2.0 * gamma.to_radians(),
                -FRAC_PI_2 + theta_o,
                FRAC_PI_2 + theta_o,
            );
        }
        if let Some(sigma) = self.highlight_sigma() {
            let phi_o = f64::from(lobes.phi_o);
            lobes.highlight = Highlight::new(
                std::f64::consts::FRAC_PI_2 * h,
                sigma,
                0.5 * (phi_o - std::f64::consts::FRAC_PI_2),
                0.5 * (phi_o + std::f64::consts::FRAC_PI_2),
            );
        }
        let fr_in = crate::fresnel::fr(self.fresnel_mode(), params.eta, cos_theta_o);
        let albedo = self.thread_albedo_at(set, stretch).element_sum() / 3.0;
        let common = p_o * m_o;
        let transmitted = common * (1.0 - fr_in) * albedo;
        lobes.energy = [
            common * fr_in * 2.0,
            transmitted * (1.0 - params.kd),
            transmitted * params.kd,
        ];
        let energy = lobes.energy.iter().sum();
        NodeSampler {
            thread: Some(lobes),
            energy,
        }
    }
}

impl ThreadLobes {
    /// Draws `wi` (local frame) from lobe `lobe` (0 surface, 1 volume, 2 diffuse).
    fn draw(&self, lobe: usize, u: Vec2, accept: f32) -> Option<Vec3> {
        let w = if lobe == 2 {
            let w = cosine_hemisphere(u);
            NodeDir {
                t: w.x,
                n: w.z,
                b: w.y,
            }
        } else {
            let theta_i =
                (self.theta_mean + self.theta[lobe].sample(u.x)).clamp(-FRAC_PI_2, FRAC_PI_2);
            if theta_i.is_nan() {
                return None;
            }
            let (sin_t, cos_t) = theta_i.sin_cos();
            if cos_t < COS_ACCEPT && accept * COS_ACCEPT >= cos_t {
                return None;
            }
            let phi_i = match (lobe, self.highlight) {
                (0, Some(hl)) => (2.0 * hl.sample(f64::from(u.y)) - f64::from(self.phi_o)) as f32,
                _ => (2.0 * u.y - 1.0).clamp(-1.0, 1.0).asin(),
            }
            .clamp(-FRAC_PI_2, FRAC_PI_2);
            let (sin_p, cos_p) = phi_i.sin_cos();
            NodeDir {
                t: sin_t,
                n: cos_t * cos_p,
                b: cos_t * sin_p,
            }
        };
        let wi = self.frame.to_set(w).to_local(self.set);
        (wi.z >= 0.0).then_some(wi)
    }

    /// `sum_l energy_l p_l(wi)` for the three thread lobes.
    fn density(&self, wi: Vec3) -> f32 {
        let i = self.frame.to_node(SetDir::new(self.set, wi));
        if i.n.is_nan() || i.n <= 0.0 {
            return 0.0;
        }
        let mut p = self.energy[2] * i.n * FRAC_1_PI;
        let cos_theta = i.cos_theta().max(1e-6);
        let theta_i = i.t.atan2(cos_theta);
        let phi_i = i.b.atan2(i.n);
        let thin = 1.0 / cos_theta.max(COS_ACCEPT);
        for k in 0..2 {
            if self.energy[k] > 0.0 {
                let p_theta = self.theta[k].density(theta_i - self.theta_mean);
                let p_phi = match (k, self.highlight) {
                    (0, Some(hl)) => {
                        let g = 0.5 * (f64::from(phi_i) + f64::from(self.phi_o));
                        (0.5 * hl.density(g)) as f32
                    }
                    _ => 0.5 * phi_i.cos(),
                };
                // a(theta) p_theta p_phi / cos(theta), a = min(1, cos / COS_ACCEPT).
                p += self.energy[k] * p_theta * p_phi * thin;
            }
        }
        p
    }
}

impl NodeSampler {
    /// The node's normalised density at `wi`, defensive share included.
    fn pdf(&self, wi: Vec3) -> f32 {
        if wi.z < 0.0 {
            return 0.0;
        }
        let cosine = wi.z * FRAC_1_PI;
        match &self.thread {
            Some(t) if self.energy > 0.0 => {
                DEFENSIVE_SHARE * cosine + (1.0 - DEFENSIVE_SHARE) * t.density(wi) / self.energy
            }
            _ => cosine,
        }
    }

    fn sample(&self, u_lobe: f32, u: Vec2) -> Option<Vec3> {
        let cosine = || {
            let w = cosine_hemisphere(u);
            Some(w)
        };
        let Some(t) = self.thread.as_ref().filter(|_| self.energy > 0.0) else {
            return cosine();
        };
        if u_lobe < DEFENSIVE_SHARE {
            return cosine();
        }
        let mut x = (u_lobe - DEFENSIVE_SHARE) / (1.0 - DEFENSIVE_SHARE) * self.energy;
        for lobe in 0..3 {
            if x < t.energy[lobe] || lobe == 2 {
                let accept = (x / t.energy[lobe].max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
                return t.draw(lobe, u, accept);
            }
            x -= t.energy[lobe];
        }
        None
    }
}

/// The sampler of a woven face at one hit and one `wo` (weave spec 7.3): the table is
/// built once and shared by every draw and density at that hit.
#[derive(Debug)]
pub struct WeaveSampler<'a> {
    face: &'a WovenFace,
    footprint: Footprint,
    wo: Vec3,
    nodes: [NodeSampler; MAX_NODES],
    /// Mixture probability of each node, then of the far field.
    probability: [f32; MAX_NODES],
    count: usize,
    far: Option<FabricSampler<'a>>,
    p_far: f32,
}

impl WovenFace {
    /// The sampler of the filtered BSDF at footprint `fp` for `wo`. Without
    /// differentials or with a footprint covering a repeat it is the far field's
    /// sampler itself, so samples and densities equal the fabric without a weave.
    pub fn sampler(&self, fp: &Footprint, wo: Vec3) -> WeaveSampler<'_> {
        let mut sampler = WeaveSampler {
            face: self,
            footprint: *fp,
            wo,
            nodes: [EMPTY_NODE; MAX_NODES],
            probability: [0.0; MAX_NODES],
            count: 0,
            far: None,
            p_far: 0.0,
        };
        let b = match self.footprint_box(fp) {
            Some(b) if b.beta < 1.0 => b,
            _ => {
                sampler.far = Some(self.far().sampler(wo));
                sampler.p_far = 1.0;
                return sampler;
            }
        };
        let omega = (1.0 - b.beta) / (b.nodes[0] * b.nodes[1]) as f32;
        let mut weights = [0.0f32; MAX_NODES + 1];
        for l in 0..b.nodes[1] {
            for k in 0..b.nodes[0] {
                let n = sampler.count;
                sampler.nodes[n] = self.node_sampler(b.node(k, l), wo);
                weights[n] = omega;
                sampler.count += 1;
            }
        }
        // The far field's energy estimate: the mean of the nodes' (weave spec 7.3 asks
        // for its own; any positive value keeps the density exact).
        let node_energy: f32 = (0..sampler.count)
            .map(|n| sampler.nodes[n].energy)
            .sum::<f32>()
            / sampler.count as f32;
        let ebar: f32 = (0..sampler.count)
            .map(|n| weights[n] * sampler.nodes[n].energy)
            .sum::<f32>()
            + b.beta * node_energy;
        let mut total = 0.0;
        for n in 0..sampler.count {
            let p = if ebar > 0.0 {
                weights[n] * (sampler.nodes[n].energy + 0.05 * ebar)
            } else {
                weights[n]
            };
            sampler.probability[n] = p;
            total += p;
        }
        if b.beta > 0.0 {
            sampler.far = Some(self.far().sampler(wo));
            sampler.p_far = if ebar > 0.0 {
                b.beta * (node_energy + 0.05 * ebar)
            } else {
                b.beta
            };
            total += sampler.p_far;
        }
        for n in 0..sampler.count {
            sampler.probability[n] /= total;
        }
        sampler.p_far /= total;
        sampler
    }
}

impl WeaveSampler<'_> {
    /// A direction `wi` drawn with the density [`WeaveSampler::pdf`]; `None` for a failed
    /// draw. `u_lobe` chooses the component and its lobe, `u_dir` the direction.
    pub fn sample_wi(&self, u_lobe: f32, u_dir: Vec2) -> Option<Vec3> {
        if self.count == 0 {
            return self.far.as_ref()?.sample_wi(u_lobe, u_dir);
        }
        let mut x = u_lobe;
        for n in 0..self.count {
            let p = self.probability[n];
            if x < p {
                return self.nodes[n].sample((x / p).min(1.0 - f32::EPSILON / 2.0), u_dir);
            }
            x -= p;
        }
        match &self.far {
            Some(far) if self.p_far > 0.0 => {
                far.sample_wi((x / self.p_far).clamp(0.0, 1.0 - f32::EPSILON / 2.0), u_dir)
            }
            // Rounding left x past every node: the last one.
            _ => self.nodes[self.count - 1].sample(1.0 - f32::EPSILON, u_dir),
        }
    }

    /// The density of [`WeaveSampler::sample_wi`] in solid angle.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        if self.count == 0 {
            return self.far.as_ref().map_or(0.0, |f| f.pdf(wi));
        }
        let mut p = 0.0;
        for n in 0..self.count {
            p += self.probability[n] * self.nodes[n].pdf(wi);
        }
        if let Some(far) = &self.far {
            p += self.p_far * far.pdf(wi);
        }
        p
    }

    /// F_R at `wi` for this hit's `wo` (weave spec 5.4).
    pub fn eval(&self, wi: Vec3) -> Rgb {
        self.face.eval(&self.footprint, wi, self.wo)
    }

    /// A full sample: direction, weight F_R / pdf, pdf.
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        if self.count == 0 {
            return self.far.as_ref()?.sample(u_lobe, u_dir);
        }
        let wi = self.sample_wi(u_lobe, u_dir)?;
        let pdf = self.pdf(wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.eval(wi) / pdf,
            pdf,
            specular: false,
        })
    }
}
