//! The vectorised kernels: evaluation, pdf, sampling and albedo over many rows at once,
//! run on rayon's pool with the GIL released by the caller.
//!
//! [`Model`] is what a [`weft_bsdf::Fabric`] (local frame) and a [`weft_bsdf::Cloth`]
//! (shading frame, two sides) have in common; each kernel maps a model over rows.

use rayon::prelude::*;
use weft_bsdf::{BsdfSample, Cloth, Fabric, Rgb, Vec2, Vec3, directional_albedo};

/// Rows one task handles: a BSDF evaluation is a few microseconds, so a few hundred rows
/// make a task worth scheduling.
const MIN_ROWS_PER_TASK: usize = 64;

/// A scattering model the kernels can map over rows.
pub trait Model: Sync {
    /// The projected BSDF F (cosine included).
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb;
    /// F with the per-set albedos (warp, weft) replaced.
    fn eval_with_albedo(&self, wi: Vec3, wo: Vec3, albedo: [Rgb; 2]) -> Rgb;
    /// The sampling density of `wi` given `wo`.
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32;
    /// A sample of `wi` given `wo`.
    fn sample(&self, wo: Vec3, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample>;
}

impl Model for Fabric {
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        Fabric::eval(self, wi, wo)
    }
    fn eval_with_albedo(&self, wi: Vec3, wo: Vec3, albedo: [Rgb; 2]) -> Rgb {
        Fabric::eval_with_albedo(self, wi, wo, albedo)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        Fabric::pdf(self, wi, wo)
    }
    fn sample(&self, wo: Vec3, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        Fabric::sample(self, wo, u_lobe, u_dir)
    }
}

impl Model for Cloth {
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        Cloth::eval(self, wi, wo)
    }
    fn eval_with_albedo(&self, wi: Vec3, wo: Vec3, albedo: [Rgb; 2]) -> Rgb {
        Cloth::eval_with_albedo(self, wi, wo, albedo)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        Cloth::pdf(self, wi, wo)
    }
    fn sample(&self, wo: Vec3, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        Cloth::sample(self, wo, u_lobe, u_dir)
    }
}

/// `f(i)` for every row `i < n`, in parallel, flattened in row order.
fn map_rows<const W: usize>(n: usize, f: impl Fn(usize) -> [f32; W] + Sync + Send) -> Vec<f32> {
    let rows: Vec<[f32; W]> = (0..n)
        .into_par_iter()
        .with_min_len(MIN_ROWS_PER_TASK)
        .map(f)
        .collect();
    rows.into_iter().flatten().collect()
}

fn rgb(c: Rgb) -> [f32; 3] {
    // No value leaving the binding is NaN or infinite.
    let c = if c.is_finite() { c } else { Rgb::ZERO };
    c.to_array()
}

/// F at every row; `albedo`, when given, holds per row the warp's and the weft's RGB.
pub fn eval(m: &impl Model, wi: &[Vec3], wo: &[Vec3], albedo: Option<&[f32]>) -> Vec<f32> {
    map_rows(wi.len(), |i| {
        rgb(match albedo {
            Some(a) => {
                let a = &a[6 * i..6 * i + 6];
                let sets = [Rgb::new(a[0], a[1], a[2]), Rgb::new(a[3], a[4], a[5])];
                m.eval_with_albedo(wi[i], wo[i], sets)
            }
            None => m.eval(wi[i], wo[i]),
        })
    })
}

/// The conventional BSDF f = F / wi.z at every row (0 where wi.z <= 0).
pub fn eval_conventional(fabric: &Fabric, wi: &[Vec3], wo: &[Vec3]) -> Vec<f32> {
    map_rows(wi.len(), |i| rgb(fabric.eval_conventional(wi[i], wo[i])))
}

/// The sampling density at every row.
pub fn pdf(m: &impl Model, wo: &[Vec3], wi: &[Vec3]) -> Vec<f32> {
    map_rows(wo.len(), |i| {
        let p = m.pdf(wi[i], wo[i]);
        [if p.is_finite() { p } else { 0.0 }]
    })
}

/// One sample per row from `u` (three numbers a row: the lobe's, then the direction's);
/// per row: wi (3), weight (3), pdf (1), all 0 where the draw failed.
pub fn sample(m: &impl Model, wo: &[Vec3], u: &[f32]) -> Vec<f32> {
    map_rows(wo.len(), |i| {
        let u = &u[3 * i..3 * i + 3];
        match m.sample(wo[i], u[0], Vec2::new(u[1], u[2])) {
            Some(s) if s.pdf > 0.0 && s.pdf.is_finite() && s.weight.is_finite() => [
                s.wi.x, s.wi.y, s.wi.z, s.weight.x, s.weight.y, s.weight.z, s.pdf,
            ],
            _ => [0.0; 7],
        }
    })
}

/// The directional albedo and its error estimate at every row: value (3), error (3).
pub fn albedo(fabric: &Fabric, wo: &[Vec3], resolution: (u32, u32)) -> Vec<f32> {
    // Few rows, each a whole integral: one row per task.
    let rows: Vec<[f32; 6]> = wo
        .par_iter()
        .map(|&w| {
            let a = directional_albedo(fabric, w, resolution);
            let (v, e) = (rgb(a.value), rgb(a.error));
            [v[0], v[1], v[2], e[0], e[1], e[2]]
        })
        .collect();
    rows.into_iter().flatten().collect()
}
