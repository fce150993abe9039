//! Polynomial approximations of the transcendental functions on the hot paths of the
//! evaluation and of sampling.
//!
//! Pure arithmetic (no libm calls, no tables), so the compiler can inline and schedule
//! them freely. Coefficients are Chebyshev fits computed in 30-digit arithmetic; the
//! absolute errors of the approximations themselves are stated per function and are below
//! f32 rounding of the results for the ranges the model uses. Tests compare each against
//! the f64 standard library.

use crate::lanes::{Lane, mad};
use std::f32::consts::{FRAC_PI_2, PI};

/// `2^f` for f in [-1/2, 1/2], 7 terms, lowest first (for [`estrin7`]): a least-squares
/// fit at Chebyshev points, relative error below 2e-8 with these f32 coefficients, 1.7e-7
/// evaluated in f32 in Estrin's form (1.0e-7 in Horner's, as before). (A degree-5 fit,
/// 2.5e-7 evaluated, was measured and not kept: with the rounding of `x log2(e)` it
/// breaks `exp_neg_nearest`'s bound of 1e-6 relative for `x` in [-10, 0].)
const EXP2_CENTRED: [f32; 7] = [
    1.0,
    std::f32::consts::LN_2,
    0.240_226_46,
    0.055_503_29,
    0.009_618_52,
    0.001_339_986,
    0.000_153_375_76,
];

/// `atan(z) / z` in `s = z^2` for z in [0, 1], degree 7, lowest first (for [`estrin8`]):
/// the node kernel's [`atan2_abs`]. A minimax fit of absolute error in `atan` (Lawson's
/// iteration, f64), 3.8e-8 rad with these f32 coefficients, below 1.5e-7 rad evaluated in
/// f32. (Also the sampler's and the density's, as [`atan2_estrin`].)
const ATAN_KERNEL: [f32; 8] = [
    0.999_999_34,
    -0.333_298_62,
    0.199_465_77,
    -0.139_086_75,
    0.096_422_99,
    -0.055_913_582,
    0.021_863_757,
    -0.004_054_772,
];

/// `sin(r) / r` in `s = r^2` for |r| <= pi/4: the Taylor series to `r^13`, Chebyshev
/// economised to degree 7 in `r` (error below 1.3e-9).
const SIN: [f32; 4] = [
    -0.000_194_620_58,
    0.008_331_584,
    -0.166_666_37,
    0.999_999_99,
];

/// `cos(r)` in `s = r^2` for |r| <= pi/4: the Taylor series to `r^14`, economised to
/// degree 8 (error below 5e-11).
const COS: [f32; 5] = [0.000_024_379_88, -0.001_388_661_9, 0.041_666_617, -0.5, 1.0];

/// `sin(x) / x` in `s = x^2` for |x| <= pi/2 (and 0.1% past it), degree 5 in `s`, lowest
/// first (for [`estrin6`]): a minimax fit of absolute error in `sin` (Lawson's iteration,
/// f64), below 2.5e-7 evaluated in f32: [`sin_cos_half_pi`]'s.
const SIN_HALF_PI: [f32; 6] = [
    1.0,
    -0.166_666_67,
    0.008_333_329,
    -0.000_198_407,
    2.751_870_4e-6,
    -2.379_225_7e-8,
];

/// `cos(x)` in `s = x^2` for |x| <= pi/2 (and 0.1% past it), degree 5 in `s`, lowest
/// first (for [`estrin6`]): a minimax fit of absolute error (Lawson's iteration, f64),
/// below 1.5e-7 evaluated in f32.
const COS_HALF_PI: [f32; 6] = [
    1.0,
    -0.5,
    0.041_666_634,
    -0.001_388_835_8,
    2.475_999_8e-5,
    -2.604_856e-7,
];

#[inline(always)]
fn horner<L: Lane, const N: usize>(x: L, c: &[f32; N]) -> L {
    let mut r = L::splat(c[0]);
    for &k in &c[1..] {
        // Not mul_add: without a target FMA unit that is a slow library call.
        r = r * x + L::splat(k);
    }
    r
}

/// The polynomial of coefficients `c` (lowest first) at `x`, in Estrin's scheme: the pairs
/// `c[2k] + c[2k + 1] x` side by side, then combined with `x^2` and `x^4`. Three levels of
/// a multiply and an add deep where Horner's form is six: the node kernel is a chain of
/// dependent operations, and its time is that chain's latency. The multiply-adds fused if
/// `FUSE` (see `lanes::mad`; the node kernel's fused levels), else rounded twice each.
#[inline(always)]
fn estrin7<L: Lane, const FUSE: bool>(x: L, c: &[f32; 7]) -> L {
    let s = L::splat;
    let m = mad::<L, FUSE>;
    let x2 = x * x;
    let (p0, p1, p2) = (
        m(s(c[1]), x, s(c[0])),
        m(s(c[3]), x, s(c[2])),
        m(s(c[5]), x, s(c[4])),
    );
    m(m(s(c[6]), x2, p2), x2 * x2, m(p1, x2, p0))
}

/// [`estrin7`] for six coefficients: three levels deep where Horner's form is five.
#[inline(always)]
fn estrin6<L: Lane>(x: L, c: &[f32; 6]) -> L {
    let s = L::splat;
    let x2 = x * x;
    let (p0, p1, p2) = (
        s(c[0]) + s(c[1]) * x,
        s(c[2]) + s(c[3]) * x,
        s(c[4]) + s(c[5]) * x,
    );
    (p0 + p1 * x2) + p2 * (x2 * x2)
}

/// [`estrin7`] for eight coefficients: three levels deep where Horner's form is seven;
/// its multiply-adds fused if `FUSE` (see `lanes::mad`).
#[inline(always)]
fn estrin8<L: Lane, const FUSE: bool>(x: L, c: &[f32; 8]) -> L {
    let s = L::splat;
    let m = mad::<L, FUSE>;
    let x2 = x * x;
    let (p0, p1, p2, p3) = (
        m(s(c[1]), x, s(c[0])),
        m(s(c[3]), x, s(c[2])),
        m(s(c[5]), x, s(c[4])),
        m(s(c[7]), x, s(c[6])),
    );
    m(m(p3, x2, p2), x2 * x2, m(p1, x2, p0))
}

/// `atan2(|y|, x)` in [0, pi] from `|y|`, for the node kernel: without the sign, with
/// minimum and maximum in place of a swap, and the polynomial [`ATAN_KERNEL`] in Estrin's
/// form (approximation error below 4e-8 rad, 1.5e-7
/// evaluated in f32).
#[inline(always)]
pub fn atan2_abs<L: Lane>(y_abs: L, x: L) -> L {
    atan2_abs_mad::<L, false>(y_abs, x)
}

/// [`atan2_abs`] with the polynomial's multiply-adds fused if `FUSE` (the node kernel's;
/// the same bits as [`atan2_abs`] if not).
#[inline(always)]
pub fn atan2_abs_mad<L: Lane, const FUSE: bool>(y_abs: L, x: L) -> L {
    let ax = x.abs();
    // 0 / TINY = 0 where both are 0.
    let z = y_abs.fast_min(ax) / y_abs.fast_max(ax).fast_max(L::splat(f32::MIN_POSITIVE));
    let r = z * estrin8::<L, FUSE>(z * z, &ATAN_KERNEL);
    let r = L::select(y_abs.gt(ax), L::splat(FRAC_PI_2) - r, r);
    L::select(x.lt(L::splat(0.0)), L::splat(PI) - r, r)
}

/// `atan2(y, x)` in [-pi, pi]: [`atan2_abs`] of `|y|` with the sign of `y`, the
/// polynomial [`ATAN_KERNEL`] in Estrin's form (error below 2e-7 rad evaluated in f32 for
/// `x >= 0`, 4e-7 for `x < 0`, where `pi - r` rounds).
/// The sampler table's `theta_o` and the mixture's density's `theta_i`.
#[inline(always)]
pub fn atan2_estrin<L: Lane>(y: L, x: L) -> L {
    atan2_abs(y.abs(), x).copysign(y)
}

/// `(sin(x), cos(x))` for |x| up to 1e5, approximation error below 2e-9 (plus f32
/// rounding of the results); NaN for NaN. The reduction to |r| <= pi/4 runs in f64, so it
/// is exact enough for any argument in that range.
#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    // 1.5 * 2^52: adding it rounds q to an integer n (for |q| < 2^51), left in the low
    // bits of the sum, without a float-to-int conversion (f64::round is a library call
    // on baseline x86-64).
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let q = f64::from(x) * std::f64::consts::FRAC_2_PI + ROUND;
    let n = q - ROUND;
    let r = (f64::from(x) - n * std::f64::consts::FRAC_PI_2) as f32;
    let quadrant = q.to_bits();
    let s2 = r * r;
    let sin = r * horner(s2, &SIN);
    let cos = horner(s2, &COS);
    // x = n pi/2 + r: rotate by the quadrant n mod 4.
    let (sin, cos) = if quadrant & 1 == 0 {
        (sin, cos)
    } else {
        (cos, -sin)
    };
    if quadrant & 2 == 0 {
        (sin, cos)
    } else {
        (-sin, -cos)
    }
}

/// `(sin(x), cos(x))` for |x| <= pi/2 (and 0.1% past it), without a reduction: the
/// polynomials [`SIN_HALF_PI`] and [`COS_HALF_PI`] in Estrin's form, absolute error below
/// 2.5e-7 (evaluated in f32; the sign of `sin` is that of `x`). For the sampler table's
/// lobe means, which lie in [-pi/2, pi/2] (the reduction in f64 that [`sin_cos`] has went
/// through memory lane by lane on vectors).
#[inline(always)]
pub fn sin_cos_half_pi<L: Lane>(x: L) -> (L, L) {
    let s2 = x * x;
    (x * estrin6(s2, &SIN_HALF_PI), estrin6(s2, &COS_HALF_PI))
}

/// `exp(x)` for x <= 0 (and NaN-free), relative error below 1e-6 for x >= -10 (most of it
/// the rounding of `x log2(e)`); 0 below 2^-126: [`exp2_neg_nearest`] of `x log2(e)` (for the tests: the kernel folds
/// `log2(e)` into its constants).
#[cfg(test)]
#[inline(always)]
pub fn exp_neg_nearest<L: Lane>(x: L) -> L {
    exp2_neg_nearest(x * L::splat(std::f32::consts::LOG2_E))
}

/// `2^t` for t <= 0 (and NaN-free), relative error below 2e-7 evaluated in f32; 0 below
/// 2^-126. The node kernel's exponential, whose callers fold `log2(e)` into their
/// constants: rounding `t` to the nearest integer `n` and reading `2^n` from the bits of
/// the same sum saves a floor correction, and [`EXP2_CENTRED`] is
/// evaluated in Estrin's form.
#[inline(always)]
pub fn exp2_neg_nearest<L: Lane>(t: L) -> L {
    exp2_neg_nearest_mad::<L, false>(t)
}

/// [`exp2_neg_nearest`] with the polynomial's multiply-adds fused if `FUSE` (the node
/// kernel's; the same bits as [`exp2_neg_nearest`] if not).
#[inline(always)]
pub fn exp2_neg_nearest_mad<L: Lane, const FUSE: bool>(t: L) -> L {
    // 1.5 * 2^23 + 127: t + SHIFT rounds t in [-126, 0] to an integer n and leaves n + 127
    // in the low mantissa bits, the exponent field of 2^n once shifted left by 23.
    const SHIFT: f32 = 12_583_039.0;
    let underflow = t.lt(L::splat(-126.0));
    let shifted = t.fast_max(L::splat(-126.0)) + L::splat(SHIFT);
    let n = shifted - L::splat(SHIFT);
    let p = estrin7::<L, FUSE>(t - n, &EXP2_CENTRED);
    L::select(underflow, L::splat(0.0), p * shifted.biased_exp2())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_matches_std_everywhere() {
        let mut worst = 0.0f64;
        for i in 0..=400 {
            for j in 0..=400 {
                let (y, x) = (-2.0 + 0.01 * i as f64, -2.0 + 0.01 * j as f64);
                let err = (f64::from(atan2_estrin(y as f32, x as f32))
                    - (y as f32 as f64).atan2(x as f32 as f64))
                .abs();
                worst = worst.max(err);
            }
        }
        assert!(worst < 5e-7, "worst atan2 error {worst:e}");
        assert_eq!(atan2_estrin(0.0f32, 1.0), 0.0);
        assert!((atan2_estrin(1.0f32, 0.0) - FRAC_PI_2).abs() < 1e-7);
    }

    #[test]
    fn sin_cos_matches_std() {
        // The sampling lobes' angles lie in [-pi, 2 pi]; the wider range checks the reduction.
        let mut worst = [0.0f64; 2];
        for i in -200_000..=200_000 {
            let x = (1e-4 * i as f64) as f32;
            let (s, c) = sin_cos(x);
            let x = f64::from(x);
            let k = usize::from(x.abs() > 7.0);
            worst[k] = worst[k]
                .max((f64::from(s) - x.sin()).abs())
                .max((f64::from(c) - x.cos()).abs());
        }
        for i in 0..=10_000 {
            let x = (-1e5 + 20.0 * i as f64) as f32;
            let (s, c) = sin_cos(x);
            let x = f64::from(x);
            worst[1] = worst[1]
                .max((f64::from(s) - x.sin()).abs())
                .max((f64::from(c) - x.cos()).abs());
        }
        assert!(
            worst[0] < 1e-7 && worst[1] < 1e-7,
            "worst sin_cos errors {worst:?}"
        );
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(FRAC_PI_2);
        assert!((s - 1.0).abs() < 1e-7 && c.abs() < 1e-7);
        assert!(sin_cos(f32::NAN).0.is_nan());
    }

    #[test]
    fn kernel_variants_match_std() {
        let mut worst = 0.0f64;
        for i in 0..=400 {
            for j in 0..=400 {
                let (y, x) = (0.005 * i as f64, -2.0 + 0.01 * j as f64);
                let err = (f64::from(atan2_abs(y as f32, x as f32))
                    - (y as f32 as f64).atan2(x as f32 as f64))
                .abs();
                worst = worst.max(err);
            }
        }
        assert!(worst < 5e-7, "worst atan2_abs error {worst:e}");
        assert_eq!(atan2_abs(0.0f32, 0.0), 0.0);
        let mut worst = [0.0f64; 2];
        for i in 0..=87000 {
            let x = -1e-3 * i as f64;
            let want = x.exp();
            let err = (f64::from(exp_neg_nearest(x as f32)) - want).abs() / want;
            let k = usize::from(x < -10.0);
            worst[k] = worst[k].max(err);
        }
        // Rounding x to f32 costs |x| * 6e-8 relative.
        assert!(
            worst[0] < 1e-6 && worst[1] < 1e-5,
            "worst relative exp errors {worst:?}"
        );
        assert_eq!(exp_neg_nearest(0.0f32), 1.0);
        assert_eq!(exp_neg_nearest(-200.0f32), 0.0);
        assert_eq!(exp_neg_nearest(f32::NEG_INFINITY), 0.0);
    }

    /// The kernel's polynomials of this module in their Estrin forms hold the errors
    /// stated at their coefficients, fused and not, densely over their whole domains
    /// (about a million points each), against the f64 library: a wrong or mistyped
    /// coefficient fails here. (The blend's polynomial is tested in `kernel`.)
    #[test]
    fn kernel_polynomials_hold_their_stated_errors() {
        const STEPS: u32 = 1 << 20;
        // [unfused, fused] x [exp2, atan].
        let mut worst = [[0.0f64; 2]; 2];
        for i in 0..=STEPS {
            let u = f64::from(i) / f64::from(STEPS);
            // 2^f on [-1/2, 1/2], relative.
            let f = (u - 0.5) as f32;
            let want = f64::from(f).exp2();
            let got = [
                estrin7::<f32, false>(f, &EXP2_CENTRED),
                estrin7::<f32, true>(f, &EXP2_CENTRED),
            ];
            for (w, g) in worst.iter_mut().zip(got) {
                w[0] = w[0].max((f64::from(g) - want).abs() / want);
            }
            // atan on [0, 1] from the kernel's polynomial, absolute.
            let z = u as f32;
            let want = f64::from(z).atan();
            let got = [
                z * estrin8::<f32, false>(z * z, &ATAN_KERNEL),
                z * estrin8::<f32, true>(z * z, &ATAN_KERNEL),
            ];
            for (w, g) in worst.iter_mut().zip(got) {
                w[1] = w[1].max((f64::from(g) - want).abs());
            }
        }
        assert!(
            worst.iter().all(|w| w[0] < 2e-7 && w[1] < 2e-7),
            "worst errors [unfused, fused] x [exp2 (relative), atan]: {worst:?}"
        );
        assert_eq!(exp2_neg_nearest(0.0f32), 1.0);
        assert_eq!(exp2_neg_nearest(-126.5f32), 0.0);
        assert_eq!(exp2_neg_nearest(-1.0f32), 0.5);
    }

    /// The sampler's and the density's polynomials hold their stated errors densely over
    /// their domains (about a million points each) against the f64 library.
    #[test]
    fn table_polynomials_hold_their_stated_errors() {
        const STEPS: u32 = 1 << 20;
        let top = 1.001 * std::f64::consts::FRAC_PI_2;
        let mut worst = [0.0f64; 4];
        for i in 0..=STEPS {
            let u = f64::from(i) / f64::from(STEPS);
            let x = ((2.0 * u - 1.0) * top) as f32;
            let (s, c) = sin_cos_half_pi(x);
            let x = f64::from(x);
            worst[0] = worst[0].max((f64::from(s) - x.sin()).abs());
            worst[1] = worst[1].max((f64::from(c) - x.cos()).abs());
            assert!(s.to_bits() >> 31 == (x as f32).to_bits() >> 31 || s == 0.0);
            // atan2 around the whole circle.
            let a = (2.0 * u - 1.0) * std::f64::consts::PI;
            let (y, x) = ((a.sin() * 1.7) as f32, (a.cos() * 1.7) as f32);
            let want = f64::from(y).atan2(f64::from(x));
            // The density's x >= 0, and the rest of the circle (where `pi - r` rounds).
            let k = if x >= 0.0 { 2 } else { 3 };
            worst[k] = worst[k].max((f64::from(atan2_estrin(y, x)) - want).abs());
        }
        assert!(
            worst[0] < 2.5e-7 && worst[1] < 1.5e-7 && worst[2] < 2e-7 && worst[3] < 4e-7,
            "worst errors: sin {:e}, cos {:e}, atan2 {:e} (x >= 0), {:e} (x < 0)",
            worst[0],
            worst[1],
            worst[2],
            worst[3]
        );
        assert_eq!(sin_cos_half_pi(0.0f32), (0.0, 1.0));
        assert_eq!(atan2_estrin(0.0f32, 1.0), 0.0);
        assert_eq!(atan2_estrin(-0.0f32, 1.0).to_bits(), (-0.0f32).to_bits());
        assert!((atan2_estrin(-1.0f32, 0.0) + FRAC_PI_2).abs() < 1e-7);
        assert!((atan2_estrin(0.0f32, -1.0) - PI).abs() < 1e-6);
    }
}
