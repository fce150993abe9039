//! The thread sets of a fabric compiled for evaluation (spec sections 2-4): each set's
//! constants, both sets' quadrature nodes packed eight to a chunk, and the sums over them;
//! the scattering of the nodes themselves is the kernel of `kernel`.
//!
//! Everything here works on directions already expressed in a thread set's own frame
//! `(d, e, n)`: `d` the set's base direction, `e` its in-plane axis (spec section 2); a
//! chunk's lanes of the weft take the fabric's local directions with `u` and `v` swapped.

use crate::curve::Node;
use crate::frame::{NodeDir, NodeFrame, SetDir};
use crate::kernel::{DirLanes, SetLanes, node_lanes};
use crate::lanes::sum_lanes;
use crate::params::{FresnelMode, ThreadParams};
use crate::{Rgb, Vec3};
use wide::f32x8;

/// A thread set's parameters, in radians, with the constants its evaluation needs.
#[derive(Debug, Clone)]
pub(crate) struct ThreadSet {
    pub albedo: Rgb,
    pub coverage: f32,
    pub nodes: Vec<Node>,
    /// The kernel's constants of this set.
    pub consts: SetLanes<f32>,
}

impl ThreadSet {
    pub fn new(p: &ThreadParams, nodes: Vec<Node>) -> ThreadSet {
        let eta2 = p.eta * p.eta;
        let [surface, volume] = [p.gamma_s, p.gamma_v].map(|gamma| {
            let g = f64::from(gamma.to_radians());
            (
                (1.0 / (g * (2.0 * std::f64::consts::PI).sqrt())) as f32,
                // Capped so that 0 * (-1 / (2 gamma^2)) stays 0 for absurdly narrow lobes.
                ((-0.5 / (g * g)) as f32).max(-f32::MAX),
            )
        });
        ThreadSet {
            albedo: p.albedo,
            coverage: p.coverage,
            nodes,
            consts: SetLanes {
                eta2,
                inv_eta2: 1.0 / eta2,
                f0: ((p.eta - 1.0) / (p.eta + 1.0)).powi(2),
                kd: p.kd,
                one_minus_kd: 1.0 - p.kd,
                norm: [surface.0, volume.0],
                neg_inv_two_var: [surface.1, volume.1],
            },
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

/// The visible length `P_o` of a node seen from `o` alone (spec sections 2.3, 4).
#[inline]
pub(crate) fn visible_length(o: &NodeDir) -> f32 {
    let len = o.len_tn();
    if len > 0.0 { (o.n / len).max(0.0) } else { 0.0 }
}

/// The scattering of one node, `(P M cos(theta_i) f_surface / cos^2(theta_d),
/// P M cos(theta_i) f_volume / (A cos^2(theta_d)), P_o)` (spec sections 2-4): the kernel on
/// one lane, as the weave's point model uses it.
#[inline(always)]
pub(crate) fn node_terms<const SCHLICK: bool>(
    set: &ThreadSet,
    frame: NodeFrame,
    wi: SetDir,
    wo: SetDir,
) -> [f32; 3] {
    let dir = |w: SetDir| DirLanes {
        d: w.d,
        e: w.e,
        z: w.z,
    };
    node_lanes::<f32, SCHLICK>(&set.consts, frame.cos_a, frame.sin_a, dir(wi), dir(wo))
}

/// Nodes are evaluated this many at a time, one per lane of a `wide::f32x8`.
pub(crate) const LANES: usize = 8;

/// [`LANES`] quadrature nodes of either thread set, one per lane, with their sets'
/// constants. The nodes of both sets follow each other (the warp's first), so only one
/// chunk mixes the two; the last chunk is padded with weight-0 nodes of offset 0.
#[derive(Debug, Clone)]
pub(crate) struct NodeChunk {
    pub cos_a: f32x8,
    pub sin_a: f32x8,
    /// Each lane's node weight in the sums of the warp (0 for the weft's lanes) and in
    /// those of the weft.
    pub weight: [f32x8; 2],
    /// The lanes of the weft (all bits set), whose set frame swaps `u` and `v`.
    pub weft: f32x8,
    pub consts: SetLanes<f32x8>,
}

/// Packs the nodes of both sets into chunks, leaving out a set of coverage 0 (its sums
/// are 0).
pub(crate) fn chunks(sets: &[ThreadSet; 2]) -> Vec<NodeChunk> {
    let lanes: Vec<(usize, &Node)> = (0..2)
        .filter(|&j| sets[j].coverage != 0.0)
        .flat_map(|j| sets[j].nodes.iter().map(move |n| (j, n)))
        .collect();
    lanes
        .chunks(LANES)
        .map(|part| {
            let lane = |f: &dyn Fn(usize, &Node) -> f32, pad: f32| {
                f32x8::new(std::array::from_fn(|k| {
                    part.get(k).map_or(pad, |&(j, node)| f(j, node))
                }))
            };
            let consts = |f: &dyn Fn(&SetLanes<f32>) -> f32| {
                lane(&|j, _| f(&sets[j].consts), f(&sets[0].consts))
            };
            NodeChunk {
                cos_a: lane(&|_, n| n.cos_a, 1.0),
                sin_a: lane(&|_, n| n.sin_a, 0.0),
                weight: [0, 1].map(|set| lane(&|j, n| if j == set { n.weight } else { 0.0 }, 0.0)),
                weft: lane(&|j, _| if j == 1 { f32::from_bits(!0) } else { 0.0 }, 0.0),
                consts: SetLanes {
                    eta2: consts(&|c| c.eta2),
                    inv_eta2: consts(&|c| c.inv_eta2),
                    f0: consts(&|c| c.f0),
                    kd: consts(&|c| c.kd),
                    one_minus_kd: consts(&|c| c.one_minus_kd),
                    norm: [0, 1].map(|k| consts(&|c| c.norm[k])),
                    neg_inv_two_var: [0, 1].map(|k| consts(&|c| c.neg_inv_two_var[k])),
                },
            }
        })
        .collect()
}

/// Sums both thread sets' nodes for the pair (wi, wo) in the fabric's local frame.
#[inline]
pub(crate) fn scatter(
    chunks: &[NodeChunk],
    fresnel: FresnelMode,
    wi: Vec3,
    wo: Vec3,
) -> [SetSums; 2] {
    match fresnel {
        FresnelMode::Exact => scatter_chunks::<false>(chunks, wi, wo),
        FresnelMode::Schlick => scatter_chunks::<true>(chunks, wi, wo),
    }
}

fn scatter_chunks<const SCHLICK: bool>(chunks: &[NodeChunk], wi: Vec3, wo: Vec3) -> [SetSums; 2] {
    let splat = |w: Vec3| [w.x, w.y, w.z].map(f32x8::splat);
    let ([ix, iy, iz], [ox, oy, oz]) = (splat(wi), splat(wo));
    // One accumulator per set, term and lane; the lanes are summed in lane order at the end.
    let mut acc = [[f32x8::ZERO; 3]; 2];
    for chunk in chunks {
        // The warp's set frame is (u, v, n), the weft's (v, u, n).
        let dir = |x: f32x8, y: f32x8, z: f32x8| DirLanes {
            d: chunk.weft.blend(y, x),
            e: chunk.weft.blend(x, y),
            z,
        };
        let terms = node_lanes::<f32x8, SCHLICK>(
            &chunk.consts,
            chunk.cos_a,
            chunk.sin_a,
            dir(ix, iy, iz),
            dir(ox, oy, oz),
        );
        for (set, weight) in acc.iter_mut().zip(chunk.weight) {
            for (a, t) in set.iter_mut().zip(terms) {
                *a += weight * t;
            }
        }
    }
    acc.map(|[surface, volume, visible]| SetSums {
        surface: sum_lanes(surface),
        volume: sum_lanes(volume),
        visible: sum_lanes(visible),
    })
}
