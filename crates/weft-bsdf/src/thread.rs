//! One thread sample: its frame, angles and scattering (spec sections 2, 2.1-2.3).
//!
//! Everything here works on directions already expressed in a thread set's own frame
//! `(d, e, n)`: `d` the set's base direction, `e` its in-plane axis (spec section 2).

use crate::Rgb;
use crate::curve::Node;
use crate::fresnel::fr;
use crate::params::{FresnelMode, ThreadParams};
use std::f32::consts::PI;

/// Width of the shadowing/masking and reweighting blend `u(x)` (spec section 2.2): 20 degrees.
const SIGMA_U: f32 = 20.0 * PI / 180.0;
/// Lower clamp of the volume term's denominator `cos(theta_i) + cos(theta_o)`.
const MIN_COS_SUM: f32 = 1e-4;
/// Lower clamp of `cos^2(theta_d)`; only guards f32 underflow at directions within about
/// 1e-15 rad of the thread tangent, where the node's weight `cos(theta_i)` vanishes too.
const MIN_COS2_THETA_D: f32 = 1e-30;

/// A direction in a thread set's frame: components along `d`, `e` and `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetDir {
    /// Along the set's base direction `d` (`u` for the warp, `v` for the weft).
    pub d: f32,
    /// Along the set's in-plane axis `e` (`v` for the warp, `u` for the weft).
    pub e: f32,
    /// Along the normal `n`.
    pub z: f32,
}

/// A direction seen from one node: components along the thread tangent `t`, the thread
/// normal `n_t` and the binormal `b` (spec section 2).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeDir {
    pub t: f32,
    pub n: f32,
    pub b: f32,
}

impl NodeDir {
    #[inline]
    pub fn new(node: &Node, w: SetDir) -> NodeDir {
        NodeDir {
            t: node.cos_a * w.d + node.sin_a * w.z,
            n: -node.sin_a * w.d + node.cos_a * w.z,
            b: w.e,
        }
    }

    /// `cos(theta)`: the length of the projection onto the normal plane.
    #[inline]
    pub fn cos_theta(&self) -> f32 {
        (self.n * self.n + self.b * self.b).sqrt()
    }

    /// The length of the projection onto the (t, n_t) plane.
    #[inline]
    pub fn len_tn(&self) -> f32 {
        (self.t * self.t + self.n * self.n).sqrt()
    }
}

/// A thread set's parameters, in radians, with the constants its evaluation needs.
#[derive(Debug, Clone)]
pub(crate) struct ThreadSet {
    pub eta: f32,
    pub albedo: Rgb,
    pub kd: f32,
    pub coverage: f32,
    pub nodes: Vec<Node>,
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
            inv_two_var: (0.5 / (g * g)) as f32,
            norm: (1.0 / (g * (2.0 * std::f64::consts::PI).sqrt())) as f32,
        }
    }

    #[inline]
    pub fn eval(&self, x: f32) -> f32 {
        self.norm * (-x * x * self.inv_two_var).exp()
    }
}

impl ThreadSet {
    pub fn new(p: &ThreadParams, nodes: Vec<Node>) -> ThreadSet {
        ThreadSet {
            eta: p.eta,
            albedo: p.albedo,
            kd: p.kd,
            coverage: p.coverage,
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
    (-x * x * (0.5 / (SIGMA_U * SIGMA_U))).exp()
}

/// `(1 - u(x)) a b + u(x) min(a, b)`, the shape shared by M and P.
#[inline]
fn mix(x: f32, a: f32, b: f32) -> f32 {
    let u = blend(x);
    (1.0 - u) * a * b + u * a.min(b)
}

/// The angle between two 2D vectors of known lengths, in [0, pi].
#[inline]
fn angle_between(dot: f32, len_a: f32, len_b: f32) -> f32 {
    (dot / (len_a * len_b)).clamp(-1.0, 1.0).acos()
}

/// The visible length `P_o` of a node seen from `o` alone (spec sections 2.3, 4).
#[inline]
pub(crate) fn visible_length(o: &NodeDir) -> f32 {
    let len = o.len_tn();
    if len > 0.0 { (o.n / len).max(0.0) } else { 0.0 }
}

/// The scattering of one node: `(P M cos(theta_i) f_surface, P M cos(theta_i) f_volume / A)`
/// with `f_s = (f_surface + f_volume) / cos^2(theta_d)` folded in. Returns `None` where
/// `P M cos(theta_i) = 0`, without evaluating `f_s` (spec section 2).
#[inline]
pub(crate) fn node_scattering(
    set: &ThreadSet,
    fresnel: FresnelMode,
    i: &NodeDir,
    o: &NodeDir,
    p_o: f32,
) -> Option<(f32, f32)> {
    // Reweighting by visible length (2.3): P = 0 unless both P_i and P_o are positive.
    if p_o <= 0.0 {
        return None;
    }
    let len_i = i.len_tn();
    if len_i <= 0.0 {
        return None;
    }
    let p_i = (i.n / len_i).max(0.0);
    let cos_theta_i = i.cos_theta();
    let cos_theta_o = o.cos_theta();
    if p_i <= 0.0 || cos_theta_i <= 0.0 || cos_theta_o <= 0.0 {
        // cos(theta_o) = 0 means the normal-plane projection of wo vanishes: cos(phi_o) = 0.
        return None;
    }
    // Shadowing and masking (2.2).
    let m_i = (i.n / cos_theta_i).max(0.0);
    let m_o = (o.n / cos_theta_o).max(0.0);
    if m_i <= 0.0 || m_o <= 0.0 {
        return None;
    }
    let phi_d = angle_between(i.n * o.n + i.b * o.b, cos_theta_i, cos_theta_o);
    let psi_d = angle_between(i.t * o.t + i.n * o.n, len_i, o.len_tn());
    let weight = mix(psi_d, p_i, p_o) * mix(phi_d, m_i, m_o) * cos_theta_i;

    // Longitudinal half and difference angles.
    let theta_i = i.t.atan2(cos_theta_i);
    let theta_o = o.t.atan2(cos_theta_o);
    let theta_h = 0.5 * (theta_i + theta_o);
    let cos_theta_d = (0.5 * (theta_i - theta_o)).cos();
    let cos_half_phi_d = (0.5 * phi_d).cos();

    // Surface reflection, white (2.1).
    let fr_in = fr(fresnel, set.eta, cos_theta_d * cos_half_phi_d);
    let f_surface = fr_in * cos_half_phi_d * set.surface_lobe.eval(theta_h);

    // Volume scattering: entry at the surface term's incidence, exit through the
    // Bravais index eta'(theta_o) at incidence phi_o.
    let sin_theta_o = o.t;
    let eta_exit = (set.eta * set.eta - sin_theta_o * sin_theta_o).sqrt() / cos_theta_o;
    let ft_out = 1.0 - fr(fresnel, eta_exit, m_o);
    let lobe = (1.0 - set.kd) * set.volume_lobe.eval(theta_h) + set.kd;
    let f_volume = (1.0 - fr_in) * ft_out * lobe / (cos_theta_i + cos_theta_o).max(MIN_COS_SUM);

    let k = weight / (cos_theta_d * cos_theta_d).max(MIN_COS2_THETA_D);
    Some((k * f_surface, k * f_volume))
}

/// Sums one thread set's nodes for the pair (wi, wo), both in the set's frame.
#[inline]
pub(crate) fn scatter(set: &ThreadSet, fresnel: FresnelMode, wi: SetDir, wo: SetDir) -> SetSums {
    let mut sums = SetSums::default();
    for node in &set.nodes {
        let o = NodeDir::new(node, wo);
        let p_o = visible_length(&o);
        sums.visible += node.weight * p_o;
        let i = NodeDir::new(node, wi);
        if let Some((surface, volume)) = node_scattering(set, fresnel, &i, &o, p_o) {
            sums.surface += node.weight * surface;
            sums.volume += node.weight * volume;
        }
    }
    sums
}
