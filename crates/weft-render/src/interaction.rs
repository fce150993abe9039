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
use crate::math::{offset_ray_origin, offset_ray_origin_to};
use crate::texture::{LocalGeometry, TextureContext};

/// The origins of the rays that leave one hit, each side's computed when first asked for:
/// the offset depends on a ray's direction only through the side of the surface it leaves
/// to, and a hit's shadow ray and its next ray mostly leave to the same side (one offset
/// instead of two, bit for bit the same origin).
#[derive(Clone, Copy, Debug, Default)]
pub struct RayOrigins {
    front: Option<Vec3>,
    back: Option<Vec3>,
}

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
        // Made only where a model reads it (not for a constant diffuse).
        let ctx = || TextureContext {
            footprint,
            ..self.texture_context()
        };
        match material {
            Material::TwoSided(t) => {
                Bsdf::two_sided(&t.front, &t.back, ctx, self.frame, wo, scratch)
            }
            _ => Bsdf::new(material.bxdf(&ctx()), self.frame, wo, scratch),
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
        self.spawn_ray_from(&mut RayOrigins::default(), d)
    }

    /// [`Interaction::spawn_ray`], its origin from (or kept in) `origins`, this point's.
    #[inline]
    pub fn spawn_ray_from(&self, origins: &mut RayOrigins, d: Vec3) -> Ray {
        Ray::new(self.ray_origin(origins, d), d)
    }

    /// Where a ray towards `w` leaves this point ([`offset_ray_origin`]), computed once
    /// per side of the surface in `origins`.
    #[inline]
    fn ray_origin(&self, origins: &mut RayOrigins, w: Vec3) -> Vec3 {
        let back = w.dot(self.ng) < 0.0;
        let side = if back {
            &mut origins.back
        } else {
            &mut origins.front
        };
        *side.get_or_insert_with(|| offset_ray_origin_to(self.p, self.p_error, self.ng, back))
    }

    /// The shadow ray from this point to a light sample's `target` in direction `wi`: to
    /// just short of a point on a light (both ends offset by their error bounds), or
    /// unbounded towards a light at infinity; its origin from (or kept in) `origins`,
    /// this point's.
    #[inline]
    pub fn spawn_ray_to(&self, origins: &mut RayOrigins, target: &LightTarget, wi: Vec3) -> Ray {
        match *target {
            LightTarget::Point { p, p_error, n } => {
                let o = self.ray_origin(origins, p - self.p);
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
            LightTarget::Infinite => self.spawn_ray_from(origins, wi),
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

#[cfg(test)]
mod tests {
    use super::*;
    use weft_core::Pcg32;

    /// Rays that share a hit's `RayOrigins` leave from the origin `offset_ray_origin`
    /// gives each of them on its own, bit for bit, whichever side is asked for first and
    /// for directions on the surface (the front, as `w.dot(n) < 0` is false).
    #[test]
    fn shared_origins_are_each_rays_own_offset() {
        let mut rng = Pcg32::new(3);
        let mut v =
            |s: f32| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * s - s / 2.0;
        for _ in 0..500 {
            let ng = v(2.0).normalize();
            let it = Interaction {
                p: v(20.0),
                p_error: v(1e-4).abs(),
                ng,
                frame: Frame::from_normal(ng),
                uv: Vec2::ZERO,
                dp_duv: [Vec3::ZERO; 2],
                object: 0,
                prim: 0,
                bary: Vec2::ZERO,
            };
            let on_surface = Frame::from_normal(ng).x;
            let dirs = [v(2.0), v(2.0), -ng, ng, on_surface, v(2.0)];
            let mut origins = RayOrigins::default();
            for d in dirs {
                let own = offset_ray_origin(it.p, it.p_error, it.ng, d);
                let shared = it.spawn_ray_from(&mut origins, d).o;
                assert_eq!(
                    own.to_array().map(f32::to_bits),
                    shared.to_array().map(f32::to_bits)
                );
                let target = LightTarget::Point {
                    p: it.p + d * 3.0,
                    p_error: Vec3::ZERO,
                    n: Vec3::ZERO,
                };
                let shadow = it.spawn_ray_to(&mut origins, &target, d);
                let own = offset_ray_origin(it.p, it.p_error, it.ng, (it.p + d * 3.0) - it.p);
                assert_eq!(
                    own.to_array().map(f32::to_bits),
                    shadow.o.to_array().map(f32::to_bits)
                );
            }
        }
    }
}
