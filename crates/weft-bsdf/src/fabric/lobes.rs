//! The three sampling lobes of one quadrature node, seen from a fixed `wo`: an estimate
//! of each lobe's share of F, how to draw a direction from it, and its density.
//!
//! In a node's frame `(t, n_t, b)` a direction is `(sin(theta), cos(theta) cos(phi),
//! cos(theta) sin(phi))` (spec section 2), and solid angle is `cos(theta) dtheta dphi`.
//! The lobes, with their densities in solid angle:
//!
//! - surface: `theta_i` from a normal distribution truncated to [-pi/2, pi/2]: the
//!   lobe's Gaussian `g(gamma_s, theta_h)` is, in `theta_i = 2 theta_h - theta_o`, a
//!   Gaussian of mean `-theta_o` and width `2 gamma_s`, and F in `(theta, phi)` also
//!   carries the foreshortening `cos^2(theta_i)` (the node's cosine and the solid angle's),
//!   which is close to `exp(-theta_i^2)`; their product is again a Gaussian, of variance
//!   `1 / (1 / (2 gamma_s)^2 + 2)` and mean `-theta_o` times that over `(2 gamma_s)^2`.
//!   For the sharp lobes this is the lobe's own Gaussian; for the wide ones (linen, the
//!   weft of satin) it keeps samples off grazing `theta_i` where F is small. `phi_i` in
//!   [-pi/2, pi/2] with density `cos(phi_i) / 2`, the shape of the masking `M_i`:
//!   `p = p_theta(theta_i) (wi.n_t) / (2 cos^2(theta_i))`. F's remaining azimuthal factor
//!   `cos(phi_d / 2)` lies in [0.7, 1] for most of the lobe, so `F / p` varies little with
//!   `phi_i`; a density proportional to `cos(phi_d / 2)` alone would not vanish where
//!   `M_i` does and so jump there, which a histogram test (and the estimator's variance)
//!   resolves poorly;
//! - volume: the same with `gamma_v`;
//! - diffuse (the isotropic `k_d` share of volume scattering): cosine-weighted about the
//!   thread normal, `p = max(wi.n_t, 0) / pi`, which follows F's `cos(theta_i) M_i`.
//!
//! Near the thread tangent (`theta_i -> +-pi/2`) a density in `(theta, phi)` that does
//! not vanish becomes `1 / cos(theta_i)` in solid angle: integrable, but unbounded, and
//! hard on every quadrature of the pdf (a histogram test's, or a host's). So a Gaussian
//! draw with `cos(theta_i) < COS_THETA_ACCEPT` is kept only with probability
//! `cos(theta_i) / COS_THETA_ACCEPT` (a failed sample otherwise): both Gaussian densities
//! carry the factor `a(theta_i) = min(1, cos(theta_i) / COS_THETA_ACCEPT)`, continuous,
//! and are bounded by `p_theta / (2 COS_THETA_ACCEPT)`. Only lobes reaching within 10 degrees of
//! the tangent lose samples to it, and F is small there (P_o, M_o).

use crate::Vec2;
use crate::curve::Node;
use crate::fastmath::{atan2_estrin, sin_cos, sin_cos_half_pi};
use crate::frame::{NodeDir, NodeFrame, SetDir};
use crate::fresnel::fr;
use crate::lanes::Lane;
use crate::params::{FresnelMode, ThreadParams};
use crate::warp::{TruncatedNormal, cosine_azimuth, cosine_hemisphere, normal_consts};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2};

/// Widths (radians) of the `theta_i` distribution between which a Gaussian lobe counts
/// from sharp to broad: 8 and 30 degrees.
const BROAD_FROM: f32 = 8.0 * std::f32::consts::PI / 180.0;
const BROAD_TO: f32 = 30.0 * std::f32::consts::PI / 180.0;
/// The foreshortening `cos^2(theta_i)` taken as `exp(-FORESHORTENING theta_i^2 / 2)`, that
/// is `exp(-theta_i^2)`: a Gaussian of precision (inverse variance) `FORESHORTENING`.
const FORESHORTENING: f32 = 2.0;
/// `2 * integral_{-pi/2}^{pi/2} cos(phi) cos((phi - phi_o) / 2) dphi / cos(phi_o / 2)`:
/// the surface lobe's estimate, 2 from `dtheta_i = 2 dtheta_h` and `4 sqrt(2) / 3` from
/// the azimuth integral against `M_i`.
pub(super) const SURFACE_SCALE: f32 = 2.0 * 4.0 * std::f32::consts::SQRT_2 / 3.0;
/// The volume lobe's estimate: 2 from `dtheta_i = 2 dtheta_h` times 2 from
/// `integral cos(phi_i) dphi_i`, over `cos(theta_i) + cos(theta_o) = 2 cos(theta_o)`.
pub(super) const VOLUME_SCALE: f32 = 2.0;
/// The diffuse lobe's estimate: `integral cos(phi_i) dphi_i = 2` times
/// `integral cos^2(theta_i) / (cos^2(theta_d) (cos(theta_i) + cos(theta_o))) dtheta_i`,
/// which is 0.95 / cos(theta_o) to within 15% for theta_o up to 80 degrees.
pub(super) const DIFFUSE_SCALE: f32 = 2.0 * 0.95;
/// Lower bound of the above-the-surface share in the Gaussian lobes' energies.
pub(super) const MIN_HORIZON_SHARE: f32 = 0.05;
/// Lower bound of the azimuthal range share `S` of the Gaussian lobes (see
/// [`azimuth_share`]).
pub(super) const MIN_AZIMUTH_SHARE: f32 = 0.25;
/// Lower clamp of `cos(theta_i)` in the densities.
pub(super) const MIN_COS_THETA_I: f32 = 1e-6;
/// Below this `cos(theta_i)` a Gaussian draw is thinned by `cos(theta_i) / COS_THETA_ACCEPT`
/// (`cos(80 deg)`).
pub(crate) const COS_THETA_ACCEPT: f32 = 0.173_648_18;
/// Lower clamp of `cos(theta_o)` in the volume and diffuse estimates.
pub(super) const MIN_COS_THETA_O: f32 = 0.05;

/// One node seen from `wo`: what drawing from and evaluating its lobes needs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeLobes {
    /// The thread set (0 or 1).
    pub set: usize,
    /// The node's frame, from its offset `a`.
    pub frame: NodeFrame,
    pub theta_o: f32,
    /// The distributions of `theta_i` of the surface and volume lobes: their means and
    /// the truncated normals of `theta_i - mean`.
    pub theta_mean: [f32; 2],
    pub theta: [TruncatedNormal; 2],
    /// The part of `energy` in broad lobes: `sum_l breadth_l energy_l`.
    pub broad: f32,
    /// Estimated contributions to `Q * integral F dwi` of the surface, volume and
    /// diffuse lobes; all 0 when the node cannot contribute (`P_o M_o = 0`).
    pub energy: [f32; 3],
}

/// The constants of one thread set that the estimates need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SetConsts {
    pub eta: f32,
    pub kd: f32,
    pub coverage: f32,
    /// The mean of the albedo's channels.
    pub albedo: f32,
    /// Per Gaussian lobe (surface, volume): the width of the `theta_i` distribution, the
    /// factor from `-theta_o` to its mean, and how broad it is (see `breadth`).
    pub width: [f32; 2],
    pub shrink: [f32; 2],
    pub breadth: [f32; 2],
    /// Per Gaussian lobe, [`normal_consts`] of its width.
    pub normal: [[f32; 3]; 2],
}

impl SetConsts {
    /// The constants of a thread set (angles of `p` in degrees).
    pub fn new(p: &ThreadParams) -> SetConsts {
        let mut consts = SetConsts {
            eta: p.eta,
            kd: p.kd,
            coverage: p.coverage,
            albedo: p.albedo.element_sum() / 3.0,
            width: [0.0; 2],
            shrink: [0.0; 2],
            breadth: [0.0; 2],
            normal: [[0.0; 3]; 2],
        };
        for (k, gamma) in [p.gamma_s, p.gamma_v].into_iter().enumerate() {
            // The lobe Gaussian in theta_i (width 2 gamma) times exp(-theta_i^2).
            let var = 4.0 * gamma.to_radians().powi(2);
            let var_product = 1.0 / (1.0 / var + FORESHORTENING);
            consts.width[k] = var_product.sqrt();
            consts.shrink[k] = var_product / var;
            consts.breadth[k] = breadth(consts.width[k]);
            consts.normal[k] = normal_consts(consts.width[k]);
        }
        consts
    }
}

/// How broad a Gaussian lobe of `theta_i` width `width` is, in [0, 1]: 0 below
/// `BROAD_FROM`, 1 from `BROAD_TO` on, linear between.
fn breadth(width: f32) -> f32 {
    ((width - BROAD_FROM) / (BROAD_TO - BROAD_FROM)).clamp(0.0, 1.0)
}

impl NodeLobes {
    /// A node without energy.
    pub const EMPTY: NodeLobes = NodeLobes {
        set: 0,
        frame: NodeFrame {
            cos_a: 1.0,
            sin_a: 0.0,
        },
        theta_o: 0.0,
        theta_mean: [0.0; 2],
        theta: [TruncatedNormal::UNUSED; 2],
        energy: [0.0; 3],
        broad: 0.0,
    };

    /// The node `node` of set `set` seen from `wo` (in the set's frame).
    #[inline]
    pub fn new(
        set: usize,
        consts: &SetConsts,
        fresnel: FresnelMode,
        node: &Node,
        wo: SetDir,
    ) -> NodeLobes {
        let frame = NodeFrame::of(node);
        let o = frame.to_node(wo);
        let mut lobes = NodeLobes {
            set,
            frame,
            ..NodeLobes::EMPTY
        };
        let p_o = Lane::max(o.n * inv_visible_length(wo), 0.0);
        let cos_theta_o = o.cos_theta();
        // F vanishes for every wi unless P_o > 0 and M_o > 0 (spec sections 2.2, 2.3).
        if !(p_o > 0.0 && cos_theta_o > 0.0 && o.n > 0.0) || consts.coverage == 0.0 {
            return lobes;
        }
        let m_o = o.n / cos_theta_o;
        lobes.theta_o = atan2_estrin(o.t, cos_theta_o);
        // The lobe Gaussian in theta_i (mean -theta_o, width 2 gamma) times exp(-theta_i^2).
        for k in 0..2 {
            let mean = -lobes.theta_o * consts.shrink[k];
            lobes.theta_mean[k] = mean;
            lobes.theta[k] =
                TruncatedNormal::new(consts.width[k], -FRAC_PI_2 - mean, FRAC_PI_2 - mean);
        }
        let cos_half_phi_o = (0.5 * (1.0 + m_o)).sqrt();

        // At the centre of the surface lobe (theta_i = -theta_o, phi_d = 0) the incidence
        // cosine is cos(theta_o), and P_i = P_o, M = M_o.
        let fr_in = fr(fresnel, consts.eta, cos_theta_o);
        let ft_out = match fresnel {
            FresnelMode::Exact => {
                ft_exit::<f32, false>(consts.eta, [o.t, o.n, o.b], cos_theta_o, m_o)
            }
            FresnelMode::Schlick => {
                ft_exit::<f32, true>(consts.eta, [o.t, o.n, o.b], cos_theta_o, m_o)
            }
        };
        let common = consts.coverage * node.weight * p_o * m_o;
        let transmitted =
            common * (1.0 - fr_in) * ft_out * consts.albedo / cos_theta_o.max(MIN_COS_THETA_O);
        // Only the part of each lobe above the surface counts: for the Gaussian lobes the
        // share of the azimuths at their centre (at least MIN_HORIZON_SHARE, so that every
        // visible node keeps its lobes: their tails can reach above the surface), for the
        // cosine lobe about n_t (tilted by a from n) the share (1 + cos(a)) / 2.
        let above = |k: usize| {
            let mean = lobes.theta_mean[k];
            // horizon_share is 1 where sin(a) sin(theta) >= 0, and sin(theta) has the sign
            // of theta in [-pi/2, pi/2] (sin_cos_half_pi keeps it): no sine needed there.
            if frame.sin_a * mean >= 0.0 {
                return 1.0;
            }
            let (sin_t, cos_t) = sin_cos_half_pi(mean);
            horizon_share(frame, sin_t, cos_t).max(MIN_HORIZON_SHARE)
        };
        lobes.energy = [
            common * fr_in * SURFACE_SCALE * cos_half_phi_o * above(0),
            transmitted * (1.0 - consts.kd) * VOLUME_SCALE * above(1),
            transmitted * consts.kd * DIFFUSE_SCALE * 0.5 * (1.0 + frame.cos_a),
        ];
        let breadth = consts.breadth;
        lobes.broad = breadth[0] * lobes.energy[0] + breadth[1] * lobes.energy[1] + lobes.energy[2];
        lobes
    }

    /// The sum of the three energies.
    #[inline]
    pub fn total(&self) -> f32 {
        self.energy[0] + self.energy[1] + self.energy[2]
    }

    /// Draws a direction from lobe `lobe` (0 surface, 1 volume, 2 diffuse), returned in
    /// the set's frame; `None` when the drawn direction is thinned near the tangent, for
    /// which `accept` in [0, 1) is the uniform number.
    #[inline]
    pub fn draw(&self, lobe: usize, u: Vec2, accept: f32) -> Option<SetDir> {
        let w = if lobe == 2 {
            // Cosine-weighted about n_t, with t and b as the tangents.
            let w = cosine_hemisphere(u);
            NodeDir {
                t: w.x,
                n: w.z,
                b: w.y,
            }
        } else {
            // The clamp only catches rounding at the ends of the range.
            let theta_i =
                (self.theta_mean[lobe] + self.theta[lobe].sample(u.x)).clamp(-FRAC_PI_2, FRAC_PI_2);
            if theta_i.is_nan() {
                return None;
            }
            let (sin_t, cos_t) = sin_cos(theta_i);
            if cos_t < COS_THETA_ACCEPT && accept * COS_THETA_ACCEPT >= cos_t {
                return None;
            }
            let share = azimuth_share(self.frame, sin_t, cos_t);
            let phi_i = cosine_azimuth(share, u.y);
            let (sin_p, cos_p) = sin_cos(phi_i);
            NodeDir {
                t: sin_t,
                n: cos_t * cos_p,
                b: cos_t * sin_p,
            }
        };
        Some(self.frame.to_set(w))
    }

    /// `sum_l energy_l * p_l(wi)`, `wi` in the set's frame: the node's unnormalised share
    /// of the mixture density.
    #[inline]
    pub fn density(&self, wi: SetDir) -> f32 {
        if self.total() == 0.0 {
            return 0.0;
        }
        let i = self.frame.to_node(wi);
        // Every lobe lives where wi.n_t > 0 (M_i > 0).
        if i.n.is_nan() || i.n <= 0.0 {
            return 0.0;
        }
        // The Gaussian lobes' densities grow as 1 / cos(theta_i) towards the thread tangent;
        // the clamp keeps them finite in a cap of 1e-6 rad, of negligible measure.
        let cos_theta_i = i.cos_theta().max(MIN_COS_THETA_I);
        let mut p = self.energy[2] * i.n * FRAC_1_PI;
        if self.energy[0] > 0.0 || self.energy[1] > 0.0 {
            // The polynomial atan2 is within 1.5e-7 rad of std's (the densities move by
            // about 1e-6 relative at three widths of the sharpest lobe); hypot's overflow
            // care is moot for components of a unit vector (and cos_theta_i >=
            // MIN_COS_THETA_I), so a plain sqrt of the sum does.
            let theta_i = atan2_estrin(i.t, cos_theta_i);
            // a(theta_i) p_theta p_phi / cos(theta_i), with p_phi = cos(phi_i) / (2 S) =
            // (wi.n_t) / (2 S cos(theta_i)).
            let sin_theta_i = i.t / (i.t * i.t + cos_theta_i * cos_theta_i).sqrt();
            let share = azimuth_share(self.frame, sin_theta_i, cos_theta_i);
            let shared = 0.5 * i.n / (cos_theta_i * cos_theta_i.max(COS_THETA_ACCEPT) * share);
            for k in 0..2 {
                if self.energy[k] > 0.0 {
                    let x = theta_i - self.theta_mean[k];
                    p += self.energy[k] * self.theta[k].density(x) * shared;
                }
            }
        }
        p
    }
}

/// The reciprocal of the length of `wo`'s projection on a node's `(t, n_t)` plane, the
/// same at every node of a set (a node's frame is the set's turned about the binormal, so
/// `t^2 + n^2 = d^2 + z^2`); 0 where that length is 0. `P_o = max(n / len, 0)` is
/// `max(n inv_len, 0)`, with one multiplication per node.
#[inline]
pub(super) fn inv_visible_length(wo: SetDir) -> f32 {
    let len = (wo.d * wo.d + wo.z * wo.z).sqrt();
    if len > 0.0 { 1.0 / len } else { 0.0 }
}

/// `F_r` of `fresnel::fr` on lanes (weft-core's `fr_exact` or `fr_schlick`, 1 for an
/// index that is not finite).
#[inline(always)]
pub(super) fn fr_lanes<L: Lane, const SCHLICK: bool>(eta: L, cos_i: L) -> L {
    let s = L::splat;
    let one = s(1.0);
    // f32::clamp(0, 1), NaN kept.
    let cos_i = L::select(
        cos_i.lt(s(0.0)),
        s(0.0),
        L::select(cos_i.gt(one), one, cos_i),
    );
    let f = if SCHLICK {
        let r = (eta - one) / (eta + one);
        let f0 = r * r;
        let m = one - cos_i;
        let m2 = m * m;
        f0 + (one - f0) * m2 * m2 * m
    } else {
        let sin2_t = (one - cos_i * cos_i) / (eta * eta);
        let cos_t = (one - sin2_t).max(s(0.0)).sqrt();
        let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
        let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
        s(0.5) * (rs * rs + rp * rp)
    };
    L::select(eta.abs().lt(s(f32::INFINITY)), f, one)
}

/// `1 - F_r(eta', m_o)`, the transmission at a node's exit in the energy estimates, with
/// `eta' = sqrt(eta^2 - t^2) / cos(theta_o)` and `m_o = n / cos(theta_o)` of `wo`'s node
/// components `[t, n, b]` (`F_r = 1` where `eta'` is not finite). The exact term is
/// written without `eta'` and `m_o`: `sin^2(theta_t) = (1 - m_o^2) / eta'^2 = b^2 /
/// (eta^2 - t^2)`, and the two ratios multiplied through by `cos(theta_o)` and
/// `cos^2(theta_o) = n^2 + b^2`: one division fewer, and the ratios' divisions wait for
/// one division and one square root instead of two of each.
#[inline(always)]
pub(super) fn ft_exit<L: Lane, const SCHLICK: bool>(
    eta: L,
    [t, n, b]: [L; 3],
    cos_theta_o: L,
    m_o: L,
) -> L {
    let s = L::splat;
    let one = s(1.0);
    let e2 = eta * eta - t * t;
    let e = e2.sqrt();
    if SCHLICK {
        return one - fr_lanes::<L, true>(e / cos_theta_o, m_o);
    }
    let cos_t = (one - b * b / e2).max(s(0.0)).sqrt();
    let (e_cos_t, e_n, c2_cos_t) = (e * cos_t, e * n, (n * n + b * b) * cos_t);
    let rs = (n - e_cos_t) / (n + e_cos_t);
    let rp = (e_n - c2_cos_t) / (e_n + c2_cos_t);
    let f = s(0.5) * (rs * rs + rp * rp);
    // NaN where eta^2 < t^2, infinite where eta is.
    one - L::select(e.lt(s(f32::INFINITY)), f, one)
}

/// The share of the azimuths `phi` in [-pi/2, pi/2], measured by `cos(phi) / 2`, where
/// the node-frame direction `(sin(theta), cos(theta) cos(phi), cos(theta) sin(phi))` is
/// above the surface, for a node of offset `a`: `n . w = sin(a) sin(theta) + cos(a)
/// cos(theta) cos(phi) >= 0`, that is `cos(phi) >= c = -tan(a) tan(theta)`, the range
/// `|phi| <= acos(c)` of share `sqrt(1 - c^2)` (1 for `c <= 0`, 0 for `c >= 1`).
#[inline]
fn horizon_share(frame: NodeFrame, sin_theta: f32, cos_theta: f32) -> f32 {
    let above = frame.sin_a * sin_theta;
    let across = frame.cos_a * cos_theta;
    if above >= 0.0 {
        return 1.0;
    }
    if across <= -above {
        return 0.0;
    }
    let c = -above / across;
    (1.0 - c * c).max(0.0).sqrt()
}

/// The azimuthal range of the Gaussian lobes at `theta`, as `S = sin(phi_max)`: `phi` is
/// drawn in `[-phi_max, phi_max]` with density `cos(phi) / (2 S)`, so that no draw falls
/// below the surface. `S` is the [`horizon_share`], but at least `MIN_AZIMUTH_SHARE`: when
/// only a sliver of azimuths is above the surface the range stays wider (and draws
/// below fail) so that the density stays bounded; the range is continuous in `theta`.
#[inline]
fn azimuth_share(frame: NodeFrame, sin_theta: f32, cos_theta: f32) -> f32 {
    horizon_share(frame, sin_theta, cos_theta).max(MIN_AZIMUTH_SHARE)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook `F_r(eta, c)` (exact) or Schlick's, in f64.
    fn fr_f64(schlick: bool, eta: f64, c: f64) -> f64 {
        if schlick {
            let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
            return f0 + (1.0 - f0) * (1.0 - c).powi(5);
        }
        let cos_t = (1.0 - (1.0 - c * c) / (eta * eta)).max(0.0).sqrt();
        let rs = (c - eta * cos_t) / (c + eta * cos_t);
        let rp = (eta * c - cos_t) / (eta * c + cos_t);
        0.5 * (rs * rs + rp * rp)
    }

    /// The exit's transmission written without `eta'` and `m_o` is the textbook
    /// `1 - F_r(eta', m_o)` (in f64) of unit vectors `wo` seen from a node, for indices
    /// from 1.1 to 2.5 and in both modes; and 0 for an infinite index or `eta^2 < t^2`.
    #[test]
    fn the_exit_transmission_is_the_textbook_one() {
        let dirs = crate::test_directions::unit_vectors(0x6a09_e667_f3bc_c909, 4000, false, &[]);
        let mut worst = [0.0f64; 2];
        for eta in [1.1f32, 1.33, 1.46, 1.6, 2.5] {
            for w in dirs.iter().filter(|w| w.z > 0.0) {
                // (t, n, b) with n > 0: a node that wo sees.
                let (t, n, b) = (w.x, w.z, w.y);
                let cos_theta_o = (n * n + b * b).sqrt();
                let m_o = n / cos_theta_o;
                let (t64, n64, b64) = (f64::from(t), f64::from(n), f64::from(b));
                let cos64 = (n64 * n64 + b64 * b64).sqrt();
                let eta_exit = (f64::from(eta).powi(2) - t64 * t64).sqrt() / cos64;
                for (k, schlick) in [false, true].into_iter().enumerate() {
                    let want = 1.0 - fr_f64(schlick, eta_exit, n64 / cos64);
                    let got = if schlick {
                        ft_exit::<f32, true>(eta, [t, n, b], cos_theta_o, m_o)
                    } else {
                        ft_exit::<f32, false>(eta, [t, n, b], cos_theta_o, m_o)
                    };
                    worst[k] = worst[k].max((f64::from(got) - want).abs());
                }
            }
        }
        assert!(
            worst[0] < 1e-6 && worst[1] < 1e-6,
            "worst differences {worst:?}"
        );
        let sees = [0.3f32, 0.8, 0.52];
        let cos = (sees[1] * sees[1] + sees[2] * sees[2]).sqrt();
        assert_eq!(
            ft_exit::<f32, false>(f32::INFINITY, sees, cos, sees[1] / cos),
            0.0
        );
        assert_eq!(ft_exit::<f32, false>(0.2, sees, cos, sees[1] / cos), 0.0);
    }
}
