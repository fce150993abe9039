//! Unidirectional path tracing: at each hit, one light sample (next-event estimation)
//! and one BSDF sample to continue the path, the two combined by the power heuristic
//! (or either alone, [`Strategy`]); Russian roulette after `rr_depth` bounces. When the
//! light sampler splits its lights into two groups (finite lights and lights at
//! infinity, [`crate::light::LightSampler::splits_groups`]), the first vertex of a path
//! takes one light sample per group, several of the lights at infinity when they hold
//! an environment map, and at a glossy BSDF also more BSDF samples that look for them
//! ([`crate::light::LightSampler::sky_samples`], weighed with Veach's multi-sample MIS;
//! `sky_bsdf.rs`); the later vertices, whose light is a small part of the image's, one
//! among all lights.

use glam::{Vec2, Vec3};
use weft_core::{Ray, power_heuristic};

use super::PathTracer;
use crate::Rgb;
use crate::accel::Leaving;
use crate::differential::RayDifferential;
use crate::interaction::{Interaction, RayOrigins};
use crate::light::{GLOSSY_SKY_BSDF_SAMPLES, LightTarget, ShadingPoint, SkySamples};
use crate::material::Bsdf;
use crate::rng::SampleStream;
use crate::scene::MAX_CROSSINGS;
use crate::settings::Strategy;

/// Gap crossings after which a path ends (as a shadow ray's, weave spec 6.3).
const MAX_GAP_CROSSINGS: u32 = 64;

impl PathTracer<'_> {
    /// Radiance along a camera ray.
    // Inlined into the sample loops (one per kind of tile), as it was before passes moved
    // them to another module: 7% of wall-clock time on the Cornell box (cachegrind: more
    // data references and branch misses when it is called). `#[inline]` alone left it
    // out of line (its prologue and the call cost 1.2 M instructions on the bench box).
    #[inline(always)]
    /// `diff` is the camera ray's differentials, when the scene has a woven cloth.
    pub(crate) fn li(
        &mut self,
        mut ray: Ray,
        mut diff: Option<RayDifferential>,
        s: &mut SampleStream,
    ) -> Rgb {
        let scene = self.scene;
        let mut l = Rgb::ZERO;
        let mut beta = Rgb::ONE;
        let mut specular_bounce = false;
        let mut prev_pdf = 0.0f32;
        // Where light is sampled at a hit: until the hit sets it, the previous vertex,
        // where light sampling would have picked a light found now (one variable for
        // both: copying the vertex over at every bounce cost 9 instructions).
        let mut at = ShadingPoint::new(Vec3::ZERO, Vec3::ZERO);
        // Whether light sampling at the previous vertex took samples per group, and how
        // many the lights at infinity took there.
        let mut prev_split = false;
        let mut prev_sky = SkySamples::ONE;
        let mut depth = 0u32;
        let mut crossings = 0u32;
        let mut mask_crossings = 0u32;
        // The surface the ray leaves (its triangle test is skipped): none for the camera ray.
        let mut from = Leaving::NONE;
        // Rays traced, added to the tracer's count at the end (the loop holds the tracer
        // shared while the scratch is borrowed from it).
        let mut rays = 0u64;
        let mut scratch = self.scratch.borrow_mut();
        // Emission is counted at every bounce, and at the camera ray unless hidden.
        let hide = self.settings.hide_emitters;
        loop {
            rays += 1;
            let Some(hit) = scene.intersect(&ray, from) else {
                // Escaped: environment lights.
                if hide && depth == 0 {
                    break;
                }
                let d = ray.d.normalize();
                for &li in &scene.infinite_lights {
                    let light = &scene.lights[li as usize];
                    let le = light.le(d);
                    if le == Rgb::ZERO {
                        continue;
                    }
                    // The vertex before took `nb` BSDF samples for the lights at infinity,
                    // this path's the first (its delta lobes this one alone).
                    let nb = if specular_bounce {
                        1.0
                    } else {
                        prev_sky.bsdf as f32
                    };
                    let w = self.found_light_weight(depth, specular_bounce, nb * prev_pdf, || {
                        let target = LightTarget::Infinite;
                        self.pdf_light(prev_split, prev_sky, &at, li as usize, d, &target)
                    });
                    l += beta * le * (w / nb);
                }
                break;
            };
            let it = scene.interaction(&hit);
            let wo = -ray.d.normalize();

            // Emission found by the path.
            if let Some((li, le)) = scene.emitted(&it, wo) {
                if le != Rgb::ZERO && !(hide && depth == 0) {
                    let w = self.found_light_weight(depth, specular_bounce, prev_pdf, || {
                        let target = it.as_light_target();
                        self.pdf_light(prev_split, prev_sky, &at, li as usize, -wo, &target)
                    });
                    l += beta * le * w;
                }
            }
            // A see-through surface (a mask's transparent part) lets the path through
            // with its probability: no bounce, the path's vertex stays where it was.
            let (pass, material) = scene.material(&it).pass_through(|| it.texture_context());
            if pass > 0.0 && mask_crossings < MAX_CROSSINGS && (pass >= 1.0 || s.next_1d() < pass) {
                mask_crossings += 1;
                (ray, from) = it.continue_ray(&ray, Leaving::hit(&hit));
                continue;
            }
            mask_crossings = 0;
            if depth >= self.settings.max_depth {
                break;
            }

            let hd = diff.map(|rd| self.hit_differential(&hit, &it, &rd));
            let bsdf = it.bsdf_with_footprint(material, wo, &mut scratch, hd.map(|h| h.uv));
            let flags = bsdf.flags();

            // Next-event estimation.
            let u_light = s.next_1d();
            let u_light2 = s.next_2d();
            // The numbers of the lights at infinity (their group's samples, and the BSDF
            // samples that look for them), drawn only at the first vertex of scenes that
            // split (so the others draw what they drew before), as many as a glossy BSDF
            // takes at any vertex (so that the layout of a pixel's numbers does not
            // depend on the material); a vertex uses what its BSDF takes.
            let split = depth == 0 && scene.light_sampler.splits_groups();
            let (sky, most) = if split {
                let sampler = &scene.light_sampler;
                (
                    sampler.sky_samples(!bsdf.is_diffuse()),
                    sampler.sky_samples(true),
                )
            } else {
                (SkySamples::ONE, SkySamples { light: 0, bsdf: 1 })
            };
            // A crossing of a cloth's gap keeps the vertex before it.
            let before = self.see_through.then_some(at);
            // The reflecting side, and the sums and bins the point keeps, are read and
            // written only by a selection at each point: elsewhere only the position
            // moves (the side stays zero and the rest as made, never written), which
            // saves making the 52-byte point anew at every hit.
            if scene.light_sampler.selects_per_point() {
                at = ShadingPoint::new(it.p, bsdf.reflecting_side());
            } else {
                at.p = it.p;
            }
            let mut origins = RayOrigins::default();
            // The surface this hit's rays leave.
            let leaving = Leaving::hit(&hit);
            let lit = flags.has_density() && !scene.lights.is_empty();
            // One call of `sample_direct`, in a loop over the picks: called from several
            // places (a closure per group), it and the light sampler's pick were compiled
            // out of line (13 M more instructions on the Cornell box, the same calls).
            // The picks' numbers are drawn as the loop reaches them (`sample_direct`
            // draws none, so they are the same numbers in the same order as drawn all
            // first): an array of the picks, built at every hit for the most a vertex
            // can take, cost a scene without an environment map about 50 instructions a
            // hit.
            let mut pick = (if split { Some(0) } else { None }, (u_light, u_light2));
            let mut k = 0;
            loop {
                if lit && k <= sky.light {
                    let (group, u) = pick;
                    l += beta
                        * self.sample_direct(
                            &mut rays,
                            &it,
                            leaving,
                            &mut origins,
                            &mut at,
                            &bsdf,
                            group,
                            u,
                            sky,
                        );
                }
                if k == most.light {
                    break;
                }
                k += 1;
                pick = (Some(1), (s.next_1d(), s.next_2d()));
            }
            if split {
                let mut sky_dirs = [(0.0, Vec2::ZERO); GLOSSY_SKY_BSDF_SAMPLES as usize - 1];
                for u in sky_dirs.iter_mut().take(most.bsdf as usize - 1) {
                    *u = (s.next_1d(), s.next_2d());
                }
                if lit && sky.bsdf > 1 {
                    let dirs = &sky_dirs[..sky.bsdf as usize - 1];
                    l += beta
                        * self.sky_by_bsdf(
                            &mut rays,
                            &it,
                            leaving,
                            &mut origins,
                            &at,
                            &bsdf,
                            sky,
                            dirs,
                        );
                }
            }

            // Continue the path by sampling the BSDF.
            let u_lobe = s.next_1d();
            let u_dir = s.next_2d();
            let Some(bs) = bsdf.sample(u_lobe, u_dir) else {
                break;
            };
            if bs.weight == Rgb::ZERO {
                break;
            }
            beta *= bs.weight;
            if let (Some(rd), Some(hd)) = (&diff, &hd) {
                diff = self.differential_after(&it, material, rd, hd, wo, &bs);
            }
            ray = it.spawn_ray_from(&mut origins, bs.wi);
            from = leaving;
            if self.see_through && Self::is_gap_crossing(material, &bs) {
                // Through a gap: a crossing, not a bounce. The light it finds is weighed
                // against light sampling at the vertex before, whose shadow rays cross
                // the same gap.
                crossings += 1;
                if crossings > MAX_GAP_CROSSINGS {
                    break;
                }
                if let Some(before) = before {
                    at = before;
                }
                continue;
            }
            specular_bounce = bs.specular;
            prev_pdf = bs.pdf;
            prev_split = split;
            prev_sky = sky;
            depth += 1;

            // Russian roulette. Its number is drawn at every bounce (so the next vertex's
            // are the same whatever `rr_depth` is), but computed only when it is read.
            if depth <= self.settings.rr_depth {
                s.skip_1d();
            } else {
                let u_rr = s.next_1d();
                let m = beta.max_element();
                if m < 1.0 {
                    let q = (1.0 - m).max(0.0);
                    if u_rr < q {
                        break;
                    }
                    beta /= 1.0 - q;
                }
            }
        }
        drop(scratch);
        self.rays += rays;
        l
    }

    /// One light sample, with its MIS weight, for the reflected radiance at `it`; the
    /// shadow ray leaves from `origins`, the hit's (the surface `from`), and is counted in `rays`; `u_light`
    /// picks the light (among `group`'s lights, or all for `None`) and `u` the point on it;
    /// `sky` is what the vertex gives the lights at infinity (for their MIS weights).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn sample_direct(
        &self,
        rays: &mut u64,
        it: &Interaction,
        from: Leaving,
        origins: &mut RayOrigins,
        at: &mut ShadingPoint,
        bsdf: &Bsdf,
        group: Option<usize>,
        (u_light, u): (f32, Vec2),
        sky: SkySamples,
    ) -> Rgb {
        let scene = self.scene;
        let strategy = self.settings.strategy;
        let sampler = &scene.light_sampler;
        let picked = match group {
            Some(g) => sampler.sample_li_in(&scene.lights, at, g, u_light, u),
            None => sampler.sample_li(&scene.lights, at, u_light, u),
        };
        let Some((_, pmf, ls)) = picked else {
            return Rgb::ZERO;
        };
        if strategy == Strategy::BsdfOnly && !ls.delta {
            return Rgb::ZERO;
        }
        let f = bsdf.eval(ls.wi);
        if f == Rgb::ZERO {
            return Rgb::ZERO;
        }
        *rays += 1;
        let (shadow, from) = it.shadow_ray(origins, &ls.target, ls.wi, from);
        let through = self.shadow_through(rays, shadow, from);
        if through == Rgb::ZERO {
            return Rgb::ZERO;
        }
        // A group's `n` samples each count 1 / n, and their MIS weight counts n and the
        // `nb` BSDF samples that look for the group's lights (Veach's multi-sample
        // model); both are 1 unless the lights at infinity take several.
        let (n, nb) = match group {
            Some(1) => (sky.light as f32, sky.bsdf as f32),
            _ => (1.0, 1.0),
        };
        let pdf_light = n * (pmf * ls.pdf);
        let w = if ls.delta || strategy == Strategy::LightOnly {
            1.0
        } else {
            power_heuristic(pdf_light, nb * bsdf.pdf(ls.wi))
        };
        f * ls.li * (w / pdf_light) * through
    }

    /// What of the light along `shadow` reaches the surface `from` (whose triangle the
    /// shadow ray skips): through the gaps of a see-through cloth, or through masks (1
    /// unless the segment crosses a mask's transparent part).
    #[inline(always)]
    pub(super) fn shadow_through(&self, rays: &mut u64, shadow: Ray, from: Leaving) -> Rgb {
        if self.see_through {
            self.shadow_through_gaps(rays, shadow, from)
        } else {
            Rgb::splat(self.scene.shadow_transmittance(&shadow, from))
        }
    }

    /// The density with which light sampling at `from` finds direction `wi` towards
    /// `target` on light `i`: within `i`'s group when it took samples per group there
    /// (`split`), times their count (`sky` for the lights at infinity).
    #[inline]
    pub(super) fn pdf_light(
        &self,
        split: bool,
        sky: SkySamples,
        from: &ShadingPoint,
        i: usize,
        wi: Vec3,
        target: &LightTarget,
    ) -> f32 {
        let scene = self.scene;
        if split {
            let sampler = &scene.light_sampler;
            let n = sampler.samples_of_light(i, sky) as f32;
            n * sampler.pdf_li_in(&scene.lights, from, i, wi, target)
        } else {
            (scene.light_sampler).pdf_li(&scene.lights, from, i, wi, target)
        }
    }

    /// The MIS weight of light a path found by sampling the BSDF (emission it hit, or an
    /// environment it escaped to) at bounce `depth`, after a bounce of density
    /// `prev_pdf`. `pdf_light` gives the density with which light sampling would have
    /// found the same light; it is called only when the weight needs it.
    #[inline]
    fn found_light_weight(
        &self,
        depth: u32,
        specular_bounce: bool,
        prev_pdf: f32,
        pdf_light: impl FnOnce() -> f32,
    ) -> f32 {
        let strategy = self.settings.strategy;
        if depth == 0 || specular_bounce || strategy == Strategy::BsdfOnly {
            1.0
        } else if strategy == Strategy::LightOnly {
            0.0
        } else {
            power_heuristic(prev_pdf, pdf_light())
        }
    }
}
