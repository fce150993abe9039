//! A ray's hit on a surface, with everything shading needs: the point and its error
//! bound, the geometric normal and the shading frame, the texture coordinates. The
//! interaction resolves its material into a [`Bsdf`] and spawns the rays that leave it,
//! offset by the point's error bound so they cannot re-hit the surface.

use glam::{Vec2, Vec3};
use weft_core::{Frame, Ray};

use crate::Rgb;
use crate::differential::UvFootprint;
use crate::light::LightTarget;
use crate::material::{Bsdf, BsdfScratch, Material};
use crate::math::offset_ray_origin;
use crate::texture::{LocalGeometry, TextureContext};

/// A ray's hit on a surface.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    /// Hit point.
    pub p: Vec3,
    /// Absolute error bound on `p`.
    pub p_error: Vec3,
    /// Geometric normal from the winding (front side).
    pub ng: Vec3,
    /// Shading frame: x = thread direction u, z = shading normal.
    pub frame: Frame,
    /// Texture coordinates.
    pub uv: Vec2,
    /// dp/du and dp/dv, world space, for bump maps: computed only on objects whose
    /// material reads them, both zero elsewhere.
    pub dp_duv: [Vec3; 2],
    /// Object index.
    pub object: u32,
    /// The scene triangle hit.
    pub prim: u32,
    /// The hit's barycentric weights of the triangle's second and third corners.
    pub bary: Vec2,
}

impl Interaction {
    /// Where textures are looked up at this point.
    #[inline]
    pub fn texture_context(&self) -> TextureContext {
        let mut ctx =
            TextureContext::new(self.uv, self.p, self.frame.z).on_triangle(self.prim, self.bary);
        if self.dp_duv != [Vec3::ZERO; 2] {
            ctx.local = LocalGeometry {
                dp_du: self.frame.to_local(self.dp_duv[0]),
                dp_dv: self.frame.to_local(self.dp_duv[1]),
                ng: self.frame.to_local(self.ng),
            };
        }
        ctx
    }

    /// The ray that carries on past this point along `ray`'s line, to the same end: for
    /// a ray that crosses the surface without meeting it (a mask's transparent part).
    #[inline]
    pub fn continue_ray(&self, ray: &Ray) -> Ray {
        let o = offset_ray_origin(self.p, self.p_error, self.ng, ray.d);
        if ray.t_max.is_finite() {
            let end = ray.o + ray.d * ray.t_max;
            Ray {
                o,
                d: end - o,
                t_max: 1.0,
            }
        } else {
            Ray { o, ..*ray }
        }
    }

    /// The BSDF of `material` here, seen from world direction `wo`, with the point's
    /// texture-space footprint from ray differentials (read by the woven cloth; `None`:
    /// no differentials); what it builds for `wo` goes into `scratch`.
    #[inline]
    pub fn bsdf_with_footprint<'a, 's>(
        &self,
        material: &'a Material,
        wo: Vec3,
        scratch: &'s mut BsdfScratch<'a>,
        footprint: Option<UvFootprint>,
    ) -> Bsdf<'a, 's> {
        let mut ctx = self.texture_context();
        ctx.footprint = footprint;
        match material {
            Material::TwoSided(t) => {
                Bsdf::two_sided(&t.front, &t.back, &ctx, self.frame, wo, scratch)
            }
            _ => Bsdf::new(material.bxdf(&ctx), self.frame, wo, scratch),
        }
    }

    /// The albedo of `material` here, seen from world direction `wo` (the debug output).
    pub fn albedo(&self, material: &Material, wo: Vec3) -> Rgb {
        material
            .bxdf(&self.texture_context())
            .albedo(self.frame.to_local(wo))
    }

    /// A ray leaving this point in direction `d`.
    #[inline]
    pub fn spawn_ray(&self, d: Vec3) -> Ray {
        Ray::new(offset_ray_origin(self.p, self.p_error, self.ng, d), d)
    }

    /// The shadow ray from this point to a light sample's `target` in direction `wi`: to
    /// just short of a point on a light (both ends offset by their error bounds), or
    /// unbounded towards a light at infinity.
    #[inline]
    pub fn spawn_ray_to(&self, target: &LightTarget, wi: Vec3) -> Ray {
        match *target {
            LightTarget::Point { p, p_error, n } => {
                let o = offset_ray_origin(self.p, self.p_error, self.ng, p - self.p);
                let target = if n == Vec3::ZERO {
                    p
                } else {
                    offset_ray_origin(p, p_error, n, o - p)
                };
                Ray {
                    o,
                    d: target - o,
                    t_max: 1.0 - 1e-4,
                }
            }
            LightTarget::Infinite => self.spawn_ray(wi),
        }
    }

    /// This point as the target of a light sample (for the density of having sampled it).
    #[inline]
    pub fn as_light_target(&self) -> LightTarget {
        LightTarget::Point {
            p: self.p,
            p_error: self.p_error,
            n: self.ng,
        }
    }
}
