//! The instruction set the cloth kernel runs on, chosen when the program runs: one
//! portable binary evaluates 16 quadrature nodes per register on AVX-512, 8 on AVX2, 4
//! on SSE2 (every x86-64) and one at a time elsewhere. Measured with `eval_throughput`,
//! AVX2 and SSE2 run fastest with two registers per value (16 nodes per step on AVX2, the
//! last step of 8 when the nodes left fit; 8 per step on SSE2, as `wide::f32x8`); one
//! 512-bit register per value, without a narrower last step, is fastest on AVX-512.
//!
//! `pulp` detects the features and compiles the code it is handed with them enabled
//! (safe Rust: its tokens prove the features are there); the kernel itself is written
//! once against [`Lane`], and a [`Dispatch`] picks the lane type of its width. A fabric
//! detects the level once, when it is built, and each evaluation dispatches once for
//! all its nodes. Every level gives the same bits (see `lanes`), so images do not depend
//! on the machine that renders them.

use crate::lanes::{Lane, Lanes};

/// An instruction set of the cloth kernel, from the widest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimdLevel {
    /// AVX-512 (x86-64-v4): 16 nodes per register.
    Avx512,
    /// AVX2 with FMA (x86-64-v3): 8 nodes per register. (The kernel never fuses a
    /// multiply and an add: the results would differ from the other levels'.)
    Avx2,
    /// SSE2, which every x86-64 processor has: 4 nodes per register.
    Sse2,
    /// One node at a time, on any processor.
    Scalar,
}

impl SimdLevel {
    /// Every level, from the widest.
    pub const ALL: [SimdLevel; 4] = [
        SimdLevel::Avx512,
        SimdLevel::Avx2,
        SimdLevel::Sse2,
        SimdLevel::Scalar,
    ];

    /// The widest level this processor has: the one [`crate::Fabric`]s use.
    pub fn best() -> SimdLevel {
        Dispatch::best().level()
    }

    /// Whether this processor has this level.
    pub fn is_available(self) -> bool {
        Dispatch::at(self).is_some()
    }

    /// The number of quadrature nodes per register.
    pub fn lanes(self) -> usize {
        match self {
            SimdLevel::Avx512 => 16,
            SimdLevel::Avx2 => 8,
            SimdLevel::Sse2 => 4,
            SimdLevel::Scalar => 1,
        }
    }

    /// A short name: `avx512`, `avx2`, `sse2` or `scalar`.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Avx512 => "avx512",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Sse2 => "sse2",
            SimdLevel::Scalar => "scalar",
        }
    }
}

/// Work written once for any [`Lane`] type, run by a [`Dispatch`] at its width: `L` the
/// level's lanes, `H` half as many (or one), for the end of a row of nodes that fills no
/// more than half a vector.
pub(crate) trait LaneOp {
    type Output;
    fn run<L: Lane, H: Lane>(self) -> Self::Output;
}

/// A [`SimdLevel`] this processor has, with the proof of its features.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Dispatch {
    #[cfg(target_arch = "x86_64")]
    Avx512(pulp::x86::V4),
    #[cfg(target_arch = "x86_64")]
    Avx2(pulp::x86::V3),
    #[cfg(target_arch = "x86_64")]
    Sse2,
    Scalar,
}

impl Dispatch {
    /// The widest level this processor has.
    pub fn best() -> Dispatch {
        SimdLevel::ALL
            .into_iter()
            .find_map(Dispatch::at)
            .unwrap_or(Dispatch::Scalar)
    }

    /// `level`, if this processor has it.
    pub fn at(level: SimdLevel) -> Option<Dispatch> {
        match level {
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => pulp::x86::V4::try_new().map(Dispatch::Avx512),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => pulp::x86::V3::try_new().map(Dispatch::Avx2),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Sse2 => Some(Dispatch::Sse2),
            SimdLevel::Scalar => Some(Dispatch::Scalar),
            #[cfg(not(target_arch = "x86_64"))]
            _ => None,
        }
    }

    /// The level.
    pub fn level(self) -> SimdLevel {
        match self {
            #[cfg(target_arch = "x86_64")]
            Dispatch::Avx512(_) => SimdLevel::Avx512,
            #[cfg(target_arch = "x86_64")]
            Dispatch::Avx2(_) => SimdLevel::Avx2,
            #[cfg(target_arch = "x86_64")]
            Dispatch::Sse2 => SimdLevel::Sse2,
            Dispatch::Scalar => SimdLevel::Scalar,
        }
    }

    /// Runs `op` on the lane type of this level, compiled for its instruction set.
    #[inline(always)]
    pub fn run<Op: LaneOp>(self, op: Op) -> Op::Output {
        match self {
            #[cfg(target_arch = "x86_64")]
            Dispatch::Avx512(simd) => pulp::Simd::vectorize(simd, Avx512(op)),
            #[cfg(target_arch = "x86_64")]
            Dispatch::Avx2(simd) => pulp::Simd::vectorize(simd, Avx2(op)),
            // SSE2 is the x86-64 baseline: no features to enable.
            #[cfg(target_arch = "x86_64")]
            Dispatch::Sse2 => sse2(op),
            Dispatch::Scalar => scalar(op),
        }
    }
}

/// `op` on SSE2 (8 lanes in two registers, with `wide`), in a function of its own like
/// the other levels'.
#[cfg(target_arch = "x86_64")]
#[inline(never)]
fn sse2<Op: LaneOp>(op: Op) -> Op::Output {
    op.run::<wide::f32x8, wide::f32x8>()
}

/// `op` one node at a time.
#[inline(never)]
fn scalar<Op: LaneOp>(op: Op) -> Op::Output {
    op.run::<f32, f32>()
}

/// `op` on 16 lanes, inside the function that `pulp` compiles with AVX-512 enabled.
#[cfg(target_arch = "x86_64")]
struct Avx512<Op>(Op);

#[cfg(target_arch = "x86_64")]
impl<Op: LaneOp> pulp::WithSimd for Avx512<Op> {
    type Output = Op::Output;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Op::Output {
        self.0.run::<Lanes<16>, Lanes<16>>()
    }
}

/// `op` on 16 lanes in two 256-bit registers, the last 8 in one when they fit, compiled
/// with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
struct Avx2<Op>(Op);

#[cfg(target_arch = "x86_64")]
impl<Op: LaneOp> pulp::WithSimd for Avx2<Op> {
    type Output = Op::Output;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Op::Output {
        self.0.run::<Lanes<16>, Lanes<8>>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values that exercise the NaN, signed-zero, subnormal and infinity cases.
    const AWKWARD: [f32; 16] = [
        f32::NAN,
        0.0,
        -0.0,
        1.5,
        -2.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e-40,
        -1e-40,
        0.1,
        -0.7,
        3.0e38,
        f32::MIN_POSITIVE,
        -f32::NAN,
        1.0,
        -1.5,
    ];

    /// Every lane operation on every pair of awkward values, as bits (any NaN as
    /// `u32::MAX`), one row per operation, on lanes `L`.
    fn operations<L: Lane>() -> Vec<Vec<u32>> {
        let mut rows = vec![Vec::new(); 15];
        for &b in &AWKWARD {
            for start in (0..AWKWARD.len()).step_by(L::WIDTH) {
                let a = L::load(&AWKWARD[start..]);
                let bv = L::splat(b);
                let got = [
                    a.max(bv),
                    a.min(bv),
                    a.fast_max(bv),
                    a.fast_min(bv),
                    a.abs(),
                    a.copysign(bv),
                    L::select(a.gt(bv), a, bv),
                    L::select(a.lt(bv), a, bv),
                    a.sqrt(),
                    a.negate(),
                    L::select(a.ge(bv), a, bv),
                    L::select(a.le(bv), a, bv),
                    a * bv + a,
                    (a - bv) / bv,
                    (a.abs().fast_min(L::splat(254.0)) + L::splat(12_582_913.0)).biased_exp2(),
                ];
                for (row, v) in rows.iter_mut().zip(got) {
                    let mut out = vec![0.0; L::WIDTH];
                    v.store(&mut out);
                    // Which NaN an operation returns is not specified (Rust's float
                    // semantics): every NaN counts as one.
                    row.extend(
                        out.iter()
                            .map(|x| if x.is_nan() { u32::MAX } else { x.to_bits() }),
                    );
                }
            }
        }
        rows
    }

    /// [`operations`] on both lane types of a level.
    struct Operations;

    impl LaneOp for Operations {
        type Output = [Vec<Vec<u32>>; 2];
        fn run<L: Lane, H: Lane>(self) -> [Vec<Vec<u32>>; 2] {
            [operations::<L>(), operations::<H>()]
        }
    }

    #[test]
    fn every_level_gives_the_bits_of_the_scalar_operations() {
        let want = operations::<f32>();
        let mut tested = 0;
        for level in SimdLevel::ALL {
            if let Some(d) = Dispatch::at(level) {
                assert_eq!(d.level(), level);
                for (half, got) in d.run(Operations).iter().enumerate() {
                    for (op, (g, w)) in got.iter().zip(&want).enumerate() {
                        for (k, (&g, &w)) in g.iter().zip(w).enumerate() {
                            assert_eq!(
                                g,
                                w,
                                "{level:?} ({half}): operation {op}, case {k}: {:e} vs {:e}",
                                f32::from_bits(g),
                                f32::from_bits(w)
                            );
                        }
                    }
                }
                tested += 1;
            }
        }
        assert!(tested >= 1);
        assert_eq!(Dispatch::best().level(), SimdLevel::best());
    }

    #[test]
    fn levels_have_their_widths_and_names() {
        let widths = SimdLevel::ALL.map(SimdLevel::lanes);
        assert_eq!(widths, [16, 8, 4, 1]);
        assert_eq!(
            SimdLevel::ALL.map(SimdLevel::name),
            ["avx512", "avx2", "sse2", "scalar"]
        );
        assert!(SimdLevel::Scalar.is_available());
        #[cfg(target_arch = "x86_64")]
        assert!(SimdLevel::Sse2.is_available());
    }
}
