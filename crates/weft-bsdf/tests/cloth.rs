//! The two-sided cloth material (spec sections 1 and 6): the back fabric in the flipped
//! frame, zero across sides, and the thread-frame rotation.

use weft_bsdf::{Cloth, Fabric, Rgb, Vec3};

fn satin_cloth() -> Cloth {
    Cloth {
        front: Fabric::preset("polyester-satin-charmeuse").unwrap(),
        back: Fabric::preset("polyester-satin-charmeuse-back").unwrap(),
        rotation: 0.0,
    }
}

fn flip(w: Vec3) -> Vec3 {
    // The back side's frame (u, -v, -n): components (x, -y, -z).
    Vec3::new(w.x, -w.y, -w.z)
}

#[test]
fn front_side_is_the_front_fabric() {
    let cloth = satin_cloth();
    let (wi, wo) = (
        Vec3::new(0.4, 0.1, 0.9).normalize(),
        Vec3::new(-0.5, 0.2, 0.8).normalize(),
    );
    assert_eq!(cloth.eval(wi, wo), cloth.front.eval(wi, wo));
}

#[test]
fn back_side_is_the_back_fabric_in_the_flipped_frame() {
    let cloth = satin_cloth();
    let (wi, wo) = (
        Vec3::new(0.4, 0.1, -0.9).normalize(),
        Vec3::new(-0.5, 0.3, -0.8).normalize(),
    );
    let got = cloth.eval(wi, wo);
    assert_eq!(got, cloth.back.eval(flip(wi), flip(wo)));
    assert!(got.max_element() > 0.0);
}

#[test]
fn back_frame_stays_right_handed() {
    // Flipping n alone would give a left-handed frame; (u, -v, -n) differs from (u, v, -n)
    // by a mirror of v, which the weft sees only if its offsets are not symmetric (spec
    // section 7). So use a back fabric with a one-sided weft curve.
    let mut p = weft_bsdf::preset("linen-plain").unwrap();
    p.threads[1].offsets = vec![-30.0, 5.0];
    let cloth = Cloth {
        back: Fabric::new(p).unwrap(),
        ..satin_cloth()
    };
    let (wi, wo) = (
        Vec3::new(0.3, 0.5, -0.8).normalize(),
        Vec3::new(-0.2, -0.4, -0.9).normalize(),
    );
    let got = cloth.eval(wi, wo);
    assert_eq!(got, cloth.back.eval(flip(wi), flip(wo)));
    let left_handed = cloth
        .back
        .eval(Vec3::new(wi.x, wi.y, -wi.z), Vec3::new(wo.x, wo.y, -wo.z));
    assert!(
        (got - left_handed).abs().max_element() > 1e-3 * got.max_element(),
        "{got} vs {left_handed}"
    );
}

#[test]
fn opposite_sides_give_zero() {
    let cloth = satin_cloth();
    let up = Vec3::new(0.2, 0.3, 0.9).normalize();
    let down = Vec3::new(-0.1, 0.2, -0.9).normalize();
    assert_eq!(cloth.eval(up, down), Rgb::ZERO);
    assert_eq!(cloth.eval(down, up), Rgb::ZERO);
}

#[test]
fn rotation_turns_the_thread_frame() {
    // Rotating the threads by 90 degrees about n puts the warp along v: evaluating the
    // rotated cloth at (wi, wo) equals evaluating the unrotated one at directions turned
    // by -90 degrees, (x, y) -> (y, -x).
    let mut cloth = satin_cloth();
    cloth.rotation = std::f32::consts::FRAC_PI_2;
    let turn = |w: Vec3| Vec3::new(w.y, -w.x, w.z);
    let plain = satin_cloth();
    for (wi, wo) in [
        (Vec3::new(0.5, 0.1, 0.86), Vec3::new(-0.5, 0.0, 0.86)),
        (Vec3::new(0.1, 0.6, 0.79), Vec3::new(0.0, -0.6, 0.8)),
    ] {
        let (wi, wo) = (wi.normalize(), wo.normalize());
        let a = cloth.eval(wi, wo);
        let b = plain.eval(turn(wi), turn(wo));
        assert!(
            (a - b).abs().max_element() <= 1e-5 * b.max_element(),
            "{a} vs {b}"
        );
        // Satin is strongly anisotropic, so the rotation must matter.
        assert!((a - plain.eval(wi, wo)).abs().max_element() > 1e-3 * a.max_element());
    }
}

#[test]
fn sampler_returns_the_bits_of_sample_and_pdf_and_reset_rebuilds_it() {
    // Cloth::sampler(wo) and ClothSampler::reset are caches of Cloth::sample and
    // Cloth::pdf: the same bits on both sides, for a rotated cloth, after a reset to
    // another cloth, side and wo.
    let satin = Cloth {
        rotation: 0.4,
        ..satin_cloth()
    };
    let velvet = Cloth::new(Fabric::preset("velvet").unwrap());
    let wos = [
        (&satin, Vec3::new(0.3, -0.2, 0.9).normalize()),
        (&satin, Vec3::new(-0.6, 0.1, -0.5).normalize()),
        (&velvet, Vec3::new(0.1, 0.7, 0.4).normalize()),
        (&satin, Vec3::new(0.5, 0.5, 0.2).normalize()),
    ];
    let mut reused = wos[0].0.sampler(wos[0].1);
    for (cloth, wo) in wos {
        reused.reset(cloth, wo);
        let fresh = cloth.sampler(wo);
        for k in 0..64 {
            let (u, v, w) = (
                (k as f32 + 0.5) / 64.0,
                ((k * 37 % 64) as f32 + 0.25) / 64.0,
                ((k * 11 % 64) as f32 + 0.75) / 64.0,
            );
            let want = cloth.sample(wo, u, weft_bsdf::Vec2::new(v, w));
            assert_eq!(fresh.sample(u, weft_bsdf::Vec2::new(v, w)), want);
            assert_eq!(reused.sample(u, weft_bsdf::Vec2::new(v, w)), want);
            let wi = Vec3::new(v - 0.5, w - 0.5, u - 0.5).normalize();
            let pdf = cloth.pdf(wi, wo);
            assert_eq!(fresh.pdf(wi).to_bits(), pdf.to_bits());
            assert_eq!(reused.pdf(wi).to_bits(), pdf.to_bits());
        }
    }
}
