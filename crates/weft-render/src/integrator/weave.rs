//! What the woven cloth adds to the path tracer (weave spec 5.1, 6.3): ray differentials
//! for camera rays and their delta bounces, the texture-space footprint at a hit, and
//! shadow rays that cross see-through cloth instead of stopping at it. A scene without a
//! woven cloth takes none of these paths, so its images stay as they were.

use glam::{Vec2, Vec3};
use weft_core::Ray;

use super::PathTracer;
use crate::Rgb;
use crate::accel::{Leaving, TriHit};
use crate::differential::{
    DeltaBounce, HitDifferential, RayDifferential, camera_differential, differential_scale,
    hit_differential, propagate,
};
use crate::interaction::Interaction;
use crate::material::{BsdfSample, Material};
use crate::scene::Scene;

/// Crossings of see-through cloth after which a shadow ray counts as blocked.
const MAX_CROSSINGS: u32 = 64;

/// Whether any material of `scene` is a woven cloth.
pub(super) fn has_woven_cloth(scene: &Scene) -> bool {
    scene
        .materials
        .iter()
        .any(|m| matches!(m, Material::WovenCloth(_)))
}

/// Whether any material of `scene` is a cloth whose gaps let light through.
pub(super) fn has_see_through_cloth(scene: &Scene) -> bool {
    scene
        .materials
        .iter()
        .any(|m| matches!(m, Material::WovenCloth(w) if w.cloth.is_see_through()))
}

impl PathTracer<'_> {
    /// The differentials of camera ray `ray` through `film` (lens sample `u_lens`), when
    /// the scene has a woven cloth to read them.
    #[inline]
    pub(crate) fn camera_differential(
        &self,
        ray: &Ray,
        film: Vec2,
        u_lens: Vec2,
    ) -> Option<RayDifferential> {
        if !self.differentials {
            return None;
        }
        let s = self.settings;
        Some(camera_differential(
            &self.scene.camera,
            ray,
            film,
            s.resolution,
            u_lens,
            differential_scale(s.spp),
        ))
    }

    /// The differentials of ray differential `rd` at the hit `it`.
    pub(super) fn hit_differential(
        &self,
        hit: &TriHit,
        it: &Interaction,
        rd: &RayDifferential,
    ) -> HitDifferential {
        let (dpdu, dpdv) = self.scene.position_derivatives(hit);
        hit_differential(rd, it.p, it.ng, &it.frame, dpdu, dpdv)
    }

    /// The differentials of the ray leaving `it` after the sample `bs` from `wo`: carried
    /// through delta bounces, dropped after any other scattering (weave spec 5.1).
    pub(super) fn differential_after(
        &self,
        it: &Interaction,
        material: &Material,
        rd: &RayDifferential,
        hd: &HitDifferential,
        wo: Vec3,
        bs: &BsdfSample,
    ) -> Option<RayDifferential> {
        if !bs.specular {
            return None;
        }
        let n = it.frame.z;
        let bounce = if (bs.wi + wo).length_squared() < 1e-10 {
            DeltaBounce::Through
        } else if bs.wi.dot(it.ng) * wo.dot(it.ng) > 0.0 {
            DeltaBounce::Reflect
        } else {
            let Material::Dielectric(d) = material else {
                return None;
            };
            DeltaBounce::Refract(if wo.dot(n) > 0.0 { d.eta } else { 1.0 / d.eta })
        };
        propagate(rd, hd, it.p, n, wo, bs.wi, bounce)
    }

    /// Whether the sample `bs` of `material` is the straight-through lobe of a
    /// see-through gap: a crossing, not a bounce, for the path's MIS bookkeeping.
    pub(super) fn is_gap_crossing(material: &Material, bs: &BsdfSample) -> bool {
        bs.specular && matches!(material, Material::WovenCloth(_))
    }

    /// What reaches along the shadow ray `ray` when it may cross see-through cloth: 0 at
    /// any other surface, else the product of `T tau(w)` over the cloth it crosses
    /// (weave spec 6.3), at most [`MAX_CROSSINGS`] of them; the rays it traces after the
    /// first are counted in `rays`.
    /// The ray leaves `from`.
    pub(super) fn shadow_through_gaps(
        &self,
        rays: &mut u64,
        mut ray: Ray,
        mut from: Leaving,
    ) -> Rgb {
        let scene = self.scene;
        let mut tr = Rgb::ONE;
        // The end of a finite shadow ray, kept fixed while its origin moves on.
        let end = ray.t_max.is_finite().then(|| ray.o + ray.d * ray.t_max);
        for _ in 0..=MAX_CROSSINGS {
            let Some(hit) = scene.intersect(&ray, from) else {
                return tr;
            };
            let it = scene.interaction(&hit);
            let Material::WovenCloth(w) = scene.material(&it) else {
                return Rgb::ZERO;
            };
            let d = ray.d.normalize();
            let t = w.cloth.shadow_transmittance(
                f64::from(it.uv.x),
                f64::from(it.uv.y),
                it.frame.to_local(d),
            );
            tr *= t;
            if tr == Rgb::ZERO {
                return tr;
            }
            *rays += 1;
            (ray, from) = it.continue_to(d, end, Leaving::hit(&hit));
        }
        Rgb::ZERO
    }
}
