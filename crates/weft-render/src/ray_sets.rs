//! Ray sets of a scene as its render makes them, for measuring packet queries against the
//! single-ray ones (`accel/packet.rs`; the example `weft-scene/examples/ray_sets.rs`).
//! Compiled in only with the feature `ray-sets` (and for tests).
//!
//! The camera rays are the renderer's own: pixel blocks of `block` x `block` in raster
//! order, in each block sample index by index, pixel by pixel in rows, each from the
//! sample's stream with the film point and lens numbers the tile loops draw. From each
//! camera ray's first hit (the single-ray query): a shadow ray to a light sample (the
//! scene's light sampler over all lights, as at a later vertex of a path) and a bounce ray
//! in a cosine-distributed direction about the shading normal on the viewer's side; from
//! each bounce's hit another cosine bounce (the second-bounce rays). Each ray keeps the
//! order of the camera ray it comes from, so neighbouring rays come from neighbouring
//! pixels, as a wavefront would hold them. The queries are the scene's own BVH's (the
//! scenes measured have no instances).

use std::time::Duration;

use glam::{Vec2, Vec3};
use weft_core::{Frame, Ray, sample_cosine_hemisphere};

use crate::accel::{Bvh, Leaving, PacketScratch, PacketWidth};
use crate::film::Reconstruction;
use crate::interaction::RayOrigins;
use crate::light::ShadingPoint;
use crate::renderer::stream_seed;
use crate::rng::SampleStream;
use crate::scene::Scene;
use crate::settings::RenderSettings;

/// One kind of ray of a scene.
pub struct RaySet {
    /// "camera", "shadow", "bounce" or "bounce2".
    pub name: &'static str,
    /// Whether these are occlusion queries (shadow rays).
    pub any: bool,
    rays: Vec<Ray>,
    /// The leaf slot each ray leaves ([`Leaving`]; none for camera rays).
    skip: Vec<u32>,
}

impl RaySet {
    /// The number of rays.
    pub fn len(&self) -> usize {
        self.rays.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.rays.is_empty()
    }
}

/// The four ray sets of `scene` rendered with `settings` (its resolution, samples per
/// pixel, sampler, seed and filter), pixel blocks of `block` pixels a side.
pub fn ray_sets(scene: &Scene, settings: &RenderSettings, block: u32) -> Vec<RaySet> {
    let (w, h) = settings.resolution;
    let seed = stream_seed(settings.seed, settings.seed_offset);
    let splat = settings.filter.reconstruction() == Reconstruction::Splat;
    let set = |name, any| RaySet {
        name,
        any,
        rays: Vec::new(),
        skip: Vec::new(),
    };
    let (mut camera, mut shadow) = (set("camera", false), set("shadow", true));
    let (mut bounce, mut bounce2) = (set("bounce", false), set("bounce2", false));
    let bvh = &scene.bvh;
    let cosine = |n: Vec3, wo: Vec3, u: Vec2| {
        let n = if n.dot(wo) < 0.0 { -n } else { n };
        Frame::from_normal(n).to_world(sample_cosine_hemisphere(u))
    };
    for by in (0..h).step_by(block as usize) {
        for bx in (0..w).step_by(block as usize) {
            for index in 0..settings.spp {
                for y in by..(by + block).min(h) {
                    for x in bx..(bx + block).min(w) {
                        let mut s = SampleStream::for_sample(settings.sampler, x, y, index, seed);
                        let film = if splat {
                            Vec2::new(x as f32, y as f32) + s.next_2d()
                        } else {
                            let d = settings.filter.box_offset(s.next_2d());
                            Vec2::new(x as f32 + 0.5, y as f32 + 0.5) + d
                        };
                        let ray = scene.camera.ray(film, settings.resolution, s.next_2d());
                        camera.rays.push(ray);
                        camera.skip.push(Leaving::NONE.own_slot());
                        let Some(hit) = bvh.intersect(&ray) else {
                            continue;
                        };
                        let it = scene.interaction(&hit);
                        let wo = -ray.d.normalize();
                        let mut origins = RayOrigins::default();
                        let mut at = ShadingPoint::new(it.p, Vec3::ZERO);
                        let picked = scene.light_sampler.sample_li(
                            &scene.lights,
                            &mut at,
                            s.next_1d(),
                            s.next_2d(),
                        );
                        if let Some((_, _, ls)) = picked {
                            let from = Leaving::hit(&hit);
                            let (ray, from) = it.shadow_ray(&mut origins, &ls.target, ls.wi, from);
                            shadow.rays.push(ray);
                            shadow.skip.push(from.own_slot());
                        }
                        let wi = cosine(it.frame.z, wo, s.next_2d());
                        let next = it.spawn_ray_from(&mut origins, wi);
                        bounce.rays.push(next);
                        bounce.skip.push(hit.slot);
                        let Some(hit2) = bvh.intersect_skipping(&next, hit.slot) else {
                            continue;
                        };
                        let it2 = scene.interaction(&hit2);
                        let wi2 = cosine(it2.frame.z, -wi, s.next_2d());
                        bounce2.rays.push(it2.spawn_ray(wi2));
                        bounce2.skip.push(hit2.slot);
                    }
                }
            }
        }
    }
    vec![camera, shadow, bounce, bounce2]
}

/// How a set's queries are run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// One ray at a time (`Bvh::intersect_skipping`, `Bvh::occluded_skipping`).
    Single,
    /// Packets of 16 rays in AVX-512.
    Avx512,
    /// Packets of 8 rays in AVX2.
    Avx2,
    /// Packets of 8 rays in `wide`'s portable `f32x8`.
    Portable,
}

impl Mode {
    /// The mode named `s` (`single`, `avx512`, `avx2`, `portable`).
    pub fn parse(s: &str) -> Option<Mode> {
        Some(match s {
            "single" => Mode::Single,
            "avx512" => Mode::Avx512,
            "avx2" => Mode::Avx2,
            "portable" => Mode::Portable,
            _ => return None,
        })
    }

    fn width(self) -> Option<PacketWidth> {
        match self {
            Mode::Single => None,
            Mode::Avx512 => Some(PacketWidth::Avx512),
            Mode::Avx2 => Some(PacketWidth::Avx2),
            Mode::Portable => Some(PacketWidth::Portable),
        }
    }
}

/// What a run of a set's queries gives: a checksum of the results (hit slots and
/// distances, or the count of blocked rays) and the packets' counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunResult {
    /// FNV-style hash of every result in order.
    pub checksum: u64,
    /// Rays with a hit (or blocked).
    pub hits: u64,
    /// Packet node visits.
    pub visits: u64,
    /// Rays active over those visits.
    pub lanes: u64,
    /// Packets traced.
    pub packets: u64,
}

/// Run `set`'s queries once in `mode`, in batches of `batch` consecutive rays (packets
/// are formed within a batch).
#[inline(never)]
pub fn run(bvh: &Bvh, set: &RaySet, mode: Mode, batch: usize) -> RunResult {
    let mut r = RunResult {
        checksum: 0xcbf2_9ce4_8422_2325,
        ..RunResult::default()
    };
    let mut mix = |v: u64| r.checksum = (r.checksum ^ v).wrapping_mul(0x100_0000_01b3);
    let mut hits = 0u64;
    let mut scratch = PacketScratch::default();
    let mut closest = vec![None; batch.min(set.len())];
    let mut any = vec![false; batch.min(set.len())];
    for (rays, skip) in set
        .rays
        .chunks(batch.max(1))
        .zip(set.skip.chunks(batch.max(1)))
    {
        let n = rays.len();
        match (mode.width(), set.any) {
            (None, false) => {
                for (o, (ray, &s)) in closest.iter_mut().zip(rays.iter().zip(skip)) {
                    *o = bvh.intersect_skipping(ray, s);
                }
            }
            (None, true) => {
                for (o, (ray, &s)) in any.iter_mut().zip(rays.iter().zip(skip)) {
                    *o = bvh.occluded_skipping(ray, s);
                }
            }
            (Some(w), false) => {
                bvh.intersect_packets(w, rays, skip, &mut closest[..n], &mut scratch)
            }
            (Some(w), true) => bvh.occluded_packets(w, rays, skip, &mut any[..n], &mut scratch),
        }
        if set.any {
            for &b in &any[..n] {
                hits += u64::from(b);
                mix(u64::from(b));
            }
        } else {
            for h in &closest[..n] {
                hits += u64::from(h.is_some());
                mix(h.map_or(u64::MAX, |h| {
                    u64::from(h.slot) << 32 | u64::from(h.t.to_bits())
                }));
                if let Some(h) = h {
                    mix(u64::from(h.b[1].to_bits()) << 32 | u64::from(h.b[2].to_bits()));
                }
            }
        }
    }
    r.hits = hits;
    r.visits = scratch.visits;
    r.lanes = scratch.lanes;
    r.packets = scratch.packets;
    r
}

/// How [`run_pairs`] traces a pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairMode {
    /// The two single queries.
    Single,
    /// The paired query (`Bvh::intersect_and_occluded`, AVX2).
    Paired,
    /// The paired query compiled for AVX-512 (`Bvh::intersect_and_occluded_v4`).
    PairedAvx512,
}

/// Trace the bounce rays of `bounce` and the shadow rays of `shadow`, ray `i` of one with
/// ray `i` of the other (as far as the shorter set goes; the sets are aligned where every
/// first hit has a light sample), as `mode` says. A checksum of the results, the same for
/// every mode.
#[inline(never)]
pub fn run_pairs(bvh: &Bvh, bounce: &RaySet, shadow: &RaySet, mode: PairMode) -> u64 {
    let mut sum = 0xcbf2_9ce4_8422_2325u64;
    let mut mix = |v: u64| sum = (sum ^ v).wrapping_mul(0x100_0000_01b3);
    let rays = bounce.rays.iter().zip(&bounce.skip);
    for ((r, &s), (sr, &ss)) in rays.zip(shadow.rays.iter().zip(&shadow.skip)) {
        let (hit, blocked) = match mode {
            PairMode::Single => (bvh.intersect_skipping(r, s), bvh.occluded_skipping(sr, ss)),
            PairMode::Paired => bvh.intersect_and_occluded(r, s, sr, ss),
            PairMode::PairedAvx512 => bvh.intersect_and_occluded_v4(r, s, sr, ss),
        };
        mix(hit.map_or(u64::MAX, |h| {
            u64::from(h.slot) << 32 | u64::from(h.t.to_bits())
        }));
        mix(u64::from(blocked));
    }
    sum
}

/// The CPU time this thread has run (`/proc/thread-self/schedstat`, nanoseconds), or
/// `None` where that file is not there.
pub fn thread_cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench_scenes::cornell_box;

    #[test]
    fn packets_of_the_cornell_box_ray_sets_match_single_rays() {
        // Every kind of ray of a small render of the benchmark's Cornell box, in every
        // packet width this processor has: the same checksum of every hit (slot,
        // distance, barycentrics) as one ray at a time.
        let scene = cornell_box().unwrap();
        let settings = RenderSettings {
            resolution: (24, 24),
            spp: 2,
            ..Default::default()
        };
        let sets = ray_sets(&scene, &settings, 8);
        assert_eq!(sets[0].len(), 24 * 24 * 2);
        let mut modes = vec![Mode::Portable];
        if PacketWidth::best() != PacketWidth::Portable {
            modes.push(Mode::Avx2);
        }
        if PacketWidth::best() == PacketWidth::Avx512 {
            modes.push(Mode::Avx512);
        }
        for set in &sets {
            let want = run(&scene.bvh, set, Mode::Single, 64);
            assert!(
                want.hits > 0 && set.len() > 100,
                "{} {}",
                set.name,
                want.hits
            );
            for &mode in &modes {
                for batch in [64, 1000] {
                    let got = run(&scene.bvh, set, mode, batch);
                    assert_eq!(
                        (got.checksum, got.hits),
                        (want.checksum, want.hits),
                        "{} {mode:?} {batch}",
                        set.name
                    );
                }
            }
        }
    }
}
