//! The fabric model seen by the optimiser: residuals and their Jacobian over a data set.

use crate::data::{Dataset, Quantity};
use crate::lm::Problem;
use crate::space::{AtBound, ParamSpace};
use rayon::prelude::*;
use weft_bsdf::{Fabric, FabricParams, ThreadParams};

/// How residuals are measured (docs/fitting.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Loss {
    /// `(model - measured) / max(|reference|, floor)`: every point counts alike, whatever
    /// its magnitude. The reference is the measured value in the first round and the
    /// model of the previous round after that (iterative reweighting, as for a
    /// quasi-likelihood with variance proportional to the value squared), which removes
    /// the bias of about -2 noise^2 that measured denominators give under multiplicative
    /// noise. The floor is 1e-3 of the mean |measured| value.
    #[default]
    Relative,
    /// `model - measured`, in the file's units: bright highlights dominate.
    Absolute,
    /// The relative residual (with the same reweighting) through Huber's function with
    /// threshold 0.1 (10%):
    /// quadratic below, linear above, so outliers pull less.
    Huber,
}

/// The Huber threshold on relative residuals.
pub const HUBER_DELTA: f64 = 0.1;

/// The relative finite-difference step of the structural parameters (see `jacobian`).
pub const RELATIVE_STEP: f64 = 1e-3;

/// Model values at every point: RGB and the per-set volume parts (before albedo), both in
/// the data set's quantity.
#[derive(Debug, Clone, Copy, Default)]
pub struct Values {
    /// Model value per channel.
    pub rgb: [f64; 3],
    /// `d rgb[c] / d albedo_j[c]`: the volume part of set j.
    pub volume: [f64; 2],
}

/// Evaluates `fabric` at every measurement of `data`, in parallel over points.
pub fn evaluate(fabric: &Fabric, data: &Dataset) -> Vec<Values> {
    let params = fabric.params();
    let albedo = [params.threads[0].albedo, params.threads[1].albedo];
    data.points
        .par_iter()
        .with_min_len(64)
        .map(|p| {
            let parts = fabric.eval_parts(p.wi, p.wo);
            let rgb = parts.combine(albedo, params.gap);
            let scale = match data.quantity {
                Quantity::Projected => 1.0,
                Quantity::Conventional => 1.0 / f64::from(p.wi.z),
            };
            Values {
                rgb: rgb.to_array().map(|v| f64::from(v) * scale),
                volume: parts.volume.map(|v| f64::from(v) * scale),
            }
        })
        .collect()
}

/// The fabric's quadrature nodes written as a tangent curve of flat pieces joined by
/// jumps, one piece per node, so that the nodes stay fixed while lobe widths change.
///
/// Under the default node-count rule (spec section 3) the number of nodes depends on
/// gamma_s and gamma_v, which makes the model jump where a count changes; freezing the
/// nodes makes it smooth for the optimiser. The result evaluates to the same F (to f32
/// rounding of the node angles).
pub fn freeze_nodes(params: &FabricParams) -> Result<FabricParams, weft_bsdf::FabricError> {
    let fabric = Fabric::new(params.clone())?;
    let mut frozen = params.clone();
    for j in 0..2 {
        let nodes = fabric.nodes(j);
        let t: &mut ThreadParams = &mut frozen.threads[j];
        let degrees = |a: f32| (f64::from(a).to_degrees().clamp(-90.0, 90.0)) as f32;
        if nodes.len() <= 1 {
            t.offsets = nodes.iter().map(|n| degrees(n.offset)).collect();
            if t.offsets.is_empty() {
                t.offsets.push(0.0);
            }
            t.lengths = None;
            continue;
        }
        let mut offsets = Vec::with_capacity(2 * nodes.len());
        let mut lengths = Vec::with_capacity(2 * nodes.len());
        for (k, n) in nodes.iter().enumerate() {
            offsets.extend([degrees(n.offset); 2]);
            if k > 0 {
                lengths.push(0.0);
            }
            lengths.push(n.weight);
        }
        t.offsets = offsets;
        t.lengths = Some(lengths);
    }
    frozen.tangent_samples = None;
    frozen.quadrature = weft_bsdf::Quadrature::Midpoint;
    Ok(frozen)
}

/// The node count of each set: what [`freeze_nodes`] keeps fixed.
pub fn node_counts(params: &FabricParams) -> Result<[usize; 2], weft_bsdf::FabricError> {
    let fabric = Fabric::new(params.clone())?;
    Ok([fabric.nodes(0).len(), fabric.nodes(1).len()])
}

/// Residuals of a parameter space against a data set, with a fixed base fabric.
pub struct Model<'a> {
    /// The data.
    pub data: &'a Dataset,
    /// The free parameters.
    pub space: &'a ParamSpace,
    /// The fabric the free parameters are applied to (frozen nodes, or the start itself).
    pub base: FabricParams,
    /// The loss.
    pub loss: Loss,
    /// Per residual (3 per point): the factor turning `model - measured` into the residual
    /// before the Huber function: sqrt(relative weight) ([`Dataset::relative_weights`]),
    /// over the relative denominator if relative.
    pub factor: Vec<f64>,
}

impl<'a> Model<'a> {
    /// A model over `base`; relative denominators from `reference` (model values, one
    /// per point) or, when `None`, from the measured values.
    pub fn new(
        data: &'a Dataset,
        space: &'a ParamSpace,
        base: FabricParams,
        loss: Loss,
        reference: Option<&[Values]>,
    ) -> Model<'a> {
        let floor = relative_floor(data);
        let weights = data.relative_weights();
        let factor = data
            .points
            .iter()
            .enumerate()
            .flat_map(|(i, p)| {
                let w = weights[i].sqrt();
                let denominator = reference.map_or(p.value, |r| r[i].rgb);
                denominator.map(|d| match loss {
                    Loss::Absolute => w,
                    Loss::Relative | Loss::Huber => w / d.abs().max(floor),
                })
            })
            .collect();
        Model {
            data,
            space,
            base,
            loss,
            factor,
        }
    }

    /// The fabric at `x`.
    pub fn fabric(&self, x: &[f64]) -> Fabric {
        // The space keeps x feasible, so the only way this fails is a bug in the space.
        Fabric::new(self.space.apply(&self.base, x))
            .expect("a feasible parameter vector gives a valid fabric")
    }

    /// Model values at `x`.
    pub fn values(&self, x: &[f64]) -> Vec<Values> {
        evaluate(&self.fabric(x), self.data)
    }

    /// `model - measured` scaled by the loss factor, before the Huber function.
    fn scaled_errors(&self, values: &[Values]) -> Vec<f64> {
        values
            .iter()
            .zip(&self.data.points)
            .flat_map(|(v, p)| [0, 1, 2].map(|c| v.rgb[c] - p.value[c]))
            .zip(&self.factor)
            .map(|(e, f)| e * f)
            .collect()
    }

    /// `d residual / d scaled error` of the Huber function (1 for the other losses).
    fn huber(&self, e: f64) -> (f64, f64) {
        if self.loss != Loss::Huber || e.abs() <= HUBER_DELTA {
            (e, 1.0)
        } else {
            let r = (2.0 * HUBER_DELTA * e.abs() - HUBER_DELTA * HUBER_DELTA).sqrt();
            (r.copysign(e), HUBER_DELTA / r)
        }
    }
}

/// The floor of relative residual denominators: 1e-3 of the mean |measured| value.
pub fn relative_floor(data: &Dataset) -> f64 {
    let n = 3 * data.points.len();
    let mean = data
        .points
        .iter()
        .flat_map(|p| p.value)
        .map(f64::abs)
        .sum::<f64>()
        / n as f64;
    (1e-3 * mean).max(f64::MIN_POSITIVE)
}

impl Problem for Model<'_> {
    fn residuals(&self, x: &[f64]) -> Vec<f64> {
        self.scaled_errors(&self.values(x))
            .into_iter()
            .map(|e| self.huber(e).0)
            .collect()
    }

    /// Albedo columns are exact (the model is linear in each albedo channel, with the
    /// volume part as coefficient). The other columns are central differences with a
    /// relative step of 1e-3 (one-sided at a bound), divided by the step as actually
    /// taken after rounding the parameter to f32: the model evaluates in f32, whose
    /// relative rounding (~1e-7 per operation, ~1e-6 after the quadrature sums) would
    /// swamp a step of 1e-7, while at 1e-3 it costs ~1e-3 of the derivative and the
    /// central difference's truncation error is ~1e-6.
    fn jacobian(&self, x: &[f64], _r: &[f64]) -> Vec<Vec<f64>> {
        let values = self.values(x);
        let errors = self.scaled_errors(&values);
        let chain: Vec<f64> = errors.iter().map(|&e| self.huber(e).1).collect();
        let space = self.space;
        (0..x.len())
            .map(|k| {
                let p = space.free[k];
                let mut col = vec![0.0; errors.len()];
                if let crate::space::Kind::Albedo(c) = p.kind {
                    for (i, v) in values.iter().enumerate() {
                        let idx = 3 * i + c;
                        col[idx] = v.volume[p.set] * self.factor[idx] * chain[idx];
                    }
                    return col;
                }
                let h = RELATIVE_STEP * x[k].abs().max(1.0);
                let lo = (x[k] - h).max(space.lower[k]);
                let hi = (x[k] + h).min(space.upper_at(k, x));
                let at = |v: f64| {
                    let mut y = x.to_vec();
                    y[k] = f64::from(v as f32);
                    y
                };
                let (xl, xh) = (at(lo), at(hi));
                let dx = xh[k] - xl[k];
                if dx <= 0.0 {
                    return col;
                }
                let (vl, vh) = (self.values(&xl), self.values(&xh));
                for (i, (a, b)) in vl.iter().zip(&vh).enumerate() {
                    for c in 0..3 {
                        let idx = 3 * i + c;
                        col[idx] = (b.rgb[c] - a.rgb[c]) / dx * self.factor[idx] * chain[idx];
                    }
                }
                col
            })
            .collect()
    }

    fn project(&self, x: &mut [f64]) {
        self.space.project(x);
    }

    fn bound_side(&self, k: usize, x: &[f64]) -> i32 {
        match self.space.at_bound(k, x) {
            AtBound::No => 0,
            AtBound::Lower => -1,
            AtBound::Upper | AtBound::CoverageSum => 1,
        }
    }
}
