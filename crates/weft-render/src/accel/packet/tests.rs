use glam::{Affine3A, Vec3};
use weft_core::{Pcg32, Ray};

use super::*;
use crate::accel::Leaving;
use crate::mesh::Mesh;

/// A room of walls (the inside of a cube), a drape and a small cube in it: flat walls
/// whose two triangles share a box, shared edges, many small triangles; and the drape
/// twice more, the same triangles, so that many rays meet two or three at exactly the same
/// distance (the hit is the one tested first).
fn tris() -> Vec<[Vec3; 3]> {
    let room = Mesh::cube(4.0).flip();
    let drape = Mesh::drape(2.0, 0.8, 20);
    let cube = Mesh::cube(0.5).transformed(Affine3A::from_translation(Vec3::new(0.7, 0.3, -0.5)));
    let twin = Mesh::drape(2.0, 0.8, 20);
    let room = room.merge(&drape).merge(&cube).merge(&twin).merge(&drape);
    room.triangle_corners()
}

/// A direction from the sphere, now and then with zero (or negative zero) components.
fn direction(rng: &mut Pcg32, k: usize) -> Vec3 {
    let mut d = Vec3::new(
        2.0 * rng.next_f32() - 1.0,
        2.0 * rng.next_f32() - 1.0,
        2.0 * rng.next_f32() - 1.0,
    );
    match k % 11 {
        3 => d.x = 0.0,
        5 => d.y = -0.0,
        7 => d = Vec3::new(-0.0, -0.0, -1.0),
        9 => d = Vec3::ZERO,
        _ => {}
    }
    d
}

/// Random rays, coherent fans from points (camera-like), and rays spawned from the hits
/// of those, each skipping the slot it leaves; ranges unbounded, short and exactly at a
/// hit's distance.
fn rays(bvh: &Bvh) -> (Vec<Ray>, Vec<u32>) {
    let mut rng = Pcg32::new(13);
    let (mut rays, mut skip) = (Vec::new(), Vec::new());
    for k in 0..3000 {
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
    for f in 0..20 {
        let o = Vec3::new(0.1 * f as f32 - 1.0, -1.9, 0.05 * f as f32);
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
            // A shadow-ray-like segment, with its end at a hit of the first ray.
            ray = Ray {
                o: p,
                d: rays[(k + 7) % n].o - p,
                t_max: 1.0 - 1e-4,
            };
        }
        rays.push(ray);
        skip.push(h.slot);
        if k % 4 == 0 {
            // The range end exactly at the hit: ties at t_max.
            rays.push(Ray {
                t_max: h.t,
                ..rays[k]
            });
            skip.push(Leaving::NO_SLOT);
        }
    }
    (rays, skip)
}

fn widths() -> Vec<PacketWidth> {
    let mut w = vec![PacketWidth::Portable];
    #[cfg(target_arch = "x86_64")]
    {
        if pulp::x86::V3::try_new().is_some() {
            w.push(PacketWidth::Avx2);
        }
        if pulp::x86::V4::try_new().is_some() {
            w.push(PacketWidth::Avx512);
        }
    }
    w
}

type Key = Option<(u32, u32, [u32; 3], u32, u32)>;

fn key(h: Option<TriHit>) -> Key {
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

#[test]
fn packets_find_the_single_ray_hits_bit_for_bit() {
    let bvh = Bvh::build(&tris());
    let (rays, skip) = rays(&bvh);
    let want: Vec<Key> = rays
        .iter()
        .zip(&skip)
        .map(|(r, &s)| key(bvh.intersect_skipping(r, s)))
        .collect();
    let want_any: Vec<bool> = rays
        .iter()
        .zip(&skip)
        .map(|(r, &s)| bvh.occluded_skipping(r, s))
        .collect();
    let hits = want.iter().filter(|k| k.is_some()).count();
    let blocked = want_any.iter().filter(|&&b| b).count();
    assert!(
        hits > rays.len() / 2 && hits < rays.len(),
        "{hits} of {}",
        rays.len()
    );
    assert!(
        blocked > rays.len() / 4 && blocked < rays.len(),
        "{blocked}"
    );
    for width in widths() {
        let mut scratch = PacketScratch::default();
        // Whole sets and batches of odd sizes (partial packets, octants mixed).
        for batch in [rays.len(), 1, 7, 16, 61] {
            let mut got = vec![None; rays.len()];
            let mut got_any = vec![false; rays.len()];
            for ((r, s), (g, a)) in rays
                .chunks(batch)
                .zip(skip.chunks(batch))
                .zip(got.chunks_mut(batch).zip(got_any.chunks_mut(batch)))
            {
                bvh.intersect_packets(width, r, s, g, &mut scratch);
                bvh.occluded_packets(width, r, s, a, &mut scratch);
            }
            for i in 0..rays.len() {
                assert_eq!(
                    key(got[i]),
                    want[i],
                    "{width:?} batch {batch} ray {i}: {:?}",
                    rays[i]
                );
                assert_eq!(got_any[i], want_any[i], "{width:?} batch {batch} ray {i}");
            }
        }
        assert!(scratch.visits > 0 && scratch.lanes >= scratch.visits);
    }
}

#[test]
fn a_ray_skipping_its_hit_finds_the_next_one() {
    // Two parallel triangles at z = 1 and z = 2: a ray along +z skipping the first's slot
    // hits the second, in every packet width (a check that the skip is honoured at all,
    // which the comparison with the single-ray query alone would not catch).
    let t = |z: f32| {
        [
            Vec3::new(-1.0, -1.0, z),
            Vec3::new(1.0, -1.0, z),
            Vec3::new(0.0, 1.0, z),
        ]
    };
    let bvh = Bvh::build(&[t(1.0), t(2.0)]);
    let ray = Ray::new(Vec3::ZERO, Vec3::Z);
    let first = bvh.intersect(&ray).unwrap();
    assert_eq!(first.prim, 0);
    for width in widths() {
        let mut scratch = PacketScratch::default();
        let mut out = [None];
        bvh.intersect_packets(width, &[ray], &[first.slot], &mut out, &mut scratch);
        let h = out[0].unwrap();
        assert_eq!((h.prim, h.t), (1, 2.0), "{width:?}");
        let mut blocked = [true];
        let short = Ray { t_max: 1.5, ..ray };
        bvh.occluded_packets(width, &[short], &[first.slot], &mut blocked, &mut scratch);
        assert!(!blocked[0], "{width:?}");
        bvh.occluded_packets(
            width,
            &[short],
            &[Leaving::NO_SLOT],
            &mut blocked,
            &mut scratch,
        );
        assert!(blocked[0], "{width:?}");
    }
}
