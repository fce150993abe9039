//! Property tests: F is finite and >= 0 for every pair of unit directions (spec section 7),
//! including directions along a thread tangent t, along the binormal b, along n and in the
//! surface plane, for every preset and both Fresnel modes and quadratures.

use proptest::prelude::*;
use weft_bsdf::{Fabric, FresnelMode, PRESET_KEYS, Quadrature, Vec3};

fn fabrics() -> Vec<Fabric> {
    let mut out = Vec::new();
    for key in PRESET_KEYS {
        let p = weft_bsdf::preset(key).unwrap();
        out.push(Fabric::new(p.clone()).unwrap());
        let mut q = p;
        q.fresnel = FresnelMode::Schlick;
        q.quadrature = Quadrature::ControlPoints;
        out.push(Fabric::new(q).unwrap());
    }
    out
}

/// The degenerate directions of a fabric: +-t of every node that lies in the closed
/// upper hemisphere, +-u and +-v (the binormals, in the surface plane), n, and in-plane
/// diagonals.
fn degenerate(fabric: &Fabric) -> Vec<Vec3> {
    let mut dirs = vec![
        Vec3::Z,
        Vec3::X,
        -Vec3::X,
        Vec3::Y,
        -Vec3::Y,
        Vec3::new(1.0, 1.0, 0.0).normalize(),
    ];
    for j in 0..2 {
        for node in fabric.nodes(j) {
            let (c, s) = (node.cos_a, node.sin_a);
            let t = if j == 0 {
                Vec3::new(c, 0.0, s)
            } else {
                Vec3::new(0.0, c, s)
            };
            for w in [t, -t] {
                if w.z >= 0.0 {
                    dirs.push(w);
                }
            }
        }
    }
    dirs
}

fn unit(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

fn assert_valid(fabric: &Fabric, wi: Vec3, wo: Vec3) {
    let f = fabric.eval(wi, wo);
    assert!(
        f.is_finite() && f.min_element() >= 0.0,
        "F({wi}, {wo}) = {f}"
    );
    let g = fabric.eval_conventional(wi, wo);
    assert!(
        g.is_finite() && g.min_element() >= 0.0,
        "f({wi}, {wo}) = {g}"
    );
}

#[test]
fn degenerate_pairs_are_finite_and_non_negative() {
    for fabric in fabrics() {
        let dirs = degenerate(&fabric);
        for &wi in &dirs {
            for &wo in &dirs {
                assert_valid(&fabric, wi, wo);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Random pairs over the closed upper hemisphere, with a share of exactly in-plane ones.
    #[test]
    fn random_pairs_are_finite_and_non_negative(
        ti in 0.0f32..=std::f32::consts::FRAC_PI_2, pi in 0.0f32..std::f32::consts::TAU,
        to in 0.0f32..=std::f32::consts::FRAC_PI_2, po in 0.0f32..std::f32::consts::TAU,
        in_plane in 0u8..4,
    ) {
        let mut wi = unit(ti, pi);
        let mut wo = unit(to, po);
        if in_plane & 1 == 1 { wi = Vec3::new(wi.x, wi.y, 0.0).normalize_or(Vec3::X); }
        if in_plane & 2 == 2 { wo = Vec3::new(wo.x, wo.y, 0.0).normalize_or(Vec3::Y); }
        for fabric in FABRICS.iter() {
            assert_valid(fabric, wi, wo);
        }
    }

    /// Random directions paired with each degenerate direction, both ways round.
    #[test]
    fn degenerate_against_random_is_finite(t in 0.0f32..=std::f32::consts::FRAC_PI_2, p in 0.0f32..std::f32::consts::TAU) {
        let w = unit(t, p);
        for fabric in FABRICS.iter() {
            for d in degenerate(fabric) {
                assert_valid(fabric, w, d);
                assert_valid(fabric, d, w);
            }
        }
    }

    /// A direction below the surface always gives exactly 0.
    #[test]
    fn below_the_surface_is_zero(t in 0.0f32..std::f32::consts::FRAC_PI_2, p in 0.0f32..std::f32::consts::TAU, z in 1e-6f32..1.0) {
        let above = unit(t, p);
        let below = Vec3::new(above.x, above.y, -z).normalize();
        for fabric in FABRICS.iter() {
            prop_assert_eq!(fabric.eval(below, above), Vec3::ZERO);
            prop_assert_eq!(fabric.eval(above, below), Vec3::ZERO);
        }
    }
}

static FABRICS: std::sync::LazyLock<Vec<Fabric>> = std::sync::LazyLock::new(fabrics);
