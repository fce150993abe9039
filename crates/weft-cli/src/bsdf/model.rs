//! What `weft bsdf eval|sample|pdf` evaluate: the far-field fabric of today when the
//! fabric has neither a `[weave]` nor a transmission, else its woven cloth (weave spec
//! 8.4), seen from the front: the point model at (u, v), the filtered model with the
//! derivatives, the far field without them. The CLI has no position derivatives, so both
//! orientation signs are +1 (weave spec 1.3) and the thread frame is not rotated.

use weft_bsdf::weave::{Footprint, WovenCloth, WovenClothSampler};
use weft_bsdf::{BsdfSample, Fabric, Rgb, Vec2, Vec3};

/// The fabric of one run.
#[derive(Debug)]
pub enum Model {
    /// No weave, no transmission: [`Fabric`] exactly as before the weave existed; the
    /// footprint columns change nothing.
    Far(Box<Fabric>),
    /// A woven or see-through fabric (the back implicit: the front's parameters).
    Woven(Box<WovenCloth>),
}

/// The footprint of a row without `u,v`: no differentials, so the far field.
fn far_footprint() -> Footprint {
    Footprint {
        duv: None,
        ..Footprint::point(0.0, 0.0)
    }
}

impl Model {
    /// Whether the fabric lets light through its gaps, so that rows get `t_r,t_g,t_b`.
    pub fn is_see_through(&self) -> bool {
        matches!(self, Model::Woven(c) if c.is_see_through())
    }

    /// The reflection F (F_pt, F_R or F by the footprint) of the front face; 0 when `wi`
    /// or `wo` is below the surface.
    pub fn eval(&self, wi: Vec3, wo: Vec3, footprint: Option<&Footprint>) -> Rgb {
        match self {
            Model::Far(fabric) => fabric.eval(wi, wo),
            Model::Woven(cloth) => {
                if wo.z < 0.0 {
                    return Rgb::ZERO;
                }
                cloth.eval(footprint.unwrap_or(&far_footprint()), wi, wo)
            }
        }
    }

    /// tau T for the line through `wo`, evaluated on the front (weave spec 6.1, 8.4).
    pub fn transmission(&self, wo: Vec3, footprint: Option<&Footprint>) -> Rgb {
        match self {
            Model::Far(_) => Rgb::ZERO,
            Model::Woven(cloth) => {
                cloth.transmission * cloth.transmittance(footprint.unwrap_or(&far_footprint()), wo)
            }
        }
    }

    /// The sampler's density of reflection samples at `wi` for `wo` (times 1 - P_T with a
    /// transmission, weave spec 7.4); 0 when either is below the surface.
    pub fn pdf(&self, wi: Vec3, wo: Vec3, footprint: Option<&Footprint>) -> f32 {
        match self {
            Model::Far(fabric) => fabric.pdf(wi, wo),
            Model::Woven(cloth) => {
                if !(wi.z >= 0.0 && wo.z >= 0.0) {
                    return 0.0;
                }
                cloth
                    .sampler(footprint.unwrap_or(&far_footprint()), wo)
                    .pdf(wi)
            }
        }
    }

    /// A sampler for one `wo` on the front (`wo.z >= 0`).
    pub fn sampler(&self, wo: Vec3, footprint: Option<&Footprint>) -> Sampler<'_> {
        match self {
            Model::Far(fabric) => Sampler::Far(Box::new(fabric.sampler(wo))),
            Model::Woven(cloth) => Sampler::Woven(Box::new(
                cloth.sampler(footprint.unwrap_or(&far_footprint()), wo),
            )),
        }
    }
}

/// A [`Model`]'s sampler for one `wo` (one per run: both are boxed, being large).
pub enum Sampler<'a> {
    /// The far field's.
    Far(Box<weft_bsdf::FabricSampler<'a>>),
    /// The woven cloth's: the straight-through lobe (wi = -wo, its discrete probability
    /// as pdf) or a reflection.
    Woven(Box<WovenClothSampler<'a>>),
}

impl Sampler<'_> {
    /// One sample, or `None` when the draw failed.
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        match self {
            Sampler::Far(s) => s.sample(u_lobe, u_dir),
            Sampler::Woven(s) => s.sample(u_lobe, u_dir),
        }
    }
}
