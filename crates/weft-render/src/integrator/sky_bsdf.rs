//! The BSDF samples beyond the path's own that a glossy first vertex takes for the
//! lights at infinity ([`crate::light::GLOSSY_SKY_BSDF_SAMPLES`]): each looks along its
//! direction with a shadow ray and adds the light at infinity it finds there, counted
//! 1 / n with the multi-sample power heuristic against the vertex's light samples of
//! those lights. With the path's own BSDF sample (whose light at infinity the path tracer
//! weighs the same way) they are n samples of the BSDF's density for that light: on the
//! glossy cloth's flanks, the sky near its highlight found by the BSDF sample was a
//! third of the remaining variance (docs/performance.md).

use glam::Vec2;
use weft_core::power_heuristic;

use super::PathTracer;
use crate::Rgb;
use crate::accel::Leaving;
use crate::interaction::{Interaction, RayOrigins};
use crate::light::{LightTarget, ShadingPoint, SkySamples};
use crate::material::Bsdf;
use crate::settings::Strategy;

impl PathTracer<'_> {
    /// The light at infinity found by the BSDF samples of `dirs` (one (lobe, direction)
    /// pair each, the vertex's samples after the path's own) at `it`, which took `sky`
    /// samples for those lights, its light samples' weights kept in `at`; shadow rays
    /// leave from `origins` (the surface `from`) and are counted in `rays`. Delta lobes
    /// are the path's own sample's alone (a sample of one adds nothing here).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sky_by_bsdf(
        &self,
        rays: &mut u64,
        it: &Interaction,
        from: Leaving,
        origins: &mut RayOrigins,
        at: &ShadingPoint,
        bsdf: &Bsdf,
        sky: SkySamples,
        dirs: &[(f32, Vec2)],
    ) -> Rgb {
        let scene = self.scene;
        let strategy = self.settings.strategy;
        if strategy == Strategy::LightOnly {
            return Rgb::ZERO;
        }
        let nb = sky.bsdf as f32;
        let mut l = Rgb::ZERO;
        for &(u_lobe, u_dir) in dirs {
            let Some(bs) = bsdf.sample(u_lobe, u_dir) else {
                continue;
            };
            if bs.specular || bs.weight == Rgb::ZERO {
                continue;
            }
            *rays += 1;
            // Towards a light at infinity: the ray's side is its direction's, as a bounce
            // ray's, so skipping the surface it leaves is exact.
            let shadow = it.spawn_ray_from(origins, bs.wi);
            let through = self.shadow_through(rays, shadow, from);
            if through == Rgb::ZERO {
                continue;
            }
            for &li in &scene.infinite_lights {
                let le = scene.lights[li as usize].le(bs.wi);
                if le == Rgb::ZERO {
                    continue;
                }
                let w = if strategy == Strategy::BsdfOnly {
                    1.0
                } else {
                    let target = LightTarget::Infinite;
                    let p_light = self.pdf_light(true, sky, at, li as usize, bs.wi, &target);
                    power_heuristic(nb * bs.pdf, p_light)
                };
                l += bs.weight * le * through * (w / nb);
            }
        }
        l
    }
}
