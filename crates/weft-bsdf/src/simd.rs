//! The instruction set the cloth kernel runs on, chosen when the program runs: one
//! portable binary evaluates 16 quadrature nodes per register on AVX-512, 8 on AVX2, and
//! everywhere else 8 nodes at once as `wide::f32x8` (the portable 8-wide level: two SSE2
//! registers on any x86-64, two NEON ones on aarch64, two simd128 ones on wasm, a plain
//! array on other processors), as the kernel ran before run-time dispatch. Measured with
//! `eval_throughput`, AVX2 and SSE2 run fastest with two registers per value (16 nodes
//! per step on AVX2, the last step of 8 when the nodes left fit; 8 per step as
//! `wide::f32x8`); one 512-bit register per value, without a narrower last step, is
//! fastest on AVX-512. The scalar level, one node at a time, is only ever chosen by hand
//! ([`crate::Fabric::with_simd_level`]), for comparisons.
//!
//! `pulp` detects the features and compiles the code it is handed with them enabled
//! (safe Rust: its tokens prove the features are there); the kernel itself is written
//! once against [`Lane`], and a [`Dispatch`] picks the lane type of its width. A fabric
//! detects the level once, when it is built, and each evaluation dispatches once for
//! all its nodes. The levels with fused multiply-adds (AVX-512, AVX2) give each other's
//! bits, and so do those without (`wide8`, scalar); the two kinds differ in the last
//! places ([`SimdLevel::fuses`], see `lanes`), so an image depends only on whether the
//! machine that renders it has AVX2 (every x86-64 processor with AVX2 gives one result).

use crate::lanes::Lane;
#[cfg(target_arch = "x86_64")]
use crate::lanes::Lanes;

/// An instruction set of the cloth kernel, from the widest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimdLevel {
    /// AVX-512 (x86-64-v4): 16 nodes per register.
    Avx512,
    /// AVX2 with FMA (x86-64-v3): 8 nodes per register.
    Avx2,
    /// `wide::f32x8`, on every processor: 8 nodes at once, in two 128-bit registers
    /// (SSE2 on x86-64, NEON on aarch64, simd128 on wasm) or an array elsewhere. The
    /// widest level of processors without AVX2.
    Wide8,
    /// One node at a time, on any processor; never [`SimdLevel::best`].
    Scalar,
}

impl SimdLevel {
    /// Every level, from the widest.
    pub const ALL: [SimdLevel; 4] = [
        SimdLevel::Avx512,
        SimdLevel::Avx2,
        SimdLevel::Wide8,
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

    /// The number of quadrature nodes per vector of the level's lane type: per register
    /// on AVX-512 and AVX2; the 8 of `wide::f32x8` (two 128-bit registers) on
    /// [`SimdLevel::Wide8`].
    pub fn lanes(self) -> usize {
        match self {
            SimdLevel::Avx512 => 16,
            SimdLevel::Avx2 => 8,
            SimdLevel::Wide8 => 8,
            SimdLevel::Scalar => 1,
        }
    }

    /// Whether the kernel fuses its multiply-adds at this level: on AVX-512 and AVX2
    /// (both have FMA), which give each other's bits; `wide8` and the scalar level round
    /// products and sums apart and give each other's bits, which differ from the fused
    /// levels' in the last places.
    pub fn fuses(self) -> bool {
        matches!(self, SimdLevel::Avx512 | SimdLevel::Avx2)
    }

    /// A short name: `avx512`, `avx2`, `wide8` or `scalar`.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Avx512 => "avx512",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Wide8 => "wide8",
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
    Wide8,
    Scalar,
}

impl Dispatch {
    /// The widest level this processor has ([`SimdLevel::Wide8`] at least).
    pub fn best() -> Dispatch {
        SimdLevel::ALL
            .into_iter()
            .find_map(Dispatch::at)
            .unwrap_or(Dispatch::Wide8)
    }

    /// `level`, if this processor has it.
    pub fn at(level: SimdLevel) -> Option<Dispatch> {
        match level {
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => pulp::x86::V4::try_new().map(Dispatch::Avx512),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => pulp::x86::V3::try_new().map(Dispatch::Avx2),
            SimdLevel::Wide8 => Some(Dispatch::Wide8),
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
            Dispatch::Wide8 => SimdLevel::Wide8,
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
            // The target's baseline (SSE2 on x86-64, NEON on aarch64): no features to
            // enable.
            Dispatch::Wide8 => wide8(op),
            Dispatch::Scalar => scalar(op),
        }
    }
}

/// `op` on 8 lanes with `wide` (two SSE2 or NEON registers), in a function of its own
/// like the other levels'.
#[inline(never)]
fn wide8<Op: LaneOp>(op: Op) -> Op::Output {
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

    /// Whether both lane types of a level fuse.
    struct Fuses;

    impl LaneOp for Fuses {
        type Output = [bool; 2];
        fn run<L: Lane, H: Lane>(self) -> [bool; 2] {
            [L::FUSED, H::FUSED]
        }
    }

    #[test]
    fn levels_fuse_as_they_say() {
        for level in SimdLevel::ALL {
            if let Some(d) = Dispatch::at(level) {
                assert_eq!(d.run(Fuses), [level.fuses(); 2], "{level:?}");
            }
        }
        // A fused multiply-add at each level is the one-rounding f32 one: 1 + 2^-23
        // squared is 1 + 2^-22 + 2^-46, which the product alone rounds to 1 + 2^-22.
        let x = 1.0 + f32::EPSILON;
        let exact = x.mul_add(x, -(1.0 + 2.0 * f32::EPSILON));
        assert_eq!(exact, f32::EPSILON * f32::EPSILON);
        for level in SimdLevel::ALL {
            if let Some(d) = Dispatch::at(level) {
                assert_eq!(d.run(MulAdd(x)), [exact; 2], "{level:?}");
            }
        }
    }

    /// [`Lane::mul_add`] of `x x - (1 + 2 epsilon)` on both lane types of a level.
    struct MulAdd(f32);

    impl LaneOp for MulAdd {
        type Output = [f32; 2];
        fn run<L: Lane, H: Lane>(self) -> [f32; 2] {
            let c = -(1.0 + 2.0 * f32::EPSILON);
            let lane = |v: L| {
                let mut out = [0.0; 16];
                v.store(&mut out);
                out[0]
            };
            let half = |v: H| {
                let mut out = [0.0; 16];
                v.store(&mut out);
                out[0]
            };
            let x = self.0;
            [
                lane(L::splat(x).mul_add(L::splat(x), L::splat(c))),
                half(H::splat(x).mul_add(H::splat(x), H::splat(c))),
            ]
        }
    }

    #[test]
    fn levels_have_their_widths_and_names() {
        let widths = SimdLevel::ALL.map(SimdLevel::lanes);
        assert_eq!(widths, [16, 8, 8, 1]);
        assert_eq!(
            SimdLevel::ALL.map(SimdLevel::name),
            ["avx512", "avx2", "wide8", "scalar"]
        );
        assert!(SimdLevel::Scalar.is_available());
        assert!(SimdLevel::Wide8.is_available());
        assert_ne!(SimdLevel::best(), SimdLevel::Scalar);
    }
}
