//! `normalmap` and `bumpmap`, Mitsuba 3's adapters: any material evaluated in a shading
//! frame tilted at each point, by a normal read from a texture or by the gradient of a
//! height texture.
//!
//! - **Normal map:** the texture's colour `c` gives the normal `n = 2c - 1` in the shading
//!   frame (so (0.5, 0.5, 1) leaves the surface as it is). Use a `raw` bitmap.
//! - **Bump map:** the luminance gradient `g` of the height texture, times `scale`,
//!   replaces the normal components of dp/du and dp/dv (in the shading frame,
//!   dp/du' = (dp/du.x, dp/du.y, scale g_u), likewise for v), and the normal is
//!   dp/du' x dp/dv', turned to the geometric normal's side. A constant offset of the
//!   height changes nothing.
//!
//! Then, as Mitsuba 3.7 and later do it:
//! - `flip_invalid_normals` (default true): when `wo` lies on the other side of the
//!   perturbed normal than of the shading normal (`wo.z (wo . n) <= 0`), the normal's
//!   tangential part is negated (Schüssler et al. 2017's fold).
//! - The perturbed frame is n with x = the shading frame's x made orthogonal to n
//!   (Gram-Schmidt: x - n n.x, normalised; y = n x x). For cloth this is the thread
//!   direction: the threads follow the tilted surface, still along u as seen from above.
//!   Where n is along x (a normal lying in the surface, no x left), x falls back to y,
//!   and a normal of zero or non-finite length to the unperturbed z.
//! - The model is evaluated with both directions in the perturbed frame; a `wi` on
//!   different sides of the shading normal and the perturbed one is dropped (eval, pdf
//!   and samples 0).
//! - `use_shadowing_function` (default true): eval and sample weights are multiplied by
//!   Conty Estevez et al. 2019's terminator term, `2 / (1 + sqrt(1 + a2 tan^2 theta_i))`
//!   with `a2 = min(tan^2 theta_n / 8, 1)`, `theta_i` of `wi` in the unperturbed frame,
//!   `theta_n` of the perturbed normal. The pdf is the nested model's.
//!
//! The term depends on `wi` only and the fold on `wo` only, so a perturbed material is
//! not reciprocal (Mitsuba's is not either).
//!
//! The nested material is kept by reference with the surface point and resolved at each
//! call, as in `blend`.

use glam::{Vec2, Vec3};
use weft_core::Frame;

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use super::{BsdfScratch, Material};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// How a perturbed material tilts its normal.
#[derive(Clone, Debug)]
pub enum Perturbation {
    /// A normal map: the colour `c` is the normal `2c - 1` in the shading frame.
    Normal(RgbTexture),
    /// A bump map: the luminance of `height` is a displacement along the normal, its uv
    /// gradient multiplied by `scale`.
    Bump {
        /// The height field (its luminance).
        height: RgbTexture,
        /// The gradient multiplier.
        scale: f32,
    },
}

/// A material with its shading normal tilted by a normal or bump map.
#[derive(Clone, Debug)]
pub struct PerturbedMaterial {
    /// The tilt.
    pub perturbation: Perturbation,
    /// The material evaluated in the tilted frame.
    pub nested: Box<Material>,
    /// Fold the normal's tangential part over when `wo` is behind it.
    pub flip_invalid_normals: bool,
    /// Multiply by the terminator shadowing term.
    pub use_shadowing_function: bool,
}

impl PerturbedMaterial {
    /// The perturbed normal at `ctx` in the shading frame, not normalised, before the fold.
    fn normal(&self, ctx: &TextureContext) -> Vec3 {
        match &self.perturbation {
            Perturbation::Normal(t) => t.eval(ctx) * 2.0 - Vec3::ONE,
            Perturbation::Bump { height, scale } => {
                let g = height.luminance_gradient(ctx) * *scale;
                let l = &ctx.local;
                let dp_du = Vec3::new(l.dp_du.x, l.dp_du.y, g.x);
                let dp_dv = Vec3::new(l.dp_dv.x, l.dp_dv.y, g.y);
                let n = dp_du.cross(dp_dv);
                if l.ng.dot(n) < 0.0 { -n } else { n }
            }
        }
    }

    /// Whether the perturbation needs the surface's dp/du and dp/dv.
    pub(crate) fn needs_uv_derivatives(&self) -> bool {
        matches!(self.perturbation, Perturbation::Bump { .. })
    }
}

impl MaterialModel for PerturbedMaterial {
    type Bxdf<'a> = PerturbedBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> PerturbedBxdf<'_> {
        PerturbedBxdf {
            nested: &self.nested,
            ctx: *ctx,
            n: self.normal(ctx),
            flip: self.flip_invalid_normals,
            shadowing: self.use_shadowing_function,
        }
    }
}

/// A perturbed material at one hit.
#[derive(Clone, Copy, Debug)]
pub struct PerturbedBxdf<'a> {
    /// The material evaluated in the tilted frame.
    pub nested: &'a Material,
    /// The surface point it is resolved at.
    pub ctx: TextureContext,
    /// The perturbed normal in the shading frame, not normalised, before the fold.
    pub n: Vec3,
    /// Fold the normal when `wo` is behind it.
    pub flip: bool,
    /// Apply the terminator term.
    pub shadowing: bool,
}

/// tan^2 theta of a unit vector in its frame.
#[inline]
fn tan2_theta(v: Vec3) -> f32 {
    (1.0 - v.z * v.z).max(0.0) / (v.z * v.z)
}

impl PerturbedBxdf<'_> {
    /// The perturbed frame seen from `wo` (its axes in the shading frame), or None when
    /// it is the shading frame itself (directions then pass through unchanged, bit for
    /// bit).
    #[inline]
    fn frame(&self, wo: Vec3) -> Option<Frame> {
        let mut n = self.n;
        if self.flip && wo.z * wo.dot(n) <= 0.0 {
            n = Vec3::new(-n.x, -n.y, n.z);
        }
        let inv_len = n.length_recip();
        if !(inv_len > 0.0 && inv_len.is_finite()) {
            return None;
        }
        let z = n * inv_len;
        if z == Vec3::Z {
            return None;
        }
        let s = Vec3::X - z * z.x;
        let inv_s = s.length_recip();
        let x = if inv_s.is_finite() {
            s * inv_s
        } else {
            Vec3::Y
        };
        Some(Frame {
            x,
            y: z.cross(x),
            z,
        })
    }

    /// The terminator term for `wi` (shading frame) under the perturbed normal `n`.
    #[inline]
    fn shadowing(&self, n: Vec3, wi: Vec3) -> f32 {
        if !self.shadowing {
            return 1.0;
        }
        let a2 = (0.125 * tan2_theta(n)).min(1.0);
        2.0 / (1.0 + (1.0 + a2 * tan2_theta(wi)).sqrt())
    }
}

impl<'a> Bxdf<'a> for PerturbedBxdf<'a> {
    /// The nested model's scratch, allocated at the first `prepare`.
    type Scratch = Option<Box<BsdfScratch<'a>>>;

    fn flags(&self) -> BsdfFlags {
        self.nested.bxdf(&self.ctx).flags()
    }

    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        let s = scratch.get_or_insert_with(Default::default);
        let wo_p = self.frame(wo).map_or(wo, |f| f.to_local(wo));
        self.nested.bxdf(&self.ctx).prepare(wo_p, s);
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        let nested = self.nested.bxdf(&self.ctx);
        let Some(f) = self.frame(wo) else {
            return nested.eval(wi, wo);
        };
        let wi_p = f.to_local(wi);
        if wi.z * wi_p.z <= 0.0 {
            return Rgb::ZERO;
        }
        nested.eval(wi_p, f.to_local(wo)) * self.shadowing(f.z, wi)
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32 {
        let Some(s) = scratch else { return 0.0 };
        let nested = self.nested.bxdf(&self.ctx);
        let Some(f) = self.frame(wo) else {
            return nested.pdf(wi, wo, s);
        };
        let wi_p = f.to_local(wi);
        if wi.z * wi_p.z <= 0.0 {
            return 0.0;
        }
        nested.pdf(wi_p, f.to_local(wo), s)
    }

    fn sample(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
        scratch: &Self::Scratch,
    ) -> Option<BsdfSample> {
        let s = scratch.as_ref()?;
        let nested = self.nested.bxdf(&self.ctx);
        let Some(f) = self.frame(wo) else {
            return nested.sample(wo, u_lobe, u, s);
        };
        let wo_p = f.to_local(wo);
        if wo_p.z == 0.0 {
            return None;
        }
        let mut bs = nested.sample(wo_p, u_lobe, u, s)?;
        let wi = f.to_world(bs.wi);
        if wi.z * bs.wi.z <= 0.0 {
            return None;
        }
        bs.wi = wi;
        bs.weight *= self.shadowing(f.z, wi);
        Some(bs)
    }

    fn albedo(&self, wo: Vec3) -> Rgb {
        let wo_p = self.frame(wo).map_or(wo, |f| f.to_local(wo));
        self.nested.bxdf(&self.ctx).albedo(wo_p)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use weft_bsdf::{Cloth, Fabric};
    use weft_stats::Pcg32;

    use super::*;
    use crate::material::{Bsdf, ConductorFresnel, MaterialBxdf, checks};
    use crate::texture::{Bitmap, ImageTexture, Wrap};

    const IDENTITY: Frame = Frame {
        x: Vec3::X,
        y: Vec3::Y,
        z: Vec3::Z,
    };

    fn ctx() -> TextureContext {
        TextureContext::at_uv(Vec2::new(0.3, 0.7))
    }

    /// Materials to wrap: diffuse, a rough conductor, a mirror and cloth.
    fn nested() -> Vec<Material> {
        vec![
            Material::diffuse(Rgb::new(0.8, 0.5, 0.3)),
            Material::conductor(
                ConductorFresnel::Reflectance(Rgb::new(1.0, 0.78, 0.34)),
                0.3,
            ),
            Material::conductor(ConductorFresnel::Reflectance(Rgb::ONE), 0.0),
            Material::cloth(Cloth::new(
                Fabric::preset("polyester-satin-charmeuse").unwrap(),
            )),
        ]
    }

    /// A normal map of one colour: the normal `n` encoded as `(n + 1) / 2`.
    fn normal_map(nested: Material, n: Vec3, flip: bool, shadow: bool) -> Material {
        Material::Perturbed(PerturbedMaterial {
            perturbation: Perturbation::Normal(RgbTexture::Constant((n + Vec3::ONE) * 0.5)),
            nested: Box::new(nested),
            flip_invalid_normals: flip,
            use_shadowing_function: shadow,
        })
    }

    fn uniform_sphere(rng: &mut Pcg32) -> Vec3 {
        weft_core::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()))
    }

    /// The map of the unperturbed normal (0, 0, 1) changes nothing, bit for bit: eval,
    /// pdf and samples of every wrapped material from every side.
    #[test]
    fn flat_normal_map_is_the_bare_material_bit_for_bit() {
        let mut rng = Pcg32::new(5);
        for m in nested() {
            let wrapped = normal_map(m.clone(), Vec3::Z, true, true);
            for wo in checks::outgoing() {
                let (mut s0, mut s1) = (BsdfScratch::default(), BsdfScratch::default());
                let b0 = Bsdf::new(m.bxdf(&ctx()), IDENTITY, wo, &mut s0);
                let b1 = Bsdf::new(wrapped.bxdf(&ctx()), IDENTITY, wo, &mut s1);
                for _ in 0..500 {
                    let wi = uniform_sphere(&mut rng);
                    assert_eq!(b0.eval(wi).to_array(), b1.eval(wi).to_array());
                    assert_eq!(b0.pdf(wi).to_bits(), b1.pdf(wi).to_bits());
                    let (ul, u) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
                    assert_eq!(
                        format!("{:?}", b0.sample(ul, u)),
                        format!("{:?}", b1.sample(ul, u))
                    );
                }
            }
        }
    }

    /// A constant normal tilted by theta about y is the bare material in the frame turned
    /// about y by theta. By hand: n = (sin t, 0, cos t), and Gram-Schmidt of x gives
    /// (1 - sin^2 t, 0, -sin t cos t) / cos t = (cos t, 0, -sin t), y = n x x = (0, 1, 0);
    /// a direction's perturbed coordinates are (x cos t - z sin t, y, x sin t + z cos t).
    /// For cloth this is the thread direction tilted with the surface. Without the fold
    /// and the shadowing term the values agree; with the term, eval is scaled by
    /// 2 / (1 + sqrt(1 + a2 tan^2 theta_i)) with a2 = tan^2 t / 8.
    #[test]
    fn tilted_normal_map_is_the_material_in_the_turned_frame() {
        let t = 30f32.to_radians();
        let (st, ct) = t.sin_cos();
        let n = Vec3::new(st, 0.0, ct);
        let turn = |v: Vec3| Vec3::new(v.x * ct - v.z * st, v.y, v.x * st + v.z * ct);
        let mut rng = Pcg32::new(9);
        for m in nested() {
            if !m.bxdf(&ctx()).flags().has_density() {
                // The mirror: a sample is wo reflected about n, 2 (wo . n) n - wo.
                let wrapped = normal_map(m.clone(), n, false, false);
                let b = wrapped.bxdf(&ctx());
                let mut scratch = BsdfScratch::default();
                for _ in 0..200 {
                    let wo = uniform_sphere(&mut rng);
                    let wi = 2.0 * wo.dot(n) * n - wo;
                    b.prepare(wo, &mut scratch);
                    let s = b.sample(wo, 0.5, Vec2::splat(0.5), &scratch);
                    if wo.z * wo.dot(n) > 0.0 && wi.z * wi.dot(n) > 0.0 {
                        let s = s.expect("a valid mirror direction");
                        assert!((s.wi - wi).length() < 1e-5, "{} vs {wi}", s.wi);
                    } else if wi.z * wi.dot(n) <= 0.0 {
                        assert!(s.is_none(), "{s:?} for wo {wo}");
                    }
                }
                continue;
            }
            for shadow in [false, true] {
                let wrapped = normal_map(m.clone(), n, false, shadow);
                let (b0, b1) = (m.bxdf(&ctx()), wrapped.bxdf(&ctx()));
                let mut checked = 0;
                for _ in 0..2000 {
                    let (wi, wo) = (uniform_sphere(&mut rng), uniform_sphere(&mut rng));
                    let (wi_t, wo_t) = (turn(wi), turn(wo));
                    let mut expected = if wi.z * wi_t.z > 0.0 {
                        b0.eval(wi_t, wo_t)
                    } else {
                        Rgb::ZERO
                    };
                    if shadow {
                        let tan2 = |v: Vec3| (1.0 - v.z * v.z) / (v.z * v.z);
                        let a2 = (st * st / (ct * ct)) / 8.0;
                        expected *= 2.0 / (1.0 + (1.0 + a2 * tan2(wi)).sqrt());
                    }
                    let got = b1.eval(wi, wo);
                    let tol = 2e-4 * expected.max_element().max(1e-3);
                    assert!(
                        (got - expected).abs().max_element() <= tol,
                        "{m:?} shadow {shadow}: {got} vs {expected} at wi {wi} wo {wo}"
                    );
                    checked += (expected != Rgb::ZERO) as u32;
                }
                assert!(
                    checked > 200,
                    "{m:?}: only {checked} nonzero values compared"
                );
            }
        }
    }

    /// The fold: seen from behind the tilted normal (wo.z (wo . n) <= 0) the material
    /// sees the normal with its tangential part negated, (-sin t, 0, cos t).
    #[test]
    fn fold_mirrors_the_normal_for_a_viewer_behind_it() {
        let t = 40f32.to_radians();
        let m = Material::diffuse(Rgb::ONE);
        let folded = normal_map(m.clone(), Vec3::new(t.sin(), 0.0, t.cos()), true, false);
        let mirrored = normal_map(m, Vec3::new(-t.sin(), 0.0, t.cos()), false, false);
        // wo 70 degrees down on -x: behind n (wo . n < 0), above the surface.
        let wo = Vec3::new(-(70f32.to_radians().sin()), 0.0, 70f32.to_radians().cos());
        assert!(wo.dot(Vec3::new(t.sin(), 0.0, t.cos())) < 0.0);
        let wi = Vec3::new(0.2, 0.3, 0.9).normalize();
        let (a, _) = folded.eval_pdf_local(&ctx(), wi, wo);
        let (b, _) = mirrored.eval_pdf_local(&ctx(), wi, wo);
        assert_eq!(a, b);
        assert!(a.x > 0.0);
    }

    /// A bump map of slope k along u, scaled by s, on a flat parameterisation tilts the
    /// normal to dp/du' x dp/dv' = (1, 0, s k) x (0, 1, 0) = (-s k, 0, 1): the same as a
    /// normal map of that normal. The height is a 2 x 1 bitmap of 0 and 1, whose bilinear
    /// slope between the pixel centres is 1 per pixel, k = 2 per unit of u.
    #[test]
    fn bump_map_slope_is_the_normal_by_hand() {
        let ramp = RgbTexture::Bitmap(Arc::new(Bitmap {
            image: Arc::new(ImageTexture {
                width: 2,
                height: 1,
                pixels: vec![Rgb::ZERO, Rgb::ONE],
            }),
            nearest: false,
            wrap: Wrap::Clamp,
        }));
        let s = 0.5;
        let n = Vec3::new(-s * 2.0, 0.0, 1.0).normalize();
        let mut rng = Pcg32::new(13);
        for m in nested() {
            let bump = Material::Perturbed(PerturbedMaterial {
                perturbation: Perturbation::Bump {
                    height: ramp.clone(),
                    scale: s,
                },
                nested: Box::new(m.clone()),
                flip_invalid_normals: true,
                use_shadowing_function: true,
            });
            let normal = normal_map(m, n, true, true);
            let c = TextureContext::at_uv(Vec2::new(0.4, 0.5));
            let (b0, b1) = (bump.bxdf(&c), normal.bxdf(&c));
            for _ in 0..500 {
                let (wi, wo) = (uniform_sphere(&mut rng), uniform_sphere(&mut rng));
                let (x, y) = (b0.eval(wi, wo), b1.eval(wi, wo));
                assert!(
                    (x - y).abs().max_element() <= 1e-4 * x.max_element().max(1e-2),
                    "{x} vs {y}"
                );
            }
        }
    }

    /// Every property check on normal maps tilted several ways over diffuse and a rough
    /// conductor (cloth's own tests check its sampler; not reciprocity: the fold depends on wo and the terminator
    /// term on wi, as in Mitsuba).
    #[test]
    fn perturbed_materials_pass_every_check() {
        let normals = [
            Vec3::new(0.3, -0.2, 0.9),
            Vec3::new(-0.25, 0.1, 0.95),
            Vec3::new(0.05, 0.7, 0.3),
        ];
        let bases: Vec<Material> = nested().into_iter().take(2).collect();
        // The chi-square on the milder tilts, for the conductor from normal incidence
        // only: the perturbed horizon cuts slivers off cells near the geometric one,
        // which the quadrature can miss while grazing samples land in them (the harness
        // fails outright on those). The other checks from everywhere.
        let chi2_cases = |k: usize, m: usize, j: usize| k < 2 && (m == 0 || j == 0);
        let count = (0..3)
            .flat_map(|k| (0..bases.len()).flat_map(move |m| (0..4).map(move |j| (k, m, j))))
            .filter(|&(k, m, j)| chi2_cases(k, m, j))
            .count() as u32;
        let mut seed = 0;
        for (k, n) in normals.into_iter().enumerate() {
            for (mi, m) in bases.iter().enumerate() {
                let wrapped = normal_map(m.clone(), n, true, true);
                let b: MaterialBxdf = wrapped.bxdf(&ctx());
                for (j, wo) in checks::outgoing().into_iter().enumerate() {
                    if chi2_cases(k, mi, j) {
                        checks::chi2(b, wo, count, seed);
                        seed += 1;
                    }
                    checks::consistency(b, wo);
                    let (a, se) = checks::albedo(b, wo, 50_000);
                    assert!(a <= 1.0 + 4.0 * se, "albedo {a} +- {se} from {wo}");
                }
            }
        }
    }
}
