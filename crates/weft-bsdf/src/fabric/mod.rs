//! A fabric: two thread sets compiled for evaluation, the projected BSDF F (spec section
//! 4), and its importance sampling (`sample`: the mixture of `mixture`, the node lobes of
//! `lobes`, the per-`wo` table of `table` that a [`FabricSampler`] keeps).

mod density;
mod fill;
mod lobes;
mod mixture;
mod sample;
mod sampler;
mod table;

pub use mixture::{BROAD_COSINE_SHARE, DEFENSIVE_SHARE};
pub use sampler::FabricSampler;

use crate::curve::{self, Node};
use crate::frame::{NodeFrame, SetDir};
use crate::params::FabricParams;
use crate::simd::{Dispatch, SimdLevel};
use crate::thread::{PackedNodes, ThreadSet, scatter, visible_length};
use crate::{FabricError, Rgb, Vec3};
use lobes::SetConsts;
use std::f32::consts::FRAC_1_PI;

/// Q below this gives F = 0 (spec section 4).
const MIN_Q: f32 = 1e-6;

/// A validated fabric, ready to evaluate.
///
/// Built from [`FabricParams`] (or a preset) once; evaluation allocates nothing.
/// Directions are in the local frame `(u, v, n)` of spec section 1 and must be unit vectors.
#[derive(Debug, Clone)]
pub struct Fabric {
    params: FabricParams,
    sets: [ThreadSet; 2],
    /// Both sets' nodes packed for evaluation.
    packed: PackedNodes,
    /// Sampling's constants of each set and the gap lobe's energy per unit `wo.z`
    /// (`(1 - a_1 - a_2) mean(gap)`), computed once instead of at every `wo`.
    set_consts: [SetConsts; 2],
    gap_per_cos: f32,
    /// The instruction set evaluation runs on, detected when the fabric is built.
    dispatch: Dispatch,
}

/// The parts F is made of at one pair of directions, before the albedos are applied.
///
/// `F = sum_j (surface[j] + volume[j] * A_j) + gap * gap_colour`; see [`Fabric::eval_parts`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Parts {
    /// Surface reflection of each set, `a_j S_j^surface / Q` (white).
    pub surface: [f32; 2],
    /// Volume scattering of each set before its albedo, `a_j S_j^volume / (A_j Q)`.
    pub volume: [f32; 2],
    /// The gap term before its colour, `(1 - a_1 - a_2) max(wi.n, 0) max(wo.n, 0) / (pi Q)`.
    pub gap: f32,
}

impl Parts {
    /// Combines the parts with per-set albedos and a gap colour.
    #[inline]
    pub fn combine(&self, albedo: [Rgb; 2], gap: Rgb) -> Rgb {
        Rgb::splat(self.surface[0] + self.surface[1])
            + albedo[0] * self.volume[0]
            + albedo[1] * self.volume[1]
            + gap * self.gap
    }
}

impl Fabric {
    /// Validates the parameters and builds the quadrature nodes.
    pub fn new(params: FabricParams) -> Result<Fabric, FabricError> {
        params.validate()?;
        let sets = [0, 1].map(|j| {
            let p = &params.threads[j];
            ThreadSet::new(
                p,
                curve::nodes(p, params.quadrature, params.tangent_samples),
            )
        });
        let packed = PackedNodes::new(&sets);
        let set_consts = [0, 1].map(|j| SetConsts::new(&params.threads[j]));
        let gap_share = (1.0 - set_consts[0].coverage - set_consts[1].coverage).max(0.0);
        let gap_per_cos = gap_share * (params.gap.element_sum() / 3.0);
        Ok(Fabric {
            params,
            sets,
            packed,
            set_consts,
            gap_per_cos,
            dispatch: Dispatch::best(),
        })
    }

    /// The instruction set [`Fabric::eval`] runs on: the widest this processor has,
    /// unless [`Fabric::with_simd_level`] chose another. The levels that fuse multiply-adds
    /// give each other's bits, and those that do not ([`SimdLevel::fuses`]).
    pub fn simd_level(&self) -> SimdLevel {
        self.dispatch.level()
    }

    /// This fabric evaluated on `level`, for comparisons between levels (the same bits at
    /// every level of one [`SimdLevel::fuses`], the last places apart between the two
    /// kinds); `None` when this processor does not
    /// have `level` ([`SimdLevel::is_available`]).
    pub fn with_simd_level(mut self, level: SimdLevel) -> Option<Fabric> {
        self.dispatch = Dispatch::at(level)?;
        Some(self)
    }

    /// The preset named `key` (see [`crate::PRESET_KEYS`]).
    pub fn preset(key: &str) -> Result<Fabric, FabricError> {
        Fabric::new(crate::presets::preset(key)?)
    }

    /// The parameters this fabric was built from.
    pub fn params(&self) -> &FabricParams {
        &self.params
    }

    /// The number of quadrature nodes of both sets.
    fn node_count(&self) -> usize {
        self.sets[0].nodes.len() + self.sets[1].nodes.len()
    }

    /// The quadrature nodes of thread set `j` (0 = warp, 1 = weft).
    pub fn nodes(&self, j: usize) -> &[Node] {
        &self.sets[j].nodes
    }

    /// The projected BSDF `F(wi, wo)` of spec section 4, linear RGB.
    ///
    /// It already contains the foreshortening: integrate it against incident radiance
    /// over solid angle without another cosine. 0 when either direction is below the
    /// surface (z < 0) or not finite.
    #[inline]
    pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        self.eval_with_albedo(wi, wo, [self.sets[0].albedo, self.sets[1].albedo])
    }

    /// [`Fabric::eval`] with each thread set's albedo replaced, e.g. from a texture.
    #[inline]
    pub fn eval_with_albedo(&self, wi: Vec3, wo: Vec3, albedo: [Rgb; 2]) -> Rgb {
        self.eval_parts(wi, wo).combine(albedo, self.params.gap)
    }

    /// The conventional BSDF `f = F / wi.n` for `wi.n > 0`, 0 otherwise (spec section 4).
    ///
    /// Unbounded as `wi` approaches the surface plane; prefer [`Fabric::eval`].
    pub fn eval_conventional(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if wi.z > 0.0 {
            self.eval(wi, wo) / wi.z
        } else {
            Rgb::ZERO
        }
    }

    /// The parts of F at (wi, wo), so a host can apply its own albedos.
    pub fn eval_parts(&self, wi: Vec3, wo: Vec3) -> Parts {
        if !(wi.z >= 0.0 && wo.z >= 0.0 && wi.is_finite() && wo.is_finite()) {
            return Parts::default();
        }
        let sums = scatter(&self.packed, self.params.fresnel, self.dispatch, wi, wo);
        let [a1, a2] = [self.sets[0].coverage, self.sets[1].coverage];
        let gap_share = (1.0 - a1 - a2).max(0.0);
        let q = a1 * sums[0].visible + a2 * sums[1].visible + gap_share * wo.z;
        if q.is_nan() || q < MIN_Q {
            return Parts::default();
        }
        let inv_q = 1.0 / q;
        Parts {
            surface: [a1 * sums[0].surface * inv_q, a2 * sums[1].surface * inv_q],
            volume: [a1 * sums[0].volume * inv_q, a2 * sums[1].volume * inv_q],
            gap: gap_share * FRAC_1_PI * wi.z * wo.z * inv_q,
        }
    }

    /// The visible area `Q(wo)` of spec section 4.
    pub fn visible_area(&self, wo: Vec3) -> f32 {
        if !(wo.z >= 0.0 && wo.is_finite()) {
            return 0.0;
        }
        let [a1, a2] = [self.sets[0].coverage, self.sets[1].coverage];
        let visible = |j: usize| {
            let w = SetDir::new(j, wo);
            self.sets[j]
                .nodes
                .iter()
                .map(|node| node.weight * visible_length(&NodeFrame::of(node).to_node(w)))
                .sum::<f32>()
        };
        a1 * visible(0) + a2 * visible(1) + (1.0 - a1 - a2).max(0.0) * wo.z
    }
}
