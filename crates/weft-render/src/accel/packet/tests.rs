use glam::Vec3;
use weft_core::Ray;

use super::super::test_rays::{Key, key, parallel_pair, rays, tris};
use super::*;
use crate::accel::Leaving;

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

#[test]
fn packets_find_the_single_ray_hits_bit_for_bit() {
    let bvh = Bvh::build(&tris());
    let (rays, skip) = rays(&bvh, 13, 3000, 20);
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
    let bvh = parallel_pair();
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
