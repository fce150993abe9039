//! One light sample per group: the lights at infinity and the finite lights each get a
//! pick of their own at a point when both groups have lights (see the docs of
//! `sampler`): the same weights and fixed shares restricted to a group.

use glam::{Vec2, Vec3};

use super::{LightSampler, MAX_PER_POINT, PerPoint, ShadingPoint};
use crate::distribution::Distribution1D;
use crate::light::{Light, LightSample, LightTarget};

/// Light samples of the lights at infinity at a vertex that takes one per group, when
/// they hold an environment map: its sun is most of the light on the sides facing it,
/// and a glossy cloth's BSDF varies across the sun's disc, which the map's sampling (by
/// radiance) cannot follow; a second sample halves that variance for the price of one
/// more shadow ray and BSDF evaluation (a constant sky keeps one).
pub const SKY_SAMPLES: u32 = 2;

/// Light samples of the lights at infinity at such a vertex when its BSDF is glossy (not
/// Lambertian): there the cloth's BSDF varies across the sun's disc and over the sky
/// near its highlight, and the sky's samples at such vertices were most of the default
/// image's remaining error (docs/performance.md).
pub const GLOSSY_SKY_SAMPLES: u32 = 4;

/// BSDF samples that look for the lights at infinity at such a vertex when its BSDF is
/// glossy: the path continues with the first; the others only gather the lights at
/// infinity they find (with a shadow ray).
pub const GLOSSY_SKY_BSDF_SAMPLES: u32 = 2;

/// What a vertex that takes light samples per group gives the lights at infinity: its
/// light samples and its BSDF samples, each counted 1 / its count, and both counts in
/// the multi-sample MIS weights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SkySamples {
    /// Light samples of the lights at infinity.
    pub light: u32,
    /// BSDF samples that gather the lights at infinity (the path's own is the first).
    pub bsdf: u32,
}

impl SkySamples {
    /// One of each: a vertex that does not split, or lights at infinity without an
    /// environment map.
    pub const ONE: SkySamples = SkySamples { light: 1, bsdf: 1 };
}

/// The group of a light: 1 for the lights at infinity (environments, directional
/// lights), 0 for finite ones.
pub(super) fn group_of(l: &Light) -> usize {
    usize::from(l.is_environment() || matches!(l, Light::Directional { .. }))
}

impl PerPoint {
    /// The fixed shares of `group` (all lights for `None`).
    #[inline]
    pub(super) fn fixed_of(&self, group: Option<usize>) -> &Distribution1D {
        group.map_or(&self.fixed, |g| &self.fixed_in[g])
    }

    /// The sum of the weights `w` of each group's lights, in light order.
    #[inline]
    pub(super) fn group_sums(&self, w: &[f32; MAX_PER_POINT]) -> [f32; 2] {
        let mut sums = [0.0f32; 2];
        for (&g, &x) in self.group.iter().zip(w) {
            sums[g] += x;
        }
        sums
    }
}

impl LightSampler {
    /// Whether the path tracer takes one light sample per group (finite lights, lights
    /// at infinity) at a path's first vertex, with [`LightSampler::sample_li_in`]: when the lights
    /// are selected at each point and both groups have lights with power.
    #[inline]
    pub fn splits_groups(&self) -> bool {
        self.split
    }

    /// Whether lights are selected by their weight at each point, the only selection
    /// that reads a [`ShadingPoint`]'s normal (otherwise a fixed share, and the point's
    /// position alone is read).
    #[inline]
    pub fn selects_per_point(&self) -> bool {
        self.per_point.is_some()
    }

    /// The samples the lights at infinity take at a vertex that takes light samples per
    /// group, whose BSDF is `glossy` or not: with an environment map [`SKY_SAMPLES`] light
    /// samples, or [`GLOSSY_SKY_SAMPLES`] and [`GLOSSY_SKY_BSDF_SAMPLES`] BSDF samples at a
    /// glossy one; otherwise one of each. (The finite lights always take one.)
    #[inline]
    pub fn sky_samples(&self, glossy: bool) -> SkySamples {
        match (self.sky_map, glossy) {
            (false, _) => SkySamples::ONE,
            (true, false) => SkySamples {
                light: SKY_SAMPLES,
                bsdf: 1,
            },
            (true, true) => SkySamples {
                light: GLOSSY_SKY_SAMPLES,
                bsdf: GLOSSY_SKY_BSDF_SAMPLES,
            },
        }
    }

    /// The light samples light `i`'s group takes at a vertex that took light samples per
    /// group, `sky` of them for the lights at infinity (1 for a finite light).
    #[inline]
    pub fn samples_of_light(&self, i: usize, sky: SkySamples) -> u32 {
        match &self.per_point {
            Some(pp) if self.split && pp.group[i] == 1 => sky.light,
            _ => 1,
        }
    }

    /// [`LightSampler::sample_li`] among the lights of `group` alone (0 finite, 1 at
    /// infinity), when [`LightSampler::splits_groups`]: the probability of the pick is
    /// within the group. Keeps both groups' sums of the weights in `at`.
    #[inline]
    pub(crate) fn sample_li_in(
        &self,
        lights: &[Light],
        at: &mut ShadingPoint,
        group: usize,
        u_light: f32,
        u: Vec2,
    ) -> Option<(usize, f32, LightSample)> {
        debug_assert!(self.split);
        self.pick(lights, at, Some(group), u_light, u)
    }

    /// The density with which [`LightSampler::sample_li_in`] for light `i`'s group
    /// returns `wi` towards `target` on light `i` (as [`LightSampler::pdf_li`]).
    #[inline]
    pub(crate) fn pdf_li_in(
        &self,
        lights: &[Light],
        from: &ShadingPoint,
        i: usize,
        wi: Vec3,
        target: &LightTarget,
    ) -> f32 {
        let Some(pp) = self.per_point.as_ref().filter(|_| self.split) else {
            return self.pdf_li(lights, from, i, wi, target);
        };
        pp.pdf_li(lights, from, i, wi, target, Some(pp.group[i]))
    }
}
