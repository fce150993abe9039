//! Light selection: at each shading point, by the light each light gives that point,
//! when the scene has few lights of the kinds it can bound; otherwise a fixed share per
//! group (lights at infinity, finite lights) and power within a group.
//!
//! **At a point.** Each light's weight is a bound of the irradiance it gives the point
//! without shadows, on the side the point's BSDF reflects to (when it only reflects):
//! an area light's radiance times its area over the squared distance to its bounding
//! sphere, times bounds of the cosines at the receiver and at the emitter over that
//! sphere; a point light's intensity over the squared distance times the receiver's
//! cosine; a directional light's irradiance times that cosine; a constant environment's
//! radiance times pi (4 pi with no side); and an environment map's tiles of directions
//! (`env_tiles.rs`), each a light of its own, their energy times the largest cosine
//! between a normal of the point's bin of normals and a direction of the tile (a table
//! per map, so a point looks up its bin instead of weighing 128 tiles). So a light behind the reflecting side, or an environment's
//! directions below the point's horizon, are not sampled, and the sun of an environment
//! gets the samples where it lights the point. The weights are an estimate, not the
//! contribution: where one is zero but light arrives, BSDF sampling still finds it, with
//! MIS weight 1 (the weight uses the same selection probability, computed again at the
//! path's previous vertex).
//!
//! A quarter of every pick ([`DEFENSIVE`]) goes by the fixed shares below, whatever the
//! point.
//!
//! **Fixed shares** (more than [`MAX_PER_POINT`] lights, or a spot or projector light,
//! or a single light): as in pbrt-v4's light BVH, the lights at infinity (n of them)
//! together get n / (n + 1) of the probability when the scene also has finite lights, and
//! the finite lights the rest; a group whose power is zero gives its share to the other.
//! Power alone starved a small bright light beside an environment, whose "power" is its
//! radiance over a disc the size of the scene.
//!
//! **One pick per group** ([`LightSampler::splits_groups`]): when a scene selected at each
//! point has lights of both groups, the path tracer takes one light sample from each
//! group at the first vertex of a path ([`LightSampler::sample_li_in`],
//! [`LightSampler::pdf_li_in`], in `sampler/groups.rs`):
//! the same weights and fixed shares, restricted to the group's lights and renormalised.
//! One pick among all lights adds the variance of the pick itself (a light picked with
//! probability p counts 1/p times); in the default scene, a key light beside an
//! environment with a sun, that was most of the image's error. Lights at infinity that
//! hold an environment map take [`SKY_SAMPLES`](groups::SKY_SAMPLES) samples there, and at a glossy BSDF
//! [`GLOSSY_SKY_SAMPLES`](groups::GLOSSY_SKY_SAMPLES) light samples and [`GLOSSY_SKY_BSDF_SAMPLES`] BSDF samples
//! ([`LightSampler::sky_samples`]; the path tracer counts each 1 / n and weighs them by
//! the multi-sample power heuristic).
//!
//! **One number for the pick and the sample.** In a scene with an environment map a
//! pick takes the light sample's first number `u.x` (the fixed quarter below
//! `DEFENSIVE`, the point's weights above) and passes the remainder within the picked
//! slot on as the sample's `u.x`, the separate pick number going unused: the pick and the
//! point in the tile then come from one 2D draw, so the Sobol samples of a pixel that pick
//! the sun's tile keep their stratification, where with a pick number of their own they
//! were a random subset of it.

use glam::{Vec2, Vec3};

use super::{Light, LightSample, LightTarget};
use crate::distribution::Distribution1D;
use crate::math::luminance;

mod groups;
use groups::group_of;
pub use groups::{GLOSSY_SKY_BSDF_SAMPLES, SkySamples};

/// The largest `f32` below 1.
const ONE_BELOW: f32 = 1.0 - f32::EPSILON / 2.0;

/// Most lights weighed at each point.
pub const MAX_PER_POINT: usize = 16;

/// Where light is sampled for: a point, and the normal of the side its BSDF reflects to
/// (zero when it also transmits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingPoint {
    /// Position.
    pub p: Vec3,
    /// Unit normal of the reflecting side, or zero.
    pub n: Vec3,
    /// The sum of the selection weights here, once [`LightSampler::sample_li`] has
    /// computed it (NaN before), so that the MIS weight of a light the path finds next
    /// needs only that light's weight.
    weight_sum: f32,
    /// The same per group (finite lights, lights at infinity), once
    /// [`LightSampler::sample_li_in`] has computed it (NaN before).
    group_sum: [f32; 2],
    /// Per light, for an environment map the bin of normals holding `n`, once
    /// `weight_sum` is known: a bin costs a direction's uv (two `atan2`), and a point
    /// needed it up to three times (each group's light sample, then the density of the
    /// light a BSDF sample finds).
    bins: [u8; MAX_PER_POINT],
}

impl ShadingPoint {
    /// The point `p` whose BSDF reflects to the side of `n` (zero: to every side).
    #[inline]
    pub fn new(p: Vec3, n: Vec3) -> ShadingPoint {
        ShadingPoint {
            p,
            n,
            weight_sum: f32::NAN,
            group_sum: [f32::NAN; 2],
            bins: [0; MAX_PER_POINT],
        }
    }
}

/// What a light's selection weight at a point is computed from.
#[derive(Clone, Copy, Debug)]
enum Entry {
    /// An area light: bounding sphere, radiance luminance times area, and the emitting
    /// side's normal when the light is flat and one-sided.
    Area {
        centre: Vec3,
        radius: f32,
        flux: f32,
        normal: Option<Vec3>,
    },
    /// A point light: intensity luminance.
    Point { position: Vec3, intensity: f32 },
    /// A directional light: irradiance luminance.
    Directional { direction: Vec3, irradiance: f32 },
    /// A constant environment: radiance luminance.
    Constant { radiance: f32 },
    /// An environment map: its tiles are its slots.
    EnvMap,
}

/// Per-point selection: one entry per light, an environment map's tiles after its
/// light's entry.
#[derive(Clone, Debug)]
struct PerPoint {
    /// Per light: what its weight comes from, and its first slot in the weights.
    entries: Vec<(Entry, usize)>,
    /// The light of each slot, and the tile for an environment map's.
    slots: Vec<(usize, usize)>,
    /// The fixed shares over the slots (an environment map's tiles by their energy), of
    /// which every pick takes [`DEFENSIVE`].
    fixed: Distribution1D,
    /// Per light: its group (0 finite, 1 at infinity).
    group: Vec<usize>,
    /// The fixed shares restricted to each group's slots.
    fixed_in: [Distribution1D; 2],
    /// Whether a pick takes its number from the light sample's first one and passes
    /// the remainder on (when a light is an environment map).
    reuse: bool,
}

/// The part of the probability given by the fixed shares at every point: the weights of
/// a point are an estimate, which for a BSDF far from Lambertian (velvet's rim at grazing
/// angles) can rate a light low where it gives much light; with this floor the
/// probability of a pick is never below a quarter of the fixed shares'.
pub const DEFENSIVE: f32 = 0.25;

/// Picks lights: by their light at the point, or a fixed share per group and power.
#[derive(Clone, Debug)]
pub struct LightSampler {
    dist: Distribution1D,
    per_point: Option<PerPoint>,
    /// For a scene of one light, the probability `dist` gives its pick (always the
    /// light's, whatever the number that picks), taken once here: the search of `dist`
    /// cost about 30 instructions per light sample on the Cornell box.
    only: Option<f32>,
    /// Whether both groups have lights with power, selected at each point.
    split: bool,
    /// Whether the scene splits and its lights at infinity hold an environment map, so
    /// that they take more than one sample ([`LightSampler::sky_samples`]).
    sky_map: bool,
}

/// The cosine bound over a cone of half-angle d around unit `w` (`cos_d`, `sin_d`) for
/// unit `n`: the largest cos(n, x) for x in the cone, at least 0.
#[inline]
fn cone_cos(n: Vec3, w: Vec3, cos_d: f32, sin_d: f32) -> f32 {
    let c = n.dot(w).clamp(-1.0, 1.0);
    if c >= cos_d {
        return 1.0;
    }
    let s = (1.0 - c * c).max(0.0).sqrt();
    (c * cos_d + s * sin_d).max(0.0)
}

impl Entry {
    fn new(light: &Light) -> Option<Entry> {
        Some(match light {
            Light::Area(a) => {
                let mut centre = Vec3::ZERO;
                let mut weight = 0.0f32;
                for t in &a.triangles {
                    let area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
                    centre += (t[0] + t[1] + t[2]) * (area / 3.0);
                    weight += area;
                }
                if weight > 0.0 {
                    centre /= weight;
                } else if let Some(t) = a.triangles.first() {
                    centre = t[0];
                }
                let radius = a
                    .triangles
                    .iter()
                    .flatten()
                    .map(|v| v.distance(centre))
                    .fold(0.0f32, f32::max)
                    * (1.0 + 1e-4);
                let normals = a
                    .triangles
                    .iter()
                    .map(|t| (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero());
                let first = normals.clone().next().unwrap_or(Vec3::ZERO);
                let flat = first != Vec3::ZERO && normals.clone().all(|n| n.dot(first) > 0.9999);
                Entry::Area {
                    centre,
                    radius,
                    flux: luminance(a.emission.radiance).max(0.0) * a.area,
                    normal: (flat && !a.emission.two_sided).then_some(first),
                }
            }
            Light::Point {
                position,
                intensity,
            } => Entry::Point {
                position: *position,
                intensity: luminance(*intensity).max(0.0),
            },
            Light::Directional {
                direction,
                irradiance,
            } => Entry::Directional {
                direction: *direction,
                irradiance: luminance(*irradiance).max(0.0),
            },
            Light::ConstantEnv { radiance } => Entry::Constant {
                radiance: luminance(*radiance).max(0.0),
            },
            Light::EnvMap(_) => Entry::EnvMap,
            Light::Spot { .. } | Light::Projective(_) => return None,
        })
    }

    /// The weight at `at` (an environment map's is its tiles', from its table).
    #[inline]
    fn weight(&self, at: &ShadingPoint) -> f32 {
        let n = at.n;
        let receiver = |w: Vec3| {
            if n == Vec3::ZERO {
                1.0
            } else {
                n.dot(w).max(0.0)
            }
        };
        let v = match *self {
            Entry::Area {
                centre,
                radius,
                flux,
                normal,
            } => {
                let d = centre - at.p;
                let d2 = d.length_squared();
                let r2 = radius * radius;
                if d2 <= r2 {
                    return flux / r2.max(f32::MIN_POSITIVE);
                }
                let dist = d2.sqrt();
                let w = d / dist;
                let sin_d = radius / dist;
                let cos_d = (1.0 - sin_d * sin_d).max(0.0).sqrt();
                let cos_r = if n == Vec3::ZERO {
                    1.0
                } else {
                    cone_cos(n, w, cos_d, sin_d)
                };
                let cos_e = normal.map_or(1.0, |nl| cone_cos(nl, -w, cos_d, sin_d));
                flux * cos_r * cos_e / d2
            }
            Entry::Point {
                position,
                intensity,
            } => {
                let d = position - at.p;
                let d2 = d.length_squared();
                if d2 == 0.0 {
                    return 0.0;
                }
                intensity * receiver(d / d2.sqrt()) / d2
            }
            Entry::Directional {
                direction,
                irradiance,
            } => irradiance * receiver(direction),
            Entry::Constant { radiance } => {
                let sphere = if n == Vec3::ZERO { 4.0 } else { 1.0 };
                radiance * std::f32::consts::PI * sphere
            }
            Entry::EnvMap => 0.0,
        };
        if v.is_finite() { v.max(0.0) } else { 0.0 }
    }
}

impl PerPoint {
    fn new(lights: &[Light], fixed: &Distribution1D) -> Option<PerPoint> {
        let mut entries = Vec::with_capacity(lights.len());
        let mut slots = Vec::new();
        let mut shares: Vec<f32> = Vec::new();
        for (i, l) in lights.iter().enumerate() {
            let e = Entry::new(l)?;
            entries.push((e, slots.len()));
            let share = fixed.discrete_pdf(i);
            match l {
                Light::EnvMap(m) => {
                    slots.extend((0..m.tile_count()).map(|t| (i, t)));
                    let energies = m.tile_energies();
                    let sum: f64 = energies.iter().map(|&e| f64::from(e)).sum();
                    shares.extend(energies.iter().map(|&e| {
                        if sum > 0.0 {
                            (f64::from(share) * f64::from(e) / sum) as f32
                        } else {
                            0.0
                        }
                    }));
                }
                _ => {
                    slots.push((i, 0));
                    shares.push(share);
                }
            }
        }
        let group: Vec<usize> = lights.iter().map(group_of).collect();
        let fixed_in = [0, 1].map(|g| {
            let restricted: Vec<f32> = (slots.iter().zip(&shares))
                .map(|(&(i, _), &x)| if group[i] == g { x } else { 0.0 })
                .collect();
            Distribution1D::new(&restricted)
        });
        (slots.len() >= 2 && lights.len() <= MAX_PER_POINT).then(|| PerPoint {
            entries,
            slots,
            fixed: Distribution1D::new(&shares),
            group,
            fixed_in,
            reuse: lights.iter().any(|l| matches!(l, Light::EnvMap(_))),
        })
    }

    /// The density of a pick among all lights (`group` None) or within `group`, times the
    /// light's density towards `wi`: the weights' sum kept at `from`, or recomputed when
    /// it was not kept (NaN).
    #[inline]
    fn pdf_li(
        &self,
        lights: &[Light],
        from: &ShadingPoint,
        i: usize,
        wi: Vec3,
        target: &LightTarget,
        group: Option<usize>,
    ) -> f32 {
        let mut bins = from.bins;
        let kept = group.map_or(from.weight_sum, |g| from.group_sum[g]);
        let total = if kept.is_nan() {
            let mut w = [0.0f32; MAX_PER_POINT];
            let all = self.weights(lights, from, &mut w, &mut bins);
            group.map_or(all, |g| self.group_sums(&w)[g])
        } else {
            kept
        };
        let (k, weight, pdf) = self.weight_and_pdf(lights, from, (i, bins[i]), wi, target);
        self.pmf(group, k, weight, total) * pdf
    }

    /// The probability of picking slot `k` of weight `w` when the weights sum to
    /// `total`: the point's share and the fixed one mixed (the fixed alone where no light
    /// has weight).
    #[inline]
    fn pmf(&self, group: Option<usize>, k: usize, w: f32, total: f32) -> f32 {
        let fixed = self.fixed_of(group).discrete_pdf(k);
        if total > 0.0 && total.is_finite() {
            (1.0 - DEFENSIVE) * (w / total) + DEFENSIVE * fixed
        } else {
            fixed
        }
    }

    /// Every light's weight at `at` into `out`, and for an environment map the bin of
    /// normals its tiles are weighed by into `bins` (`at`'s own once it has them); returns
    /// the sum (the same sum wherever it is computed).
    #[inline]
    fn weights(
        &self,
        lights: &[Light],
        at: &ShadingPoint,
        out: &mut [f32; MAX_PER_POINT],
        bins: &mut [u8; MAX_PER_POINT],
    ) -> f32 {
        let known = !at.weight_sum.is_nan();
        let mut total = 0.0f32;
        for (i, (e, _)) in self.entries.iter().enumerate() {
            out[i] = match (e, &lights[i]) {
                (Entry::EnvMap, Light::EnvMap(m)) => {
                    // Bins are below 129 (`env_tiles::BINS` plus one).
                    bins[i] = if known {
                        at.bins[i]
                    } else {
                        m.tile_bin(at.n) as u8
                    };
                    m.bin_total(usize::from(bins[i]))
                }
                _ => e.weight(at),
            };
            total += out[i];
        }
        total
    }

    /// Light `i`'s slot for direction `wi` (an environment map's tile holding it), its
    /// weight at `at` (for an environment map in bin `bin` of normals), and the light's
    /// (or tile's) density for `wi`.
    #[inline]
    fn weight_and_pdf(
        &self,
        lights: &[Light],
        at: &ShadingPoint,
        (i, bin): (usize, u8),
        wi: Vec3,
        target: &LightTarget,
    ) -> (usize, f32, f32) {
        let (entry, first) = self.entries[i];
        match (&lights[i], target) {
            (Light::EnvMap(m), LightTarget::Infinite) => {
                let (t, pdf) = m.tile_pdf(wi);
                (first + t, m.bin_weight(usize::from(bin), t), pdf)
            }
            (l, _) => (first, entry.weight(at), l.pdf_li(at.p, wi, target)),
        }
    }
}

impl LightSampler {
    /// Build from the lights; `scene_radius` bounds the scene for the power of lights at
    /// infinity (which only compares them with each other).
    pub fn new(lights: &[Light], scene_radius: f32) -> LightSampler {
        let powers: Vec<f32> = lights.iter().map(|l| l.power(scene_radius)).collect();
        let at_infinity = |l: &Light| l.is_environment() || matches!(l, Light::Directional { .. });
        let mut total = [0.0f64; 2];
        let mut count = [0usize; 2];
        for (l, &p) in lights.iter().zip(&powers) {
            let g = usize::from(at_infinity(l));
            total[g] += f64::from(p);
            count[g] += usize::from(p > 0.0);
        }
        // The share of each group, then power within it.
        let share_infinite = match (count[0], count[1]) {
            (_, 0) => 0.0,
            (0, _) => 1.0,
            (_, n) => n as f64 / (n as f64 + 1.0),
        };
        let share = [1.0 - share_infinite, share_infinite];
        let weights: Vec<f32> = lights
            .iter()
            .zip(&powers)
            .map(|(l, &p)| {
                let g = usize::from(at_infinity(l));
                if total[g] > 0.0 {
                    (share[g] * f64::from(p) / total[g]) as f32
                } else {
                    0.0
                }
            })
            .collect();
        let dist = Distribution1D::new(&weights);
        let per_point = PerPoint::new(lights, &dist);
        let split = per_point.is_some() && count[0] > 0 && count[1] > 0;
        let env_map = lights.iter().any(|l| matches!(l, Light::EnvMap(_)));
        LightSampler {
            only: (lights.len() == 1).then(|| dist.discrete_pdf(0)),
            split,
            sky_map: split && env_map,
            per_point,
            dist,
        }
    }

    /// Pick a light for `at` with `u_light` (with an environment map, with `u.x`, whose
    /// remainder then samples the light) and sample it with `u`: returns the light's
    /// index, the probability of its pick, and its sample (whose pdf is the light's own,
    /// for an environment map's tile the tile's). Keeps the sum of the weights in `at`.
    #[inline]
    pub(crate) fn sample_li(
        &self,
        lights: &[Light],
        at: &mut ShadingPoint,
        u_light: f32,
        u: Vec2,
    ) -> Option<(usize, f32, LightSample)> {
        self.pick(lights, at, None, u_light, u)
    }

    /// [`LightSampler::sample_li`] (`group` `None`) or [`LightSampler::sample_li_in`].
    #[inline]
    fn pick(
        &self,
        lights: &[Light],
        at: &mut ShadingPoint,
        group: Option<usize>,
        u_light: f32,
        u: Vec2,
    ) -> Option<(usize, f32, LightSample)> {
        let Some(pp) = &self.per_point else {
            let (li, pmf) = match self.only {
                Some(pmf) => (0, pmf),
                None => {
                    let (li, pmf, _) = self.dist.sample_discrete(u_light);
                    (li, pmf)
                }
            };
            if pmf == 0.0 {
                return None;
            }
            // An area light sampled here, inlined: through `Light::sample_li`, out of line,
            // its sample was returned through memory and copied again.
            let ls = match &lights[li] {
                Light::Area(a) => a.sample_li_inline(at.p, u)?,
                l => l.sample_li(at.p, u)?,
            };
            return Some((li, pmf, ls));
        };
        let mut w = [0.0f32; MAX_PER_POINT];
        let mut bins = [0u8; MAX_PER_POINT];
        let mut total = pp.weights(lights, at, &mut w, &mut bins);
        at.weight_sum = total;
        at.bins = bins;
        if let Some(g) = group {
            at.group_sum = pp.group_sums(&w);
            total = at.group_sum[g];
            for (x, &h) in w.iter_mut().zip(&pp.group) {
                if h != g {
                    *x = 0.0;
                }
            }
        }
        let fixed = pp.fixed_of(group);
        let lit = total > 0.0 && total.is_finite();
        // With an environment map, the pick takes `u.x` and the light's sample the
        // remainder (`rest`), so that the samples of a pixel that pick the sun keep the
        // stratification of their two-dimensional draws (`u_light` is then unused).
        let u_pick = if pp.reuse { u.x } else { u_light };
        let ((k, weight), rest) = if !lit || u_pick < DEFENSIVE {
            // The fixed shares.
            let u = if lit { u_pick / DEFENSIVE } else { u_pick };
            let (k, p, rest) = fixed.sample_discrete(u.min(1.0 - f32::EPSILON));
            if p == 0.0 {
                return None;
            }
            let (li, tile) = pp.slots[k];
            let weight = match &lights[li] {
                Light::EnvMap(m) => m.bin_weight(usize::from(bins[li]), tile),
                _ => w[li],
            };
            ((k, weight), rest)
        } else {
            // The light where the running sum passes the target (the last lit one,
            // should rounding leave it short), then an environment map's tile.
            let target = (u_pick - DEFENSIVE) / (1.0 - DEFENSIVE) * total;
            let (mut before, mut pick) = (0.0f32, None);
            for (i, &x) in w[..pp.entries.len()].iter().enumerate() {
                if x > 0.0 {
                    pick = Some((i, before));
                    if before + x > target {
                        break;
                    }
                    before += x;
                }
            }
            let (li, before) = pick?;
            let first = pp.entries[li].1;
            let (k, weight, start) = match &lights[li] {
                Light::EnvMap(m) => {
                    let b = usize::from(bins[li]);
                    let t = m.bin_pick(b, target - before);
                    (first + t, m.bin_weight(b, t), before + m.bin_before(b, t))
                }
                _ => (first, w[li], before),
            };
            (
                (k, weight),
                ((target - start) / weight).clamp(0.0, ONE_BELOW),
            )
        };
        let u = if pp.reuse { Vec2::new(rest, u.y) } else { u };
        let pmf = pp.pmf(group, k, weight, total);
        let (li, tile) = pp.slots[k];
        let ls = match &lights[li] {
            Light::EnvMap(m) => m.sample_tile(tile, u)?,
            l => l.sample_li(at.p, u)?,
        };
        Some((li, pmf, ls))
    }

    /// The density with which [`LightSampler::sample_li`] at `from` returns direction
    /// `wi` towards `target` on light `i` (a point of its surface, or infinity): the
    /// probability of the pick times the light's (or tile's) solid-angle density.
    #[inline]
    pub(crate) fn pdf_li(
        &self,
        lights: &[Light],
        from: &ShadingPoint,
        i: usize,
        wi: Vec3,
        target: &LightTarget,
    ) -> f32 {
        let Some(pp) = &self.per_point else {
            return self.pmf(i) * lights[i].pdf_li(from.p, wi, target);
        };
        pp.pdf_li(lights, from, i, wi, target, None)
    }

    /// Probability of picking light `i` with the fixed shares.
    #[inline]
    pub fn pmf(&self, i: usize) -> f32 {
        self.dist.discrete_pdf(i)
    }
}

#[cfg(test)]
mod tests;
