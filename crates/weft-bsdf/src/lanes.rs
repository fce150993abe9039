//! The number types the node kernel is written against: `f32`, one node at a time (the
//! weave's point model and the scalar level), and [`Lanes<W>`], `W` quadrature nodes at
//! once (the far field at the machine's vector width, see `simd`).
//!
//! Every operation of [`Lanes<W>`] is the [`f32`] implementation of [`Lane`] applied to
//! each lane: IEEE add, subtract, multiply, divide, square root and fused multiply-add
//! (no approximate reciprocals, whose results differ between processors), and `min`,
//! `max` and selection exactly as the `f32` ones, so the kernel gives every lane the very
//! bits it gives the same node as an `f32` with the same multiply-adds fused, at any width
//! and on any instruction set (tests check it at every level the machine has). Which
//! multiply-adds are fused is the lane type's [`Lane::FUSED`]: [`Lanes<W>`] (the AVX
//! levels, which have FMA) fuses them, `f32` and `wide::f32x8` do not. The lane loops are
//! plain arrays that the compiler turns into vector instructions of the width the
//! dispatched code was compiled for (`simd`): one 512-bit register per value for
//! `Lanes<16>` under AVX-512, one 256-bit one for `Lanes<8>` under AVX2. The portable
//! level is `wide::f32x8` (SSE2, NEON, simd128 or arrays, by target), whose min and max
//! are made to follow the same rule on every target.

use std::ops::{Add, Div, Mul, Sub};

/// A number type of the node kernel: one lane (`f32`), `WIDTH` ([`Lanes`]) or eight
/// as `wide::f32x8` (the portable level: two registers per value, which measured faster
/// on SSE2 than `Lanes<4>` or `Lanes<8>`). No `Neg`: `wide` computes it as `0 - x`, whose zero has
/// another sign than IEEE negation's ([`Lane::negate`]).
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// The number of lanes.
    const WIDTH: usize;
    /// The result of a comparison, lane for lane.
    type Mask: Copy;
    /// Whether the node kernel fuses its multiply-adds on this type ([`mad`]): on
    /// [`Lanes`], which only the AVX2 and AVX-512 levels run (both have FMA units); not
    /// on `f32` (the weave's point model and the scalar level, where `f32::mul_add` is a
    /// library call on baseline x86-64) nor on `wide::f32x8` (SSE2 has no FMA).
    const FUSED: bool;

    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// The first [`Lane::WIDTH`] values of `values`, one per lane (panics if shorter).
    fn load(values: &[f32]) -> Self;
    /// Writes the lanes to the first [`Lane::WIDTH`] values of `out` (panics if shorter).
    fn store(self, out: &mut [f32]);
    /// Adds lane `k` to `acc[(first + k) % 8]`, for `k` in lane order: the nodes `first`,
    /// `first + 1`, ... summed into eight accumulators in node order, the same sums at
    /// every width (`WIDTH` 1, 4, 8 or 16; `first` a multiple of `WIDTH.min(8)`).
    fn accumulate8(self, acc: &mut [f32; 8], first: usize);
    /// `self * b + c` rounded once (IEEE fused multiply-add), lane for lane: one
    /// instruction where the code runs with FMA enabled, else the library's exact `fmaf`.
    fn mul_add(self, b: Self, c: Self) -> Self;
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
    /// `-self`, the IEEE negation (the sign bit flipped).
    fn negate(self) -> Self;
    /// `self > rhs`, false for NaN.
    fn gt(self, rhs: Self) -> Self::Mask;
    /// `self >= rhs`, false for NaN.
    fn ge(self, rhs: Self) -> Self::Mask;
    /// `self <= rhs`, false for NaN.
    fn le(self, rhs: Self) -> Self::Mask;
    /// `self < rhs`, false for NaN.
    fn lt(self, rhs: Self) -> Self::Mask;
    /// `t` where `mask` holds, `f` elsewhere.
    fn select(mask: Self::Mask, t: Self, f: Self) -> Self;
    /// Whether `mask` holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// `2^(k - 127)` for lanes holding `2^23 + k` or `1.5 * 2^23 + k`, k in [1, 254]
    /// (the integer k in the low mantissa bits): the bits shifted left by 23.
    fn biased_exp2(self) -> Self;
}

/// `a * b + c` for the node kernel: fused ([`Lane::mul_add`], one rounding) if `FUSE`,
/// else a product and a sum, rounded each. (The kernel passes [`Lane::FUSED`] of its lane
/// type, or `true` for the one-lane reference of the fused levels in the tests.)
#[inline(always)]
pub(crate) fn mad<L: Lane, const FUSE: bool>(a: L, b: L, c: L) -> L {
    if FUSE { a.mul_add(b, c) } else { a * b + c }
}

/// `a * b - c`, fused if `FUSE` (see [`mad`]).
#[inline(always)]
pub(crate) fn msub<L: Lane, const FUSE: bool>(a: L, b: L, c: L) -> L {
    if FUSE {
        a.mul_add(b, c.negate())
    } else {
        a * b - c
    }
}

/// `c - a * b`, fused if `FUSE` (see [`mad`]).
#[inline(always)]
pub(crate) fn nmad<L: Lane, const FUSE: bool>(a: L, b: L, c: L) -> L {
    if FUSE {
        a.negate().mul_add(b, c)
    } else {
        c - a * b
    }
}

impl Lane for f32 {
    const WIDTH: usize = 1;
    type Mask = bool;
    const FUSED: bool = false;

    #[inline(always)]
    fn splat(x: f32) -> f32 {
        x
    }
    #[inline(always)]
    fn load(values: &[f32]) -> f32 {
        values[0]
    }
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        out[0] = self;
    }
    #[inline(always)]
    fn accumulate8(self, acc: &mut [f32; 8], first: usize) {
        acc[first % 8] += self;
    }
    #[inline(always)]
    fn mul_add(self, b: f32, c: f32) -> f32 {
        f32::mul_add(self, b, c)
    }
    #[inline(always)]
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn max(self, rhs: f32) -> f32 {
        // SSE's maxps (self > rhs ? self : rhs), with the NaN rule for rhs.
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
    fn negate(self) -> f32 {
        -self
    }
    #[inline(always)]
    fn gt(self, rhs: f32) -> bool {
        self > rhs
    }
    #[inline(always)]
    fn ge(self, rhs: f32) -> bool {
        self >= rhs
    }
    #[inline(always)]
    fn le(self, rhs: f32) -> bool {
        self <= rhs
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
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn biased_exp2(self) -> f32 {
        f32::from_bits(self.to_bits() << 23)
    }
}

/// `W` values of the node kernel, one per quadrature node. (Used by the AVX levels, so
/// outside x86-64 only by the tests.)
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) struct Lanes<const W: usize>(pub [f32; W]);

#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
impl<const W: usize> Lanes<W> {
    #[inline(always)]
    fn map(self, f: impl Fn(f32) -> f32) -> Self {
        Lanes(std::array::from_fn(|k| f(self.0[k])))
    }
    #[inline(always)]
    fn zip(self, rhs: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Lanes(std::array::from_fn(|k| f(self.0[k], rhs.0[k])))
    }
}

macro_rules! lanes_binop {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const W: usize> $trait for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                self.zip(rhs, |a, b| a $op b)
            }
        }
    };
}
lanes_binop!(Add, add, +);
lanes_binop!(Sub, sub, -);
lanes_binop!(Mul, mul, *);
lanes_binop!(Div, div, /);

impl<const W: usize> Lane for Lanes<W> {
    const WIDTH: usize = W;
    /// All bits set where the comparison holds: the form vector compares produce (an
    /// array of `bool` costs conversions on AVX2).
    type Mask = [u32; W];
    const FUSED: bool = true;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        Lanes([x; W])
    }
    #[inline(always)]
    fn load(values: &[f32]) -> Self {
        let values: &[f32; W] = values[..W].try_into().expect("W values");
        Lanes(*values)
    }
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        out[..W].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn accumulate8(self, acc: &mut [f32; 8], first: usize) {
        debug_assert_eq!(first % W.min(8), 0);
        if W % 8 == 0 {
            // Lane k goes to accumulator k % 8: whole vectors.
            for part in self.0.chunks_exact(8) {
                for (a, &x) in acc.iter_mut().zip(part) {
                    *a += x;
                }
            }
        } else {
            for (k, &x) in self.0.iter().enumerate() {
                acc[(first + k) % 8] += x;
            }
        }
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Lanes(std::array::from_fn(|k| {
            f32::mul_add(self.0[k], b.0[k], c.0[k])
        }))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }
    #[inline(always)]
    fn max(self, rhs: Self) -> Self {
        self.zip(rhs, Lane::max)
    }
    #[inline(always)]
    fn min(self, rhs: Self) -> Self {
        self.zip(rhs, Lane::min)
    }
    #[inline(always)]
    fn fast_max(self, rhs: Self) -> Self {
        self.zip(rhs, Lane::fast_max)
    }
    #[inline(always)]
    fn fast_min(self, rhs: Self) -> Self {
        self.zip(rhs, Lane::fast_min)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f32::abs)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        self.zip(sign, f32::copysign)
    }
    #[inline(always)]
    fn negate(self) -> Self {
        self.map(|a| -a)
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> [u32; W] {
        std::array::from_fn(|k| if self.0[k] > rhs.0[k] { u32::MAX } else { 0 })
    }
    #[inline(always)]
    fn ge(self, rhs: Self) -> [u32; W] {
        std::array::from_fn(|k| if self.0[k] >= rhs.0[k] { u32::MAX } else { 0 })
    }
    #[inline(always)]
    fn le(self, rhs: Self) -> [u32; W] {
        std::array::from_fn(|k| if self.0[k] <= rhs.0[k] { u32::MAX } else { 0 })
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> [u32; W] {
        std::array::from_fn(|k| if self.0[k] < rhs.0[k] { u32::MAX } else { 0 })
    }
    #[inline(always)]
    fn select(mask: [u32; W], t: Self, f: Self) -> Self {
        Lanes(std::array::from_fn(|k| {
            if mask[k] != 0 { t.0[k] } else { f.0[k] }
        }))
    }
    #[inline(always)]
    fn all(mask: [u32; W]) -> bool {
        // An AND over the lanes, without a branch per lane.
        mask.iter().fold(u32::MAX, |a, &m| a & m) != 0
    }
    #[inline(always)]
    fn biased_exp2(self) -> Self {
        self.map(|x| f32::from_bits(x.to_bits() << 23))
    }
}

impl Lane for wide::f32x8 {
    const WIDTH: usize = 8;
    type Mask = wide::f32x8;
    const FUSED: bool = false;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        wide::f32x8::splat(x)
    }
    #[inline(always)]
    fn load(values: &[f32]) -> Self {
        let values: [f32; 8] = values[..8].try_into().expect("8 values");
        wide::f32x8::new(values)
    }
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        out[..8].copy_from_slice(&self.to_array());
    }
    #[inline(always)]
    fn accumulate8(self, acc: &mut [f32; 8], first: usize) {
        debug_assert_eq!(first % 8, 0);
        *acc = (wide::f32x8::new(*acc) + self).to_array();
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        // Lane by lane (wide's `mul_add` is unfused without the `fma` target feature).
        let (a, b, c) = (self.to_array(), b.to_array(), c.to_array());
        wide::f32x8::new(std::array::from_fn(|k| f32::mul_add(a[k], b[k], c[k])))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        wide::f32x8::sqrt(self)
    }
    // On x86-64 wide's min and max are SSE's `minps`/`maxps`, the rule of the `f32`
    // ones. Elsewhere they are not (NEON's `fmax`/`fmaxnm` order -0 below +0, wasm's
    // `pmax` and wide's array fallback return `self` for equal operands), so there they
    // are written as the comparison and selection they stand for.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn max(self, rhs: Self) -> Self {
        wide::f32x8::max(self, rhs)
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn min(self, rhs: Self) -> Self {
        wide::f32x8::min(self, rhs)
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn fast_max(self, rhs: Self) -> Self {
        wide::f32x8::fast_max(self, rhs)
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn fast_min(self, rhs: Self) -> Self {
        wide::f32x8::fast_min(self, rhs)
    }
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn max(self, rhs: Self) -> Self {
        portable::max(self, rhs)
    }
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn min(self, rhs: Self) -> Self {
        portable::min(self, rhs)
    }
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn fast_max(self, rhs: Self) -> Self {
        portable::fast_max(self, rhs)
    }
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn fast_min(self, rhs: Self) -> Self {
        portable::fast_min(self, rhs)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        wide::f32x8::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        wide::f32x8::copysign(self, sign)
    }
    #[inline(always)]
    fn negate(self) -> Self {
        // Not wide's `-`, which is `0 - x`.
        self ^ wide::f32x8::splat(-0.0)
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> Self {
        wide::CmpGt::cmp_gt(self, rhs)
    }
    #[inline(always)]
    fn ge(self, rhs: Self) -> Self {
        wide::CmpGe::cmp_ge(self, rhs)
    }
    #[inline(always)]
    fn le(self, rhs: Self) -> Self {
        wide::CmpLe::cmp_le(self, rhs)
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> Self {
        wide::CmpLt::cmp_lt(self, rhs)
    }
    #[inline(always)]
    fn select(mask: Self, t: Self, f: Self) -> Self {
        mask.blend(t, f)
    }
    #[inline(always)]
    fn all(mask: Self) -> bool {
        mask.move_mask() == 0xff
    }
    #[inline(always)]
    fn biased_exp2(self) -> Self {
        let bits: wide::i32x8 = bytemuck::cast(self);
        bytemuck::cast(bits << 23)
    }
}

/// `wide::f32x8`'s min and max outside x86-64, as comparisons and selections: the rules
/// of the `f32` ones on any processor (the tests run them on x86-64 too).
#[cfg(any(test, not(target_arch = "x86_64")))]
mod portable {
    use super::Lane;
    use wide::f32x8;

    #[inline(always)]
    pub(super) fn max(a: f32x8, b: f32x8) -> f32x8 {
        <f32x8 as Lane>::select(b.is_nan() | Lane::gt(a, b), a, b)
    }
    #[inline(always)]
    pub(super) fn min(a: f32x8, b: f32x8) -> f32x8 {
        <f32x8 as Lane>::select(b.is_nan() | Lane::lt(a, b), a, b)
    }
    #[inline(always)]
    pub(super) fn fast_max(a: f32x8, b: f32x8) -> f32x8 {
        <f32x8 as Lane>::select(Lane::gt(a, b), a, b)
    }
    #[inline(always)]
    pub(super) fn fast_min(a: f32x8, b: f32x8) -> f32x8 {
        <f32x8 as Lane>::select(Lane::lt(a, b), a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The comparison-and-selection min and max that `wide::f32x8` uses outside x86-64
    /// give the bits of the `f32` ones (any NaN as one NaN) on every pair of NaN, ±0,
    /// ±inf and ordinary values: the rule NEON's own min and max would break at ±0.
    #[test]
    fn the_portable_min_and_max_give_the_bits_of_the_f32_ones() {
        let values = [
            f32::NAN,
            -f32::NAN,
            0.0,
            -0.0,
            1.0,
            -1.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let bits = |x: f32| if x.is_nan() { u32::MAX } else { x.to_bits() };
        let a = wide::f32x8::new(values);
        type Scalar = fn(f32, f32) -> f32;
        type Wide = fn(wide::f32x8, wide::f32x8) -> wide::f32x8;
        let ops: [(Scalar, Wide); 4] = [
            (Lane::max, portable::max),
            (Lane::min, portable::min),
            (Lane::fast_max, portable::fast_max),
            (Lane::fast_min, portable::fast_min),
        ];
        for (op, (scalar, lanes)) in ops.into_iter().enumerate() {
            for b in values {
                let got = lanes(a, wide::f32x8::splat(b)).to_array();
                for (k, (&x, g)) in values.iter().zip(got).enumerate() {
                    let want = scalar(x, b);
                    assert_eq!(bits(g), bits(want), "op {op}, {x:e} vs {b:e} (lane {k})");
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
        assert_eq!(Lane::fast_max(-0.0f32, 0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(Lane::fast_min(0.0f32, -0.0).to_bits(), (-0.0f32).to_bits());
        assert!(Lane::fast_max(1.0f32, f32::NAN).is_nan());
    }

    #[test]
    fn powers_of_two_are_exact() {
        // 1.5 * 2^23 + 127 + n, as `exp2_neg_nearest` forms it.
        for n in -126..=127 {
            let want = 2f64.powi(n) as f32;
            let x = 12_583_039.0 + n as f32;
            assert_eq!(Lane::biased_exp2(x), want, "2^{n}");
            let v = Lane::biased_exp2(Lanes::<16>::splat(x)).0;
            assert!(v.iter().all(|&x| x == want), "2^{n}: {v:?}");
            let w = Lane::biased_exp2(wide::f32x8::splat(x)).to_array();
            assert!(w.iter().all(|&x| x == want), "2^{n}: {w:?}");
        }
    }

    /// `all` holds where every lane's comparison does, at every width.
    fn all_lanes<L: Lane>() {
        let mut xs = [1.0f32; 16];
        assert!(L::all(L::load(&xs).gt(L::splat(0.0))));
        for k in 0..L::WIDTH {
            xs = [1.0; 16];
            xs[k] = -1.0;
            assert!(!L::all(L::load(&xs).gt(L::splat(0.0))), "lane {k}");
            xs[k] = f32::NAN;
            assert!(!L::all(L::load(&xs).gt(L::splat(0.0))), "lane {k}");
        }
    }

    #[test]
    fn all_is_every_lane() {
        all_lanes::<f32>();
        all_lanes::<wide::f32x8>();
        all_lanes::<Lanes<8>>();
        all_lanes::<Lanes<16>>();
    }

    #[test]
    fn eight_accumulators_take_the_nodes_in_node_order_at_every_width() {
        // 40 nodes whose sums depend on the order of the additions: summed one node at a
        // time into accumulator (node % 8), and in chunks of 1, 4, 8 and 16 lanes (the
        // last chunk padded with zeros), and 32 in chunks of 16 and the rest in one of 8.
        let values: Vec<f32> = (0..48)
            .map(|i| {
                if i < 40 {
                    (1.0 + i as f32) * 1e7f32.powi(i % 3 - 1)
                } else {
                    0.0
                }
            })
            .collect();
        let mut want = [0.0f32; 8];
        for (i, &x) in values[..40].iter().enumerate() {
            want[i % 8] += x;
        }
        fn sums<L: Lane>(values: &[f32]) -> [f32; 8] {
            let mut acc = [0.0f32; 8];
            for c in 0..40usize.div_ceil(L::WIDTH) {
                L::load(&values[c * L::WIDTH..]).accumulate8(&mut acc, c * L::WIDTH);
            }
            acc
        }
        let bits = |a: [f32; 8]| a.map(f32::to_bits);
        assert_eq!(bits(sums::<f32>(&values)), bits(want));
        assert_eq!(bits(sums::<Lanes<4>>(&values)), bits(want));
        assert_eq!(bits(sums::<Lanes<8>>(&values)), bits(want));
        assert_eq!(bits(sums::<Lanes<16>>(&values)), bits(want));
        let mut acc = [0.0f32; 8];
        for first in [0, 16] {
            Lanes::<16>::load(&values[first..]).accumulate8(&mut acc, first);
        }
        Lanes::<8>::load(&values[32..]).accumulate8(&mut acc, 32);
        assert_eq!(bits(acc), bits(want));
    }
}
