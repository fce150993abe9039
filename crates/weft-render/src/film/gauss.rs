//! The Gaussian filter's weights, with IEEE-754 `+`, `-`, `*` and `/` of `f64` only: no
//! libm and no fused multiply-add, so a weight has the same bits on every processor and
//! through either set of lanes (the tiles of one image rendered on different machines
//! agree at their seams; glibc's `expf` does not: it has a variant for processors with
//! FMA and one without).
//!
//! One axis of the truncated Gaussian at offset `d` from a pixel centre is
//! `max(g(d) - g(r), 0)` for `|d| < r` and 0 beyond, `g(d) = exp(-d² / 2σ²)`, rounded
//! to `f32` once at the end. `d` is exact (the difference of a sample's `f32` position
//! and a centre `k + 1/2`), `d²` and `2σ²` are exact in `f64`, so the argument has one
//! rounding; [`exp_neg`] is within a few units in the last place of `f64`, far below the
//! `f32` weight's half unit.

/// A shifter that rounds `x` to an integer: `(x + S) - S` for `|x| < 2^51`, and the low
/// bits of `x + S` are that integer (two's complement).
const SHIFTER: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
/// `ln 2` in two parts (fdlibm's): the high one with 32 significant bits, so `k ln2_hi`
/// is exact for `|k| < 2^21`, and the rest.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// `1 / n!` for `n = 0..=12`, each `1` over an exactly representable `n!`.
const INV_FACTORIAL: [f64; 13] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
];
/// Below this `exp` is under 2^-1021, far below the least `f32`: the argument is raised to
/// it, so that `2^k` stays a normal number.
const LOWEST: f64 = -708.0;

/// `exp(x)` for `x <= 0`, from `x = k ln 2 + r`, `|r| <= ln 2 / 2`: `2^k` times the
/// Taylor polynomial of degree 12 of `exp(r)` (its remainder below `0.35^13 / 13!`, under
/// 2^-52). Arguments below -708 give `exp(-708)`.
#[inline(always)]
pub(crate) fn exp_neg(x: f64) -> f64 {
    let x = x.max(LOWEST);
    let t = x * std::f64::consts::LOG2_E + SHIFTER;
    let k = t - SHIFTER;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = INV_FACTORIAL[12];
    for &c in INV_FACTORIAL[..12].iter().rev() {
        p = p * r + c;
    }
    // 2^k: k + 1023 in the exponent field (the shifter's low 12 bits are 0).
    p * f64::from_bits(t.to_bits().wrapping_add(1023) << 52)
}

/// One axis of a truncated Gaussian: its radius, `-2σ²` and `g(r)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Gaussian1d {
    radius: f64,
    neg_two_s2: f64,
    floor: f64,
}

impl Gaussian1d {
    /// The Gaussian of standard deviation `sigma` truncated at `radius`.
    pub(crate) fn new(radius: f32, sigma: f32) -> Gaussian1d {
        let (radius, sigma) = (radius as f64, sigma as f64);
        let neg_two_s2 = -(2.0 * sigma * sigma);
        Gaussian1d {
            radius,
            neg_two_s2,
            floor: exp_neg(radius * radius / neg_two_s2),
        }
    }

    /// The weight at offset `d`.
    #[inline(always)]
    pub(crate) fn weight(&self, d: f64) -> f32 {
        if d.abs() < self.radius {
            (exp_neg(d * d / self.neg_two_s2) - self.floor).max(0.0) as f32
        } else {
            0.0
        }
    }
}

/// [`Gaussian1d::weight`] four offsets at a time: lane by lane the same operations, so
/// the same bits.
pub(crate) trait GaussLanes: Copy {
    fn weights(self, g: &Gaussian1d, d: [f64; 4]) -> [f32; 4];

    /// [`GaussLanes::weights`] of two sets of four offsets (`a` and `b`): in one call,
    /// the constants of the polynomial are loaded once for eight lanes (a fifth of the
    /// instructions of the weights pass were their loads).
    #[inline(always)]
    fn weights_pair(self, g: &Gaussian1d, a: [f64; 4], b: [f64; 4]) -> ([f32; 4], [f32; 4]) {
        (self.weights(g, a), self.weights(g, b))
    }
}

/// [`GaussLanes`] one lane after the other.
#[derive(Clone, Copy)]
pub(crate) struct Scalar;

impl GaussLanes for Scalar {
    #[inline(always)]
    fn weights(self, g: &Gaussian1d, d: [f64; 4]) -> [f32; 4] {
        d.map(|d| g.weight(d))
    }
}

#[cfg(target_arch = "x86_64")]
impl GaussLanes for pulp::x86::V3 {
    #[inline(always)]
    fn weights(self, g: &Gaussian1d, d: [f64; 4]) -> [f32; 4] {
        v3_weights(self, g, [d])[0]
    }

    #[inline(always)]
    fn weights_pair(self, g: &Gaussian1d, a: [f64; 4], b: [f64; 4]) -> ([f32; 4], [f32; 4]) {
        let [a, b] = v3_weights(self, g, [a, b]);
        (a, b)
    }
}

/// [`Gaussian1d::weight`] on `N` sets of four lanes, each constant loaded once for all
/// of them (each lane the same operations as the scalar weight).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn v3_weights<const N: usize>(
    simd: pulp::x86::V3,
    g: &Gaussian1d,
    d: [[f64; 4]; N],
) -> [[f32; 4]; N] {
    let s = |v| simd.splat_f64x4(v);
    let d: [pulp::f64x4; N] = d.map(pulp::cast);
    let (lowest, log2e, shifter) = (s(LOWEST), s(std::f64::consts::LOG2_E), s(SHIFTER));
    let (hi, lo) = (s(LN2_HI), s(LN2_LO));
    let (mut t, mut r) = ([s(0.0); N], [s(0.0); N]);
    for i in 0..N {
        let x = simd.div_f64x4(simd.mul_f64x4(d[i], d[i]), s(g.neg_two_s2));
        // exp_neg, lane by lane.
        let x = simd.max_f64x4(x, lowest);
        t[i] = simd.add_f64x4(simd.mul_f64x4(x, log2e), shifter);
        let k = simd.sub_f64x4(t[i], shifter);
        r[i] = simd.sub_f64x4(
            simd.sub_f64x4(x, simd.mul_f64x4(k, hi)),
            simd.mul_f64x4(k, lo),
        );
    }
    let mut p = [s(INV_FACTORIAL[12]); N];
    for &c in INV_FACTORIAL[..12].iter().rev() {
        let c = s(c);
        for i in 0..N {
            p[i] = simd.add_f64x4(simd.mul_f64x4(p[i], r[i]), c);
        }
    }
    let (bias, floor, zero, radius) = (simd.splat_u64x4(1023), s(g.floor), s(0.0), s(g.radius));
    let mut out = [[0.0f32; 4]; N];
    for i in 0..N {
        let bits: pulp::u64x4 = pulp::cast(t[i]);
        let two_k = simd.shl_const_u64x4::<52>(simd.wrapping_add_u64x4(bits, bias));
        let e = simd.mul_f64x4(p[i], pulp::cast(two_k));
        let w = simd.max_f64x4(simd.sub_f64x4(e, floor), zero);
        let inside = simd.cmp_lt_f64x4(simd.abs_f64x4(d[i]), radius);
        out[i] = pulp::cast(simd.convert_f64x4_to_f32x4(simd.select_f64x4(inside, w, zero)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Offsets over `[-r - 1, r + 1]`: a fine grid, the radius and its neighbours.
    fn offsets(r: f64) -> Vec<f64> {
        let mut d: Vec<f64> = (0..=20_000)
            .map(|i| ((i as f64 / 10_000.0 - 1.0) * (r + 1.0)) as f32 as f64)
            .collect();
        let rf = r as f32;
        for v in [
            rf,
            f32::from_bits(rf.to_bits() - 1),
            f32::from_bits(rf.to_bits() + 1),
        ] {
            d.extend([v as f64, -(v as f64)]);
        }
        d
    }

    #[test]
    fn exp_is_within_four_units_in_the_last_place() {
        // Against libm's exp (within one unit): the polynomial's remainder is under one
        // unit, its 12 steps of Horner's rule and the reduction add at most about two.
        let ulp = f64::EPSILON;
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -708.0 * (i as f64 / 200_000.0).powi(2);
            let (e, exact) = (exp_neg(x), x.exp());
            worst = worst.max((e - exact).abs() / exact);
        }
        assert!(worst <= 4.0 * ulp, "{worst:e}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-0.0), 1.0);
        // Below -708: exp(-708), under the least f32.
        assert_eq!(exp_neg(-1e6), exp_neg(LOWEST));
        assert_eq!(exp_neg(LOWEST) as f32, 0.0);
    }

    #[test]
    fn weights_are_the_exact_ones_rounded_to_f32() {
        // The exact weight w = max(g(d) - g(r), 0) from libm's exp in f64. The computed
        // one differs by the f32 rounding (half a unit: 2^-24 w) plus the f64 errors of
        // g(d) and g(r) before the subtraction (within 4 units each, and 1 for libm's,
        // and one rounding of the argument, whose effect |x| 2^-53 g is below 708 2^-53 g:
        // 2^-41 g at most), as an absolute error against g(d) + g(r).
        for (r, sigma) in [
            (2.0f32, 0.5f32),
            (1.5, 0.5),
            (0.4, 0.3),
            (3.0, 1.0),
            (0.2, 0.05),
            (6.0, 0.5),
        ] {
            let g = Gaussian1d::new(r, sigma);
            // The filter's parameters are f32: the exact weights of those.
            let (r, sigma) = (r as f64, sigma as f64);
            let gauss = |d: f64| (-(d * d) / (2.0 * sigma * sigma)).exp();
            for d in offsets(r) {
                let w = g.weight(d) as f64;
                if d.abs() >= r {
                    assert_eq!(w, 0.0, "r {r}, d {d}");
                    continue;
                }
                let exact = (gauss(d) - gauss(r)).max(0.0);
                // And 2^-149 for an f32 below the normal range, whose spacing is absolute.
                let bound = 2f64.powi(-24) * exact
                    + 2f64.powi(-40) * (gauss(d) + gauss(r))
                    + 2f64.powi(-149);
                assert!(
                    (w - exact).abs() <= bound,
                    "r {r} sigma {sigma} d {d}: {w} against {exact}"
                );
            }
        }
    }

    #[test]
    fn the_weights_are_as_exact_as_those_of_f32_expf() {
        // The weights before: f32 libm expf of -(d²)/(2σ²) in f32, minus its value at
        // the radius, in f32. Their largest error against the exact weights is at least
        // the new ones', over the offsets of the default filter and the bench's.
        for (r, sigma) in [(1.5f32, 0.5f32), (2.0, 0.5)] {
            let g = Gaussian1d::new(r, sigma);
            let old = |d: f32| {
                let e = |x: f32| (-(x * x) / (2.0 * sigma * sigma)).exp();
                (e(d) - e(r)).max(0.0)
            };
            let exact = |d: f64| {
                let s2 = 2.0 * (sigma as f64).powi(2);
                ((-(d * d) / s2).exp() - (-(r as f64).powi(2) / s2).exp()).max(0.0)
            };
            let (mut worst_new, mut worst_old) = (0.0f64, 0.0f64);
            for d in offsets(r as f64).into_iter().filter(|d| d.abs() < r as f64) {
                worst_new = worst_new.max((g.weight(d) as f64 - exact(d)).abs());
                worst_old = worst_old.max((old(d as f32) as f64 - exact(d)).abs());
            }
            assert!(
                worst_new <= worst_old,
                "{worst_new:e} against {worst_old:e}"
            );
            // Half a unit of f32 below 1, and the f64 errors.
            assert!(
                worst_new <= 2f64.powi(-25) + 2f64.powi(-40),
                "{worst_new:e}"
            );
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn both_sets_of_lanes_give_the_same_bits() {
        let Some(simd) = pulp::x86::V3::try_new() else {
            return;
        };
        for (r, sigma) in [(2.0f32, 0.5f32), (1.5, 0.5), (0.2, 0.05), (3.0, 1.7)] {
            let g = Gaussian1d::new(r, sigma);
            for d in offsets(r as f64).chunks_exact(4) {
                let d = [d[0], d[1], d[2], d[3]];
                let avx = simd.vectorize(|| simd.weights(&g, d));
                let scalar = Scalar.weights(&g, d);
                assert_eq!(avx.map(f32::to_bits), scalar.map(f32::to_bits), "{d:?}");
                // A pair's halves are the weights of each (here the offsets and their
                // negatives, reversed).
                let e = [-d[3], -d[2], -d[1], -d[0]];
                let (a, b) = simd.vectorize(|| simd.weights_pair(&g, d, e));
                assert_eq!(a.map(f32::to_bits), scalar.map(f32::to_bits), "{d:?}");
                let other = Scalar.weights(&g, e);
                assert_eq!(b.map(f32::to_bits), other.map(f32::to_bits), "{e:?}");
            }
        }
    }
}
