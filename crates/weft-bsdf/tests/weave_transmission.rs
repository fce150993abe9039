//! The see-through lobe of the woven cloth (weave spec 6.1, 7.4; check 10 (c) and (d) of
//! its section 11): transmission is drawn with probability P_T and weighs tau_R T / P_T
//! exactly; the reflection samples' density is (1 - P_T) times the mixture's; the far
//! field's reflection plus transmission stays below 1.

use weft_bsdf::weave::{Footprint, Region, WeaveMatrix, WeaveParams, WovenCloth, WovenFace};
use weft_bsdf::{Rgb, Vec2, Vec3, directional_albedo};
use weft_core::Pcg32;

const NU: [f64; 2] = [7.0, 5.0];

fn linen(gap: f32) -> weft_bsdf::FabricParams {
    let mut p = weft_bsdf::preset("linen-plain").unwrap();
    p.gap = Rgb::splat(gap);
    p
}

/// A point of linen-plain on plain weave in a gap, and a footprint of mu = 0.75 there.
fn footprints() -> [Footprint; 2] {
    let p = linen(0.2);
    let weave = WeaveParams::new(WeaveMatrix::plain(), NU[0], NU[1]);
    let face = WovenFace::new(&p, &weave, false, None).unwrap();
    // The corner of a cell lies in a gap when neither band covers it.
    let mut gap = None;
    'search: for a in 0..64 {
        for b in 0..64 {
            let (u, v) = (
                (a as f64 + 0.5) / 64.0 / NU[1],
                (b as f64 + 0.5) / 64.0 / NU[0],
            );
            let fp = Footprint::point(u, v);
            if face.region(face.footprint_box(&fp).unwrap().centre) == Region::Gap {
                gap = Some(fp);
                break 'search;
            }
        }
    }
    let gap = gap.expect("linen-plain has gaps");
    // Plain: a repeat is 2 x 2 cells; 0.75 of it is 1.5 cells.
    let wide = Footprint {
        duv: Some([(1.5 / NU[1]) as f32, 0.0, 0.0, (1.5 / NU[0]) as f32]),
        ..Footprint::point(0.31, 0.17)
    };
    [gap, wide]
}

#[test]
fn transmission_is_drawn_with_its_probability_and_weight() {
    let p = linen(0.2);
    let weave = WeaveParams::new(WeaveMatrix::plain(), NU[0], NU[1]);
    let t = Rgb::splat(0.6);
    let cloth = WovenCloth::new(&p, &p, Some(&weave), t, 0.0).unwrap();
    let wo = Vec3::new(0.3, -0.2, 0.8).normalize();
    for fp in footprints() {
        let s = cloth.sampler(&fp, wo);
        let pt = s.transmission_probability();
        assert!(pt > 0.0 && pt < 1.0, "P_T = {pt}");
        let tau = t * cloth.transmittance(&fp, wo);
        let n = 1_000_000u32;
        let mut rng = Pcg32::new(59);
        let mut through = 0u32;
        for _ in 0..n {
            let u = rng.next_f32();
            let d = Vec2::new(rng.next_f32(), rng.next_f32());
            let Some(b) = s.sample(u, d) else { continue };
            if b.specular {
                through += 1;
                assert_eq!(b.wi, -wo);
                assert_eq!(b.weight, tau / pt, "weight");
                assert_eq!(b.pdf, pt);
            } else {
                assert!(b.wi.z > 0.0);
                // The reflection's density is (1 - P_T) times the mixture's.
                let q = s.pdf(b.wi);
                assert!((b.pdf - q).abs() <= 1e-5 * q, "{} {}", b.pdf, q);
            }
        }
        let share = f64::from(through) / f64::from(n);
        let se = (f64::from(pt) * (1.0 - f64::from(pt)) / f64::from(n)).sqrt();
        assert!(
            (share - f64::from(pt)).abs() <= 4.0 * se,
            "transmission share {share}, P_T {pt}, 4 standard errors {}",
            4.0 * se
        );
    }
}

#[test]
fn without_a_transmission_nothing_passes() {
    let p = linen(0.2);
    let weave = WeaveParams::new(WeaveMatrix::plain(), NU[0], NU[1]);
    let cloth = WovenCloth::new(&p, &p, Some(&weave), Rgb::ZERO, 0.0).unwrap();
    let wo = Vec3::new(0.1, 0.2, 0.9).normalize();
    for fp in footprints() {
        let s = cloth.sampler(&fp, wo);
        assert_eq!(s.transmission_probability(), 0.0);
        assert_eq!(cloth.shadow_transmittance(fp.u, fp.v, wo), Rgb::ZERO);
    }
}

/// Check 10 (d): rho_far(wo) + tau_far(wo) <= 1 for linen-plain with a white
/// transmission and a black gap.
#[test]
fn far_reflection_and_transmission_stay_below_one() {
    let p = linen(0.0);
    let cloth = WovenCloth::new(&p, &p, None, Rgb::ONE, 0.0).unwrap();
    let far = weft_bsdf::Fabric::new(p).unwrap();
    let none = Footprint {
        duv: None,
        ..Footprint::point(0.0, 0.0)
    };
    let mut worst = 0.0f32;
    for polar in (0..=85).step_by(5) {
        for azimuth in (0..360).step_by(30) {
            let (t, ph) = ((polar as f32).to_radians(), (azimuth as f32).to_radians());
            let wo = Vec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos());
            let rho = directional_albedo(&far, wo, (24, 48));
            let tau = cloth.transmittance(&none, wo);
            let total = rho.value.max_element() + tau;
            worst = worst.max(total);
            assert!(
                total <= 1.0,
                "polar {polar} azimuth {azimuth}: rho {:?} + tau {tau}",
                rho.value
            );
        }
    }
    eprintln!("largest rho_far + tau_far: {worst}");
}

/// Check 10 (a), the faces: a see-through back shares the front's holes; an explicit back
/// with other coverages is refused with the expected values.
#[test]
fn see_through_faces_share_their_holes() {
    let p = linen(0.1);
    let weave = WeaveParams::new(
        WeaveMatrix::twill(2, 1, weft_bsdf::weave::TwillDirection::Z).unwrap(),
        NU[0],
        NU[1],
    );
    let t = Rgb::splat(0.5);
    let cloth = WovenCloth::new(&p, &p, Some(&weave), t, 0.0).unwrap();
    // The back's coverages are the front widths on 1 - W (c = 2/3 on the front).
    let front = WovenFace::new(&p, &weave, false, None).unwrap();
    let [l1, l2] = front.layout().lambda;
    let c = 2.0 / 3.0;
    let expected = [l1 * (1.0 - c * l2), l2 * (1.0 - (1.0 - c) * l1)];
    let back = cloth.cloth.back.params();
    for j in 0..2 {
        assert!(
            (f64::from(back.threads[j].coverage) - expected[j]).abs() < 1e-6,
            "{j}: {} against {}",
            back.threads[j].coverage,
            expected[j]
        );
    }
    // Same gap share both ways, so tau is one value for the line.
    let gap = |q: &weft_bsdf::FabricParams| 1.0 - q.threads[0].coverage - q.threads[1].coverage;
    assert!((gap(back) - gap(&p)).abs() < 1e-6);
    // An explicit, different back is refused, naming the expected coverages.
    let other = weft_bsdf::preset("silk-shot").unwrap();
    let err = WovenCloth::new(&p, &other, Some(&weave), t, 0.0).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains(&format!("{:.6}", expected[0])), "{msg}");
    // Opaque cloth keeps each face's own widths.
    assert!(WovenCloth::new(&p, &other, Some(&weave), Rgb::ZERO, 0.0).is_ok());
    // Without a weave, the gap shares must agree.
    assert!(WovenCloth::new(&p, &other, None, t, 0.0).is_err());
    assert!(WovenCloth::new(&p, &p, None, t, 0.0).is_ok());
}
