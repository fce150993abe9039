//! The three exact symmetries of spec section 7, on random directions for every preset.
//! The model is not reciprocal, so F(wi, wo) = F(wo, wi) is deliberately not tested.

use weft_bsdf::{Fabric, FabricParams, PRESET_KEYS, Rgb, Vec3};
use weft_stats::Pcg32;

fn random_upper(rng: &mut Pcg32) -> Vec3 {
    // Uniform on the upper hemisphere.
    let z = rng.next_f32();
    let phi = std::f32::consts::TAU * rng.next_f32();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

fn negate_offsets(mut p: FabricParams, sets: &[usize]) -> FabricParams {
    for &j in sets {
        for a in &mut p.threads[j].offsets {
            *a = -*a;
        }
    }
    p
}

fn close(a: Rgb, b: Rgb) -> bool {
    (a - b).abs().max_element() <= 1e-5 * a.abs().max(b.abs()).max_element() + 1e-12
}

/// Checks `F(map(wi), map(wo))` of the preset against F of the preset with the offsets of
/// `sets` negated, on random pairs; also that the mirror is not trivially the identity.
fn check(map: impl Fn(Vec3) -> Vec3, sets: &[usize], what: &str) {
    let mut rng = Pcg32::with_stream(0x5eed, 7);
    for key in PRESET_KEYS {
        let p = weft_bsdf::preset(key).unwrap();
        let original = Fabric::new(p.clone()).unwrap();
        let negated = Fabric::new(negate_offsets(p, sets)).unwrap();
        let mut differs = 0;
        for _ in 0..2000 {
            let (wi, wo) = (random_upper(&mut rng), random_upper(&mut rng));
            let mirrored = original.eval(map(wi), map(wo));
            let want = negated.eval(wi, wo);
            assert!(
                close(mirrored, want),
                "{key}, {what}: wi {wi}, wo {wo}: mirrored {mirrored} vs negated offsets {want}"
            );
            if !close(original.eval(wi, wo), want) {
                differs += 1;
            }
        }
        // Fabrics whose offsets are symmetric (linen: -25, 25) are invariant; the others
        // must actually change, or the test would prove nothing for them.
        let symmetric = sets.iter().all(|&j| {
            let mut a = weft_bsdf::preset(key).unwrap().threads[j].offsets.clone();
            let mut b: Vec<f32> = a.iter().map(|x| -x).collect();
            a.sort_by(f32::total_cmp);
            b.sort_by(f32::total_cmp);
            a == b
        });
        if !symmetric {
            assert!(
                differs > 100,
                "{key}, {what}: negating the offsets changed only {differs} of 2000 values"
            );
        }
    }
}

/// Mirroring across the (u, n) plane (v -> -v) equals negating the weft's offsets.
#[test]
fn mirror_across_u_n_plane_negates_weft_offsets() {
    check(|w| Vec3::new(w.x, -w.y, w.z), &[1], "mirror v");
}

/// Mirroring across the (v, n) plane (u -> -u) equals negating the warp's offsets.
#[test]
fn mirror_across_v_n_plane_negates_warp_offsets() {
    check(|w| Vec3::new(-w.x, w.y, w.z), &[0], "mirror u");
}

/// Rotating both directions by 180 degrees about n equals negating both sets' offsets.
#[test]
fn half_turn_about_n_negates_both_offsets() {
    check(|w| Vec3::new(-w.x, -w.y, w.z), &[0, 1], "rotate 180");
}

/// Swapping u and v hands each thread set the other's view, (d, e, n) of spec section 2;
/// linen-plain's two sets are identical, so it must be invariant under the swap.
#[test]
fn swapping_u_and_v_exchanges_identical_sets() {
    let linen = Fabric::preset("linen-plain").unwrap();
    let swap = |w: Vec3| Vec3::new(w.y, w.x, w.z);
    let mut rng = Pcg32::with_stream(11, 3);
    for _ in 0..2000 {
        let (wi, wo) = (random_upper(&mut rng), random_upper(&mut rng));
        let (a, b) = (linen.eval(swap(wi), swap(wo)), linen.eval(wi, wo));
        assert!(close(a, b), "wi {wi} wo {wo}: {a} vs {b}");
    }
}
