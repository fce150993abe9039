//! The number types the node kernel is written against: `f32`, one node at a time (the
//! weave's point model), and `wide::f32x8`, eight quadrature nodes at once (the far field).
//!
//! Every operation of [`Lane`] is the same IEEE operation on each lane (add, subtract,
//! multiply, divide, square root; no fused multiply-add, no approximate reciprocals,
//! whose results differ between processors), and `min`, `max` and selection are defined
//! lane for lane exactly as `wide` computes them, so the kernel gives an `f32x8` lane the
//! very bits it gives the same node as an `f32` (a test checks it). The portable x86-64
//! build runs `f32x8` as two SSE2 halves; a build for AVX runs it in one register.

use std::ops::{Add, Div, Mul, Neg, Sub};
use wide::{CmpGt, CmpLt, f32x8, i32x8};

/// A number type of the node kernel: one lane (`f32`) or eight (`f32x8`).
pub(crate) trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison, lane for lane.
    type Mask: Copy;

    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// The square root, correctly rounded.
    fn sqrt(self) -> Self;
    /// `self` if `rhs` is NaN, else the larger (`rhs` when they compare equal).
    fn max(self, rhs: Self) -> Self;
    /// `self` if `rhs` is NaN, else the smaller (`rhs` when they compare equal).
    fn min(self, rhs: Self) -> Self;
    /// `self > rhs ? self : rhs` (SSE's `maxps`): for operands that cannot be NaN.
    fn fast_max(self, rhs: Self) -> Self;
    /// `self < rhs ? self : rhs` (SSE's `minps`): for operands that cannot be NaN.
    fn fast_min(self, rhs: Self) -> Self;
    /// The magnitude (sign bit cleared).
    fn abs(self) -> Self;
    /// `self` with the sign bit of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// `self > rhs`, false for NaN.
    fn gt(self, rhs: Self) -> Self::Mask;
    /// `self < rhs`, false for NaN.
    fn lt(self, rhs: Self) -> Self::Mask;
    /// `t` where `mask` holds, `f` elsewhere.
    fn select(mask: Self::Mask, t: Self, f: Self) -> Self;
    /// `2^n` for lanes holding integers `n` in [-126, 127].
    fn exp2_int(self) -> Self {
        (self + Self::splat(127.0 + POW2_23)).biased_exp2()
    }
    /// `2^(k - 127)` for lanes holding `2^23 + k` or `1.5 * 2^23 + k`, k in [1, 254]
    /// (the integer k in the low mantissa bits): the bits shifted left by 23.
    fn biased_exp2(self) -> Self;
}

/// Added to an integer-valued float in [-126, 127] plus the exponent bias, it leaves
/// `n + 127` in the low mantissa bits (the sum lies in [2^23, 2^24)).
const POW2_23: f32 = 8_388_608.0;

impl Lane for f32 {
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f32) -> f32 {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn max(self, rhs: f32) -> f32 {
        // SSE's maxps (self > rhs ? self : rhs), with wide's NaN rule for rhs.
        if rhs.is_nan() || self > rhs {
            self
        } else {
            rhs
        }
    }
    #[inline(always)]
    fn min(self, rhs: f32) -> f32 {
        if rhs.is_nan() || self < rhs {
            self
        } else {
            rhs
        }
    }
    #[inline(always)]
    fn fast_max(self, rhs: f32) -> f32 {
        if self > rhs { self } else { rhs }
    }
    #[inline(always)]
    fn fast_min(self, rhs: f32) -> f32 {
        if self < rhs { self } else { rhs }
    }
    #[inline(always)]
    fn abs(self) -> f32 {
        f32::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: f32) -> f32 {
        f32::copysign(self, sign)
    }
    #[inline(always)]
    fn gt(self, rhs: f32) -> bool {
        self > rhs
    }
    #[inline(always)]
    fn lt(self, rhs: f32) -> bool {
        self < rhs
    }
    #[inline(always)]
    fn select(mask: bool, t: f32, f: f32) -> f32 {
        if mask { t } else { f }
    }
    #[inline(always)]
    fn biased_exp2(self) -> f32 {
        f32::from_bits(self.to_bits() << 23)
    }
}

impl Lane for f32x8 {
    type Mask = f32x8;

    #[inline(always)]
    fn splat(x: f32) -> f32x8 {
        f32x8::splat(x)
    }
    #[inline(always)]
    fn sqrt(self) -> f32x8 {
        f32x8::sqrt(self)
    }
    #[inline(always)]
    fn max(self, rhs: f32x8) -> f32x8 {
        f32x8::max(self, rhs)
    }
    #[inline(always)]
    fn min(self, rhs: f32x8) -> f32x8 {
        f32x8::min(self, rhs)
    }
    #[inline(always)]
    fn fast_max(self, rhs: f32x8) -> f32x8 {
        f32x8::fast_max(self, rhs)
    }
    #[inline(always)]
    fn fast_min(self, rhs: f32x8) -> f32x8 {
        f32x8::fast_min(self, rhs)
    }
    #[inline(always)]
    fn abs(self) -> f32x8 {
        f32x8::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: f32x8) -> f32x8 {
        f32x8::copysign(self, sign)
    }
    #[inline(always)]
    fn gt(self, rhs: f32x8) -> f32x8 {
        self.cmp_gt(rhs)
    }
    #[inline(always)]
    fn lt(self, rhs: f32x8) -> f32x8 {
        self.cmp_lt(rhs)
    }
    #[inline(always)]
    fn select(mask: f32x8, t: f32x8, f: f32x8) -> f32x8 {
        mask.blend(t, f)
    }
    #[inline(always)]
    fn biased_exp2(self) -> f32x8 {
        let bits: i32x8 = bytemuck::cast(self);
        bytemuck::cast(bits << 23)
    }
}

/// The lanes of `x` summed in lane order, the same on every build.
#[inline(always)]
pub(crate) fn sum_lanes(x: f32x8) -> f32 {
    x.to_array().iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values that exercise the NaN, signed-zero and infinity cases of min and max.
    const AWKWARD: [f32; 8] = [
        f32::NAN,
        0.0,
        -0.0,
        1.5,
        -2.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e-40,
    ];

    #[test]
    fn every_lane_operation_matches_the_scalar_one_bit_for_bit() {
        for &b in &AWKWARD {
            let a = f32x8::from(AWKWARD);
            let bv = f32x8::splat(b);
            let got = [
                Lane::max(a, bv),
                Lane::min(a, bv),
                Lane::fast_max(a, bv),
                Lane::fast_min(a, bv),
                Lane::abs(a),
                Lane::copysign(a, bv),
                <f32x8 as Lane>::select(Lane::gt(a, bv), a, bv),
                <f32x8 as Lane>::select(Lane::lt(a, bv), a, bv),
                Lane::sqrt(a),
            ];
            for (k, &x) in AWKWARD.iter().enumerate() {
                let want = [
                    Lane::max(x, b),
                    Lane::min(x, b),
                    Lane::fast_max(x, b),
                    Lane::fast_min(x, b),
                    Lane::abs(x),
                    Lane::copysign(x, b),
                    <f32 as Lane>::select(Lane::gt(x, b), x, b),
                    <f32 as Lane>::select(Lane::lt(x, b), x, b),
                    Lane::sqrt(x),
                ];
                for (op, (g, w)) in got.iter().zip(want).enumerate() {
                    assert_eq!(
                        g.to_array()[k].to_bits(),
                        w.to_bits(),
                        "operation {op} on ({x}, {b})"
                    );
                }
            }
        }
    }

    #[test]
    fn max_and_min_follow_the_documented_rule() {
        // rhs NaN gives self; self NaN gives rhs.
        assert_eq!(Lane::max(2.0f32, f32::NAN), 2.0);
        assert_eq!(Lane::max(f32::NAN, 2.0f32), 2.0);
        assert_eq!(Lane::min(f32::NAN, -1.0f32), -1.0);
        assert_eq!(Lane::max(-0.0f32, 0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(Lane::max(0.0f32, -0.0).to_bits(), (-0.0f32).to_bits());
    }

    #[test]
    fn powers_of_two_are_exact() {
        for n in -126..=127 {
            let want = 2f64.powi(n) as f32;
            assert_eq!(Lane::exp2_int(n as f32), want, "2^{n}");
            let v = Lane::exp2_int(f32x8::splat(n as f32)).to_array();
            assert!(v.iter().all(|&x| x == want), "2^{n}: {v:?}");
        }
    }
}
