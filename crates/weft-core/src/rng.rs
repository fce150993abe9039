//! The PCG32 random number generator and the SplitMix64 mixing function.
//!
//! [`Pcg32`] is O'Neill's PCG-XSH-RR generator (64-bit state, 32-bit output). It has two
//! seedings: [`Pcg32::from_seed`] is PCG's own (`pcg32_srandom_r`), for callers that mix
//! their seeds themselves (the renderer hashes pixel, sample index and scene seed);
//! [`Pcg32::new`] and [`Pcg32::with_stream`] first expand the seed with SplitMix64, so that
//! nearby seeds (0, 1, 2, ...) give unrelated streams (for tests). It is deterministic across
//! platforms and not cryptographic.

/// The LCG multiplier of PCG32.
const MULTIPLIER: u64 = 6_364_136_223_846_793_005;

/// The SplitMix64 increment (2^64 / golden ratio).
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// The SplitMix64 finaliser: a bijective 64-bit mixing function.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seeded, deterministic PCG32 random number generator.
///
/// The same seed (and stream) always produces the same sequence on every platform.
///
/// ```
/// use weft_core::Pcg32;
/// let mut rng = Pcg32::new(7);
/// let u = rng.next_f32();
/// assert!((0.0..1.0).contains(&u));
/// assert_eq!(Pcg32::new(7).next_u32(), Pcg32::new(7).next_u32());
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    /// The LCG state.
    state: u64,
    /// The LCG increment; always odd. Selects the stream.
    inc: u64,
}

impl Pcg32 {
    /// A generator on stream 0 seeded with `seed` (expanded by SplitMix64).
    pub fn new(seed: u64) -> Self {
        Self::with_stream(seed, 0)
    }

    /// A generator seeded with `seed` on stream `stream`, both expanded by SplitMix64.
    /// Different streams with the same seed are independent sequences (useful for one
    /// stream per test case).
    pub fn with_stream(seed: u64, stream: u64) -> Self {
        let initial = mix64(seed.wrapping_add(GOLDEN));
        let selector = mix64((stream ^ 0x5851_f42d_4c95_7f2d).wrapping_add(GOLDEN));
        Self::from_seed(initial, selector)
    }

    /// PCG's own seeding (`pcg32_srandom_r`): initial state `seed`, stream `stream`, used
    /// as given (only the low 63 bits of `stream` select the stream).
    #[inline]
    pub fn from_seed(seed: u64, stream: u64) -> Self {
        let mut rng = Self {
            state: 0,
            inc: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    /// The next uniformly distributed 32-bit integer.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.inc);
        // XSH-RR output permutation
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Move on by one output without computing it: the state [`Pcg32::next_u32`] leaves,
    /// for a number drawn only to keep the stream's place (the output permutation is
    /// skipped).
    #[inline]
    pub fn skip(&mut self) {
        self.state = self.state.wrapping_mul(MULTIPLIER).wrapping_add(self.inc);
    }

    /// The next uniformly distributed 64-bit integer (two 32-bit outputs).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let hi = u64::from(self.next_u32());
        let lo = u64::from(self.next_u32());
        (hi << 32) | lo
    }

    /// A uniform `f32` in `[0, 1)`, on the 2^-24 grid (never exactly 1).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    /// A uniform `f64` in `[0, 1)`, on the 2^-53 grid (never exactly 1).
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform integer in `[0, bound)` without modulo bias. `bound` must be non-zero.
    ///
    /// # Panics
    /// If `bound` is zero.
    pub fn next_below(&mut self, bound: u32) -> u32 {
        assert!(bound > 0, "Pcg32::next_below: bound must be non-zero");
        // Lemire's multiply-and-reject method
        let threshold = bound.wrapping_neg() % bound;
        loop {
            let m = u64::from(self.next_u32()) * u64::from(bound);
            if (m as u32) >= threshold {
                return (m >> 32) as u32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first(mut r: Pcg32) -> [u32; 4] {
        [r.next_u32(), r.next_u32(), r.next_u32(), r.next_u32()]
    }

    #[test]
    fn sequences_are_the_published_ones() {
        // Golden values, computed independently of this code: tests seeded with these
        // generators (weft-stats's) and the renderer's images depend on them not changing.
        assert_eq!(
            first(Pcg32::new(7)),
            [0x888c_cbcc, 0x60e9_52a9, 0x37e2_150c, 0xc054_0aaa]
        );
        assert_eq!(
            first(Pcg32::with_stream(1, 1)),
            [0x674e_41f3, 0x461e_93ec, 0x856c_8e61, 0xaadb_3fde]
        );
        assert_eq!(
            first(Pcg32::from_seed(42, 0)),
            [0x21b7_56ee, 0xc15e_f750, 0x9548_a9bd, 0x35db_428d]
        );
    }

    #[test]
    fn deterministic_and_seed_sensitive() {
        let a = first(Pcg32::new(1));
        assert_eq!(a, first(Pcg32::new(1)));
        assert_ne!(a, first(Pcg32::new(2)));
        assert_ne!(a, first(Pcg32::with_stream(1, 1)));
    }

    #[test]
    fn floats_in_unit_interval_with_right_moments() {
        let mut r = Pcg32::new(42);
        let n = 200_000;
        let (mut s32, mut s64, mut sq) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..n {
            let a = r.next_f32();
            let b = r.next_f64();
            assert!((0.0..1.0).contains(&a));
            assert!((0.0..1.0).contains(&b));
            s32 += f64::from(a);
            s64 += b;
            sq += b * b;
        }
        let n = f64::from(n);
        // Mean 1/2 with standard error sqrt(1/12/n) ~ 6.5e-4; allow 5 sigma.
        assert!((s32 / n - 0.5).abs() < 3.3e-3);
        assert!((s64 / n - 0.5).abs() < 3.3e-3);
        assert!((sq / n - 1.0 / 3.0).abs() < 3.5e-3);
    }

    #[test]
    fn next_below_is_in_range_and_covers_it() {
        let mut r = Pcg32::new(3);
        let mut seen = [0u32; 7];
        for _ in 0..7000 {
            seen[r.next_below(7) as usize] += 1;
        }
        assert!(seen.iter().all(|&c| c > 800 && c < 1200), "{seen:?}");
    }
}
