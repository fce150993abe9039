//! One thread sample: its frame, angles and scattering (spec sections 2, 2.1-2.3).
//!
//! Everything here works on directions already expressed in a thread set's own frame
//! `(d, e, n)`: `d` the set's base direction, `e` its in-plane axis (spec section 2).

use crate::Rgb;
use crate::curve::Node;
use crate::fastmath::{acos, atan2, exp_neg};
use crate::frame::{NodeDir, NodeFrame, SetDir};
use crate::fresnel::{fr_exact, fr_schlick};
use crate::params::{FresnelMode, ThreadParams};
use std::f32::consts::PI;

/// Width of the shadowing/masking and reweighting blend `u(x)` (spec section 2.2): 20 degrees.
const SIGMA_U: f32 = 20.0 * PI / 180.0;
/// Lower clamp of the volume term's denominator `cos(theta_i) + cos(theta_o)`.
const MIN_COS_SUM: f32 = 1e-4;
/// Lower clamp of `cos^2(theta_d)`; only guards f32 underflow at directions within about
/// 1e-15 rad of the thread tangent, where the node's weight `cos(theta_i)` vanishes too.
const MIN_COS2_THETA_D: f32 = 1e-30;

/// A thread set's parameters, in radians, with the constants its evaluation needs.
#[derive(Debug, Clone)]
pub(crate) struct ThreadSet {
    pub eta: f32,
    pub albedo: Rgb,
    pub kd: f32,
    pub coverage: f32,
    pub nodes: Vec<Node>,
    /// The same nodes packed for evaluation.
    pub chunks: Vec<NodeChunk>,
    /// `1 / (2 gamma_s^2)` and `1 / (gamma_s sqrt(2 pi))`.
    pub surface_lobe: Gaussian,
    /// The same for `gamma_v`.
    pub volume_lobe: Gaussian,
}

/// The normalised Gaussian `g(gamma, x)` of spec section 2.1, with its constants.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Gaussian {
    inv_two_var: f32,
    norm: f32,
}

impl Gaussian {
    pub fn new(gamma: f32) -> Gaussian {
        let g = f64::from(gamma);
        Gaussian {
            // Capped so that 0 * inv_two_var stays 0 for absurdly narrow lobes.
            inv_two_var: ((0.5 / (g * g)) as f32).min(f32::MAX),
            norm: (1.0 / (g * (2.0 * std::f64::consts::PI).sqrt())) as f32,
        }
    }

    #[inline]
    pub fn eval(&self, x: f32) -> f32 {
        self.norm * exp_neg(-x * x * self.inv_two_var)
    }
}

impl ThreadSet {
    pub fn new(p: &ThreadParams, nodes: Vec<Node>) -> ThreadSet {
        ThreadSet {
            eta: p.eta,
            albedo: p.albedo,
            kd: p.kd,
            coverage: p.coverage,
            chunks: chunks(&nodes),
            nodes,
            surface_lobe: Gaussian::new(p.gamma_s.to_radians()),
            volume_lobe: Gaussian::new(p.gamma_v.to_radians()),
        }
    }
}

/// The sums of spec section 4 for one thread set, before coverage and albedo.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SetSums {
    /// `sum_k w_k P M f_surface / cos^2(theta_d) cos(theta_i)`.
    pub surface: f32,
    /// The same with `f_volume / A`: multiply by the albedo to get the volume part of S_j.
    pub volume: f32,
    /// `sum_k w_k P_o`: the set's share of Q before coverage.
    pub visible: f32,
}

/// The unnormalised blend `u(x) = exp(-x^2 / (2 sigma^2))` of spec sections 2.2 and 2.3.
#[inline]
fn blend(x: f32) -> f32 {
    exp_neg(-x * x * (0.5 / (SIGMA_U * SIGMA_U)))
}

/// `(1 - u(x)) a b + u(x) min(a, b)`, the shape shared by M and P.
#[inline]
fn mix(x: f32, a: f32, b: f32) -> f32 {
    let u = blend(x);
    (1.0 - u) * a * b + u * a.min(b)
}

/// The visible length `P_o` of a node seen from `o` alone (spec sections 2.3, 4).
#[inline]
pub(crate) fn visible_length(o: &NodeDir) -> f32 {
    let len = o.len_tn();
    if len > 0.0 { (o.n / len).max(0.0) } else { 0.0 }
}

/// Nodes are evaluated in chunks of this many lanes, laid out so the compiler can
/// vectorise the per-node arithmetic across them.
pub(crate) const LANES: usize = 4;

/// A chunk of [`LANES`] quadrature nodes in structure-of-arrays layout; the last chunk of a
/// set is padded with weight-0 nodes.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NodeChunk {
    pub cos_a: [f32; LANES],
    pub sin_a: [f32; LANES],
    pub weight: [f32; LANES],
}

/// Packs nodes into chunks.
pub(crate) fn chunks(nodes: &[Node]) -> Vec<NodeChunk> {
    nodes
        .chunks(LANES)
        .map(|part| {
            let mut chunk = NodeChunk::default();
            for (k, node) in part.iter().enumerate() {
                chunk.cos_a[k] = node.cos_a;
                chunk.sin_a[k] = node.sin_a;
                chunk.weight[k] = node.weight;
            }
            chunk
        })
        .collect()
}

/// Guards divisions by lengths that can be exactly 0: every numerator divided by such a
/// length is then 0 as well, which gives the spec's convention cos = 0 (section 2).
const TINY: f32 = f32::MIN_POSITIVE;
/// Caps the Bravais exit index as cos(theta_o) -> 0, where F_r -> 1; this keeps the
/// Fresnel arithmetic finite while changing F_r by less than 1e-29.
const MAX_ETA: f32 = 1e30;

/// The scattering of one node, `(P M cos(theta_i) f_surface / cos^2(theta_d),
/// P M cos(theta_i) f_volume / (A cos^2(theta_d)), P_o)` (spec sections 2-4).
///
/// Branch-free so that the compiler vectorises it across a chunk: it evaluates every term
/// and then keeps `f_s` only where `P M cos(theta_i) > 0`, which is the spec's rule that
/// such a node contributes 0 (the discarded values may be infinite; they never leave).
#[inline(always)]
pub(crate) fn node_terms<const SCHLICK: bool>(
    set: &ThreadSet,
    frame: NodeFrame,
    wi: SetDir,
    wo: SetDir,
) -> [f32; 3] {
    let fr = |eta: f32, c: f32| {
        if SCHLICK {
            fr_schlick(eta, c)
        } else {
            fr_exact(eta, c)
        }
    };
    // Both directions in the node's frame (t, n_t, b).
    let NodeDir {
        t: it,
        n: in_,
        b: ib,
    } = frame.to_node(wi);
    let NodeDir {
        t: ot,
        n: on,
        b: ob,
    } = frame.to_node(wo);

    // Reweighting by visible length (2.3) from the (t, n_t)-plane projections.
    let (len_i, len_o) = ((it * it + in_ * in_).sqrt(), (ot * ot + on * on).sqrt());
    let p_i = (in_ / len_i.max(TINY)).max(0.0);
    let p_o = (on / len_o.max(TINY)).max(0.0);
    let cos_psi_d = ((it * ot + in_ * on) / (len_i * len_o).max(TINY)).clamp(-1.0, 1.0);

    // Shadowing and masking (2.2) from the normal-plane projections, whose lengths are
    // cos(theta).
    let (cos_theta_i, cos_theta_o) = ((in_ * in_ + ib * ib).sqrt(), (on * on + ob * ob).sqrt());
    let m_i = (in_ / cos_theta_i.max(TINY)).max(0.0);
    let m_o = (on / cos_theta_o.max(TINY)).max(0.0);
    let cos_phi_d = ((in_ * on + ib * ob) / (cos_theta_i * cos_theta_o).max(TINY)).clamp(-1.0, 1.0);

    let weight = mix(acos(cos_psi_d), p_i, p_o) * mix(acos(cos_phi_d), m_i, m_o) * cos_theta_i;

    // Longitudinal half and difference angles from sin(theta) = w.t and cos(theta): one
    // atan2 for theta_i + theta_o, and the half-angle identities for theta_d and phi_d / 2
    // (both halves lie in [-pi/2, pi/2], where the cosine is the non-negative root).
    let theta_h = 0.5
        * atan2(
            it * cos_theta_o + cos_theta_i * ot,
            cos_theta_i * cos_theta_o - it * ot,
        );
    let cos2_theta_d = (0.5 * (1.0 + cos_theta_i * cos_theta_o + it * ot)).max(0.0);
    let cos_half_phi_d = (0.5 * (1.0 + cos_phi_d)).sqrt();

    // Surface reflection, white (2.1).
    let fr_in = fr(set.eta, cos2_theta_d.sqrt() * cos_half_phi_d);
    let f_surface = fr_in * cos_half_phi_d * set.surface_lobe.eval(theta_h);

    // Volume scattering: entry at the surface term's incidence, exit through the
    // Bravais index eta'(theta_o) at incidence phi_o.
    let eta_exit =
        ((set.eta * set.eta - ot * ot).max(0.0).sqrt() / cos_theta_o.max(TINY)).min(MAX_ETA);
    let ft_out = 1.0 - fr(eta_exit, m_o);
    let lobe = (1.0 - set.kd) * set.volume_lobe.eval(theta_h) + set.kd;
    let f_volume = (1.0 - fr_in) * ft_out * lobe / (cos_theta_i + cos_theta_o).max(MIN_COS_SUM);

    let k = weight / cos2_theta_d.max(MIN_COS2_THETA_D);
    let keep = weight > 0.0;
    [
        if keep { k * f_surface } else { 0.0 },
        if keep { k * f_volume } else { 0.0 },
        p_o,
    ]
}

/// Sums one thread set's nodes for the pair (wi, wo), both in the set's frame.
#[inline]
pub(crate) fn scatter(set: &ThreadSet, fresnel: FresnelMode, wi: SetDir, wo: SetDir) -> SetSums {
    match fresnel {
        FresnelMode::Exact => scatter_chunks::<false>(set, wi, wo),
        FresnelMode::Schlick => scatter_chunks::<true>(set, wi, wo),
    }
}

fn scatter_chunks<const SCHLICK: bool>(set: &ThreadSet, wi: SetDir, wo: SetDir) -> SetSums {
    // One accumulator per lane: the lanes stay independent, so the loop vectorises
    // without reassociating any float sum.
    let mut acc = [[0.0f32; LANES]; 3];
    for chunk in &set.chunks {
        for k in 0..LANES {
            let frame = NodeFrame {
                cos_a: chunk.cos_a[k],
                sin_a: chunk.sin_a[k],
            };
            let terms = node_terms::<SCHLICK>(set, frame, wi, wo);
            for (a, t) in acc.iter_mut().zip(terms) {
                a[k] += chunk.weight[k] * t;
            }
        }
    }
    let [surface, volume, visible] = acc.map(|lanes| lanes.iter().sum());
    SetSums {
        surface,
        volume,
        visible,
    }
}
