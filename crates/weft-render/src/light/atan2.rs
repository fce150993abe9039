//! `atan2` of `f32` with IEEE-754 `+`, `-`, `*` and `/` of `f64` only (no libm, no fused
//! multiply-add), for the environment map's direction to uv: the same bits on every
//! processor, and cheaper than libm's `atan2f`, which was about 4% of the built-in
//! scene's instructions.
//!
//! The angle is reduced to `atan(a)`, `a = min(|x|, |y|) / max(|x|, |y|)` in [0, 1], then
//! for `a > tan(pi/8)` to `pi/4 + atan(t)`, `t = (a - 1) / (a + 1)` (one division either
//! way: `t = (lo - hi) / (lo + hi)`), so the argument of the polynomial is at most
//! `tan(pi/8)` in magnitude. There `atan(t) = t P(t^2)` with `P` of degree 6 fitted to
//! `atan(sqrt s) / sqrt s` on `[0, tan^2(pi/8)]` (iteratively reweighted least squares
//! towards minimax, `P(0) = 1` fixed; relative error below 2.4e-11, measured in 80-bit
//! arithmetic on 200,001 points), far below the `f32` result's half unit (3e-8). The
//! octant and the signs are then put back exactly as IEEE `atan2` does, also for zeros
//! of either sign, infinities and NaN.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// `tan(pi / 8) = sqrt(2) - 1`.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// `P(s) - 1` over `s`, coefficients of `s^0 ..= s^5`.
const P: [f64; 6] = [
    -0.333_333_325_145_634_8,
    0.199_999_051_835_715_67,
    -0.142_820_419_932_021_33,
    0.110_450_926_370_632_85,
    -0.084_784_015_675_333_61,
    0.047_482_663_561_116_155,
];

/// `atan(t)` for `|t| <= tan(pi/8)` (a little beyond is as good).
#[inline(always)]
fn atan_small(t: f64) -> f64 {
    let s = t * t;
    let mut p = P[5];
    for &c in P[..5].iter().rev() {
        p = p * s + c;
    }
    t + t * (s * p)
}

/// `atan2(y, x)` in `[-pi, pi]`, within one unit in the last place of the exact angle
/// (the tests compare every octant, zeros, infinities and NaN with `f64::atan2`).
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    if y.is_nan() || x.is_nan() {
        return y + x;
    }
    let (ay, ax) = (f64::from(y.abs()), f64::from(x.abs()));
    let swap = ay > ax;
    let (lo, hi) = if swap { (ax, ay) } else { (ay, ax) };
    // atan(lo / hi) in [0, pi/4].
    let r = if hi.is_infinite() {
        if lo.is_infinite() { FRAC_PI_4 } else { 0.0 }
    } else if lo > hi * TAN_PI_8 {
        FRAC_PI_4 + atan_small((lo - hi) / (lo + hi))
    } else if hi > 0.0 {
        atan_small(lo / hi)
    } else {
        0.0
    };
    let r = if swap { FRAC_PI_2 - r } else { r };
    let r = if x.is_sign_negative() { PI - r } else { r };
    (r as f32).copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Units in the last place between two `f32` of the same sign (or zeros).
    fn ulps(a: f32, b: f32) -> u32 {
        let key = |v: f32| {
            let b = v.to_bits() as i64;
            if b & 0x8000_0000 != 0 {
                -(b & 0x7fff_ffff)
            } else {
                b
            }
        };
        (key(a) - key(b)).unsigned_abs() as u32
    }

    /// The reference: `f64::atan2` (libm, within an `f64` unit) rounded once to `f32`.
    fn reference(y: f32, x: f32) -> f32 {
        f64::from(y).atan2(f64::from(x)) as f32
    }

    #[test]
    fn zeros_infinities_and_nan_follow_ieee() {
        let pi = std::f32::consts::PI;
        let (hp, qp) = (std::f32::consts::FRAC_PI_2, std::f32::consts::FRAC_PI_4);
        let q3 = (3.0 * FRAC_PI_4) as f32;
        let inf = f32::INFINITY;
        let cases = [
            (0.0, 0.0, 0.0),
            (-0.0, 0.0, -0.0),
            (0.0, -0.0, pi),
            (-0.0, -0.0, -pi),
            (0.0, -1.0, pi),
            (-0.0, -1.0, -pi),
            (0.0, 1.0, 0.0),
            (-0.0, 1.0, -0.0),
            (1.0, 0.0, hp),
            (1.0, -0.0, hp),
            (-1.0, 0.0, -hp),
            (inf, inf, qp),
            (inf, -inf, q3),
            (-inf, inf, -qp),
            (-inf, -inf, -q3),
            (inf, 1.0, hp),
            (-inf, -1.0, -hp),
            (1.0, inf, 0.0),
            (-1.0, inf, -0.0),
            (1.0, -inf, pi),
            (-1.0, -inf, -pi),
            (1.0, 1.0, qp),
            (-1.0, -1.0, -q3),
        ];
        for (y, x, expect) in cases {
            let a = atan2(y, x);
            assert_eq!(
                a.to_bits(),
                expect.to_bits(),
                "atan2({y}, {x}) = {a}, not {expect}"
            );
            // The same as libm's, to the bit.
            assert_eq!(a.to_bits(), y.atan2(x).to_bits(), "atan2({y}, {x})");
        }
        for (y, x) in [
            (f32::NAN, 1.0),
            (1.0, f32::NAN),
            (f32::NAN, f32::NAN),
            (inf, f32::NAN),
        ] {
            assert!(atan2(y, x).is_nan());
        }
    }

    #[test]
    fn within_one_ulp_over_the_whole_domain() {
        // Random bit patterns over every exponent (subnormals and the largest values
        // too), both signs; then angles around the circle at several radii, and around
        // the reduction's edges (|y| / |x| near tan(pi/8) and near 1).
        let mut s = crate::rng::SampleStream::new(3, 0, 0, 0);
        let mut worst = 0;
        let mut exact = 0usize;
        let mut n = 0usize;
        let mut check = |y: f32, x: f32| {
            if !(y.is_finite() && x.is_finite()) {
                return;
            }
            let (a, r) = (atan2(y, x), reference(y, x));
            let e = ulps(a, r);
            assert!(e <= 1, "atan2({y:e}, {x:e}) = {a:e}, reference {r:e}");
            worst = worst.max(e);
            exact += usize::from(e == 0);
            n += 1;
        };
        for _ in 0..400_000 {
            let u = s.next_2d();
            let bits = |v: f32| (v * 4_294_967_296.0) as u64 as u32;
            check(f32::from_bits(bits(u.x)), f32::from_bits(bits(u.y)));
        }
        for k in 0..200_000 {
            let phi = (k as f64 + 0.5) / 200_000.0 * std::f64::consts::TAU - PI;
            for r in [1.0f64, 3.7e-20, 6.1e25] {
                check((r * phi.sin()) as f32, (r * phi.cos()) as f32);
            }
        }
        for k in -2000..=2000 {
            let d = k as f32 * 1e-7;
            for ratio in [TAN_PI_8 as f32 + d, 1.0 + d] {
                for (sy, sx) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                    check(sy * ratio, sx * 1.0);
                    check(sy * 1.0, sx * ratio);
                }
            }
        }
        // Nearly all are the correctly rounded angle.
        assert!(
            exact as f64 > 0.999 * n as f64,
            "{exact} of {n} exact, worst {worst}"
        );
    }

    #[test]
    fn directions_and_uv_round_trip() {
        use super::super::env::{dir_to_uv, uv_to_dir};
        use glam::{Vec2, Vec3};
        // uv -> direction -> uv over a grid reaching the seam and the poles' rows.
        for i in 0..=200 {
            for j in 0..=100 {
                let uv = Vec2::new(i as f32 / 200.0 * (1.0 - 1e-6), j as f32 / 100.0);
                let back = dir_to_uv(uv_to_dir(uv));
                if j == 0 || j == 100 {
                    // On a pole only v is defined: 0 at the zenith, (just below) 1 at the
                    // nadir.
                    assert!((back.y - uv.y).abs() < 1e-6, "{uv} -> {back}");
                    continue;
                }
                // u wraps: 1 - tiny and 0 are the same azimuth.
                let du = (back.x - uv.x).abs();
                assert!(
                    du.min(1.0 - du) < 2e-6 && (back.y - uv.y).abs() < 2e-6,
                    "{uv} -> {back}"
                );
            }
        }
        // direction -> uv -> direction, and the exact axes.
        let mut s = crate::rng::SampleStream::new(5, 0, 0, 0);
        for _ in 0..100_000 {
            let d = weft_core::sample_uniform_sphere(s.next_2d());
            let back = uv_to_dir(dir_to_uv(d));
            assert!((back - d).length() < 2e-6, "{d} -> {back}");
        }
        for (d, uv) in [
            (Vec3::X, Vec2::new(0.0, 0.5)),
            (Vec3::Y, Vec2::new(0.25, 0.5)),
            (-Vec3::X, Vec2::new(0.5, 0.5)),
            (-Vec3::Y, Vec2::new(0.75, 0.5)),
            (Vec3::Z, Vec2::new(0.0, 0.0)),
        ] {
            assert!((dir_to_uv(d) - uv).abs().max_element() < 1e-7, "{d}");
        }
        // The nadir: v clamped just below 1.
        assert_eq!(dir_to_uv(-Vec3::Z).y, 1.0 - f32::EPSILON);
    }
}
