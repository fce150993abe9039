//! The scene and rays that the packet and the paired queries are tested on against the
//! single-ray queries (tests only).

use glam::{Affine3A, Vec3};
use weft_core::{Pcg32, Ray};

use super::{Bvh, Leaving, TriHit};
use crate::mesh::Mesh;

/// A room of walls (the inside of a cube), a drape and a small cube in it: flat walls
/// whose two triangles share a box, shared edges, many small triangles; and the drape
/// twice more, the same triangles, so that many rays meet two or three at exactly the same
/// distance (the hit is the one tested first).
pub(super) fn tris() -> Vec<[Vec3; 3]> {
    let room = Mesh::cube(4.0).flip();
    let drape = Mesh::drape(2.0, 0.8, 20);
    let cube = Mesh::cube(0.5).transformed(Affine3A::from_translation(Vec3::new(0.7, 0.3, -0.5)));
    let room = room.merge(&drape).merge(&cube).merge(&drape).merge(&drape);
    room.triangle_corners()
}

/// Two parallel triangles, at z = 1 (primitive 0) and z = 2 (primitive 1): a ray along +z
/// from the origin meets both.
pub(super) fn parallel_pair() -> Bvh {
    let t = |z: f32| {
        [
            Vec3::new(-1.0, -1.0, z),
            Vec3::new(1.0, -1.0, z),
            Vec3::new(0.0, 1.0, z),
        ]
    };
    Bvh::build(&[t(1.0), t(2.0)])
}

/// A direction from the cube [-1, 1]^3, now and then with zero (or negative zero)
/// components, or zero.
pub(super) fn direction(rng: &mut Pcg32, k: usize) -> Vec3 {
    let mut d = Vec3::new(
        2.0 * rng.next_f32() - 1.0,
        2.0 * rng.next_f32() - 1.0,
        2.0 * rng.next_f32() - 1.0,
    );
    match k % 13 {
        3 => d.x = 0.0,
        5 => d.y = -0.0,
        7 => d = Vec3::new(-0.0, -0.0, -1.0),
        9 => d = Vec3::ZERO,
        11 => d = Vec3::new(0.0, 1.0, -0.0),
        _ => {}
    }
    d
}

/// `random` random rays (every fifth with a short range), `fans` coherent fans of 16 x 16
/// rays from points (camera-like), and from the hits of those rays spawned ones, each
/// skipping the slot it leaves (every third a shadow-ray-like segment to another ray's
/// origin), and every fourth ray again with its range ending exactly at its hit (ties at
/// `t_max`); with each ray the slot it skips.
pub(super) fn rays(bvh: &Bvh, seed: u64, random: usize, fans: usize) -> (Vec<Ray>, Vec<u32>) {
    let mut rng = Pcg32::new(seed);
    let (mut rays, mut skip) = (Vec::new(), Vec::new());
    for k in 0..random {
        let o = Vec3::new(
            3.6 * rng.next_f32() - 1.8,
            3.6 * rng.next_f32() - 1.8,
            3.6 * rng.next_f32() - 1.8,
        );
        let mut ray = Ray::new(o, direction(&mut rng, k));
        if k % 5 == 1 {
            ray.t_max = 2.0 * rng.next_f32();
        }
        rays.push(ray);
        skip.push(Leaving::NO_SLOT);
    }
    for f in 0..fans {
        let s = f as f32 / fans as f32;
        let o = Vec3::new(2.0 * s - 1.0, -1.9, s);
        for i in 0..16 {
            for j in 0..16 {
                let d = Vec3::new(0.06 * i as f32 - 0.45, 1.0, 0.06 * j as f32 - 0.45);
                rays.push(Ray::new(o, d));
                skip.push(Leaving::NO_SLOT);
            }
        }
    }
    let n = rays.len();
    for k in 0..n {
        let Some(h) = bvh.intersect(&rays[k]) else {
            continue;
        };
        let p = rays[k].o + rays[k].d * h.t;
        let mut ray = Ray::new(p, direction(&mut rng, k + 1));
        if k % 3 == 0 {
            ray = Ray {
                o: p,
                d: rays[(k + 7) % n].o - p,
                t_max: 1.0 - 1e-4,
            };
        }
        rays.push(ray);
        skip.push(h.slot);
        if k % 4 == 0 {
            rays.push(Ray {
                t_max: h.t,
                ..rays[k]
            });
            skip.push(Leaving::NO_SLOT);
        }
    }
    (rays, skip)
}

/// Every field of a hit, the floats as bits: what "the same result" means.
pub(super) type Key = Option<(u32, u32, [u32; 3], u32, u32)>;

pub(super) fn key(h: Option<TriHit>) -> Key {
    h.map(|h| {
        (
            h.prim,
            h.t.to_bits(),
            h.b.map(f32::to_bits),
            h.instance,
            h.slot,
        )
    })
}
