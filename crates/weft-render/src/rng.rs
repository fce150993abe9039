//! The random numbers of one camera sample.
//!
//! Sample `index` of pixel (x, y) draws from a stream that depends only on the pixel, the
//! index and the scene seed, so the image does not depend on how pixels are shared among
//! threads, passes or machines. Two kinds ([`SamplerKind`]):
//!
//! - **independent**: a PCG32 stream seeded by a hash of (pixel, index, seed);
//! - **sobol** (the default): each draw (one or two numbers) is a new dimension of the
//!   pixel's own Owen-scrambled Sobol (0, 2)-sequence, padded: dimension `d` takes the
//!   sequence's first two components at a shuffled index, and index shuffle and the
//!   scramble of each component are seeded by a hash of (pixel, seed, d), as pbrt-v4's
//!   padded and Z-order Sobol samplers do. (Not taken from ZSobol: its Z-order over
//!   pixels, which needs the sample count up front; sample `index` here must not depend
//!   on how many samples the render will take.)
//!
//! Both the shuffle and the scramble are nested permutations of the bits (a bit is
//! flipped by a function of the more significant ones), so within a pixel the samples of
//! every aligned block of 2^m indices (0..2^m, 2^m..2^(m+1), ...) put the two numbers of a
//! draw into a (0, m, 2)-net: one point in each of the 2^m boxes of any elementary shape
//! (1 x 2^m, 2 x 2^(m-1), ...). Draws of different dimensions are independent.

use glam::Vec2;
use weft_core::{Pcg32, mix64};

pub use crate::settings::SamplerKind;

/// The random numbers of one camera sample, read as uniform floats in [0, 1), one or two
/// at a time.
#[derive(Clone, Debug)]
pub struct SampleStream {
    kind: Kind,
}

#[derive(Clone, Debug)]
enum Kind {
    Independent(Pcg32),
    Sobol {
        /// The sample's index in its pixel's sequence, its bits mirrored.
        rev_index: u32,
        /// The next dimension.
        dim: u32,
        /// The pixel's seed.
        seed: u64,
    },
}

/// The hash of pixel (x, y) and scene seed both kinds start from.
#[inline]
fn pixel_seed(x: u32, y: u32, seed: u64) -> u64 {
    let pixel = ((y as u64) << 32) | x as u64;
    mix64(pixel ^ mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15)))
}

impl SampleStream {
    /// The independent stream for pixel (x, y), sample `index` and scene `seed`.
    #[inline]
    pub fn new(x: u32, y: u32, index: u32, seed: u64) -> SampleStream {
        let a = pixel_seed(x, y, seed);
        let b = mix64(a ^ (index as u64).wrapping_mul(0xd6e8_feb8_6659_fd93));
        SampleStream::from_seed(a ^ b.rotate_left(17), b)
    }

    /// The stream of `kind` for pixel (x, y), sample `index` and scene `seed`.
    #[inline]
    pub fn for_sample(kind: SamplerKind, x: u32, y: u32, index: u32, seed: u64) -> SampleStream {
        match kind {
            SamplerKind::Independent => SampleStream::new(x, y, index, seed),
            SamplerKind::Sobol => SampleStream {
                kind: Kind::Sobol {
                    rev_index: index.reverse_bits(),
                    dim: 0,
                    seed: pixel_seed(x, y, seed),
                },
            },
        }
    }

    /// An independent stream from a raw seed and stream selector (PCG's own seeding, no
    /// hashing).
    #[inline]
    pub fn from_seed(seed: u64, stream: u64) -> SampleStream {
        SampleStream {
            kind: Kind::Independent(Pcg32::from_seed(seed, stream)),
        }
    }

    /// The next 32 random bits (for Sobol, the first component of a new dimension).
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        match &mut self.kind {
            Kind::Independent(rng) => rng.next_u32(),
            Kind::Sobol {
                rev_index,
                dim,
                seed,
            } => {
                let [s_index, s_x, _] = dimension_seeds(*seed, dim);
                // The shuffled index, then its first component (the mirrored bits, so
                // scrambling it mirrors twice: once).
                let i = mirrored_permutation(*rev_index, s_index).reverse_bits();
                mirrored_permutation(i, s_x).reverse_bits()
            }
        }
    }

    /// A uniform float in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        unit_float(self.next_u32())
    }

    /// Move on past one [`SampleStream::next_1d`] without computing it: for a number a
    /// path draws only to keep later numbers where they are (the same stream after it).
    #[inline]
    pub fn skip_1d(&mut self) {
        match &mut self.kind {
            Kind::Independent(rng) => rng.skip(),
            // A draw of one number is one dimension.
            Kind::Sobol { dim, .. } => *dim += 1,
        }
    }

    /// Two uniform floats in [0, 1).
    // Always inlined, with the Sobol draw out of line: the independent draw is two PCG
    // steps, less than the call to it cost.
    #[inline(always)]
    pub fn next_2d(&mut self) -> Vec2 {
        match &mut self.kind {
            Kind::Independent(rng) => {
                let a = unit_float(rng.next_u32());
                Vec2::new(a, unit_float(rng.next_u32()))
            }
            Kind::Sobol {
                rev_index,
                dim,
                seed,
            } => sobol_2d(*rev_index, dim, *seed),
        }
    }
}

/// [`SampleStream::next_2d`] of a Sobol stream (index `rev_index` bit-reversed, at
/// dimension `*dim`, which it moves on), out of line.
#[inline(never)]
fn sobol_2d(rev_index: u32, dim: &mut u32, seed: u64) -> Vec2 {
    // As `owen_scramble(van_der_corput(owen_scramble(index)))` and the same for
    // `sobol_second`, with the mirrorings that cancel left out (they cost more than the
    // rest of a draw).
    let [s_index, s_x, s_y] = dimension_seeds(seed, dim);
    let i = mirrored_permutation(rev_index, s_index).reverse_bits();
    let x = mirrored_permutation(i, s_x).reverse_bits();
    let y = mirrored_permutation(sobol_second_mirrored(i), s_y).reverse_bits();
    Vec2::new(unit_float(x), unit_float(y))
}

/// The seeds of dimension `*dim` (index shuffle, first and second component), moving
/// `dim` on.
#[inline]
fn dimension_seeds(seed: u64, dim: &mut u32) -> [u32; 3] {
    let h = mix64(seed ^ u64::from(*dim).wrapping_mul(0xa076_1d64_78bd_642f));
    *dim += 1;
    let g = mix64(h);
    [h as u32, (h >> 32) as u32, g as u32]
}

/// 32 bits as a float in [0, 1) on the 2^-24 grid (as [`Pcg32::next_f32`]).
#[inline]
fn unit_float(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// The first component of the Sobol sequence: the index's bits mirrored.
#[cfg(test)]
fn van_der_corput(i: u32) -> u32 {
    i.reverse_bits()
}

/// The second component of the Sobol sequence: the XOR of the direction numbers of the
/// index's set bits, direction j being the row j of Pascal's triangle mod 2 read from the
/// top bit (primitive polynomial x + 1).
const fn sobol_second(mut i: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut out = 0;
    while i != 0 {
        if i & 1 != 0 {
            out ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    out
}

/// [`sobol_second`] of each byte value at each of the four byte positions, mirrored.
/// (Shuffled indices have high bits set, so a loop over the bits would run 32 times.)
static SOBOL_SECOND_MIRRORED: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 256 {
            t[k][b] = sobol_second((b as u32) << (8 * k)).reverse_bits();
            b += 1;
        }
        k += 1;
    }
    t
};

/// `sobol_second(i).reverse_bits()`, from the table (the map is linear over XOR).
#[inline]
fn sobol_second_mirrored(i: u32) -> u32 {
    let t = &SOBOL_SECOND_MIRRORED;
    t[0][(i & 0xff) as usize]
        ^ t[1][((i >> 8) & 0xff) as usize]
        ^ t[2][((i >> 16) & 0xff) as usize]
        ^ t[3][(i >> 24) as usize]
}

/// A hashed nested permutation of the bits of `v` (an Owen scramble, not a uniformly
/// random one): each bit is flipped by a function of `seed` and the bits above it. Works
/// on the mirrored bits, where each step (adding, multiplying by an odd number, XOR with
/// a multiple by an even number) changes a bit only by the bits below it. (The draws use
/// [`mirrored_permutation`] directly.)
#[cfg(test)]
fn owen_scramble(v: u32, seed: u32) -> u32 {
    mirrored_permutation(v.reverse_bits(), seed).reverse_bits()
}

/// The permutation behind [`owen_scramble`], on mirrored bits: each bit is flipped by a
/// function of `seed` and the bits below it.
#[inline]
fn mirrored_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x7a4e_35c2);
    x = x.wrapping_mul((seed >> 7) | 1);
    x ^= x.wrapping_mul(0xc3d5_62b4);
    x = x.wrapping_add(seed.rotate_left(13));
    x ^= x.wrapping_mul(0x2b9f_8e06);
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_repeat() {
        let mut a = SampleStream::new(3, 4, 0, 1);
        let mut b = SampleStream::new(3, 4, 1, 1);
        let mut c = SampleStream::new(3, 4, 0, 1);
        let va: Vec<u32> = (0..8).map(|_| a.next_u32()).collect();
        let vb: Vec<u32> = (0..8).map(|_| b.next_u32()).collect();
        let vc: Vec<u32> = (0..8).map(|_| c.next_u32()).collect();
        assert_ne!(va, vb);
        assert_eq!(va, vc);
        // Golden values, computed independently: every image depends on them.
        assert_eq!(
            va[..4],
            [0x1c80_025b, 0xd3bb_149e, 0x1882_3477, 0xfe27_40cc]
        );
        let mut d = SampleStream::new(0, 0, 0, 0);
        let vd: Vec<u32> = (0..4).map(|_| d.next_u32()).collect();
        assert_eq!(vd, [0xc763_0140, 0x6c30_7439, 0xea22_000e, 0x5774_2bd0]);
    }

    /// A skipped number leaves the stream where drawing it does, for both kinds: the
    /// numbers after it are the same bits.
    #[test]
    fn skipping_a_number_keeps_the_rest_of_the_stream() {
        for kind in [SamplerKind::Independent, SamplerKind::Sobol] {
            for (x, index) in [(0, 0), (5, 1), (17, 200)] {
                let mut drawn = SampleStream::for_sample(kind, x, 3, index, 9);
                let mut skipped = drawn.clone();
                for k in 0..6 {
                    let (a, b) = (drawn.next_2d(), skipped.next_2d());
                    assert_eq!(
                        a.to_array().map(f32::to_bits),
                        b.to_array().map(f32::to_bits)
                    );
                    if k % 2 == 0 {
                        drawn.next_1d();
                        skipped.skip_1d();
                    }
                    assert_eq!(drawn.next_1d().to_bits(), skipped.next_1d().to_bits());
                }
            }
        }
    }

    #[test]
    fn floats_in_unit_interval_with_right_mean() {
        let mut s = SampleStream::new(0, 0, 0, 7);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let x = s.next_1d();
            assert!((0.0..1.0).contains(&x));
            sum += x as f64;
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.005);
    }

    #[test]
    fn sobol_components_are_the_published_ones() {
        // Sobol's first two dimensions at indices 0..8, times 8, in index order (not Gray
        // code order): direction numbers 1/2, 1/4, 1/8 and 1/2, 3/4, 5/8, XORed by hand.
        let x: Vec<u32> = (0..8).map(|i| van_der_corput(i) >> 29).collect();
        let y: Vec<u32> = (0..8).map(|i| sobol_second(i) >> 29).collect();
        assert_eq!(x, [0, 4, 2, 6, 1, 5, 3, 7]);
        assert_eq!(y, [0, 4, 6, 2, 5, 1, 3, 7]);
        for i in [0, 1, 0x8000_0001, 0x1234_5678, u32::MAX] {
            assert_eq!(sobol_second_mirrored(i), sobol_second(i).reverse_bits());
        }
    }

    #[test]
    fn owen_scramble_is_a_nested_permutation() {
        // Two values agreeing on their top 12 bits still agree on them after scrambling,
        // and the 2^12 top-bit patterns map onto themselves.
        for seed in [0u32, 1, 0xdead_beef, 0x8000_0000] {
            let mut seen = vec![false; 1 << 12];
            for v in 0u32..(1 << 12) {
                let s = owen_scramble(v << 20, seed);
                seen[(s >> 20) as usize] = true;
                let w = (v << 20) | 0x5_4321;
                assert_eq!(owen_scramble(w, seed) >> 20, s >> 20);
            }
            assert!(seen.iter().all(|&b| b));
        }
    }

    /// Whether points (in units of 2^-24) put one point in each box of every elementary
    /// shape 2^a x 2^(m-a).
    fn is_net(points: &[(u32, u32)], m: u32) -> bool {
        (0..=m).all(|a| {
            let mut seen = vec![false; 1 << m];
            for &(x, y) in points {
                let (bx, by) = (x >> (24 - a), y >> (24 - (m - a)));
                let cell = ((bx << (m - a)) | by) as usize;
                if seen[cell] {
                    return false;
                }
                seen[cell] = true;
            }
            true
        })
    }

    #[test]
    fn sobol_blocks_are_nets_in_every_dimension() {
        let m = 6;
        for (x, y) in [(0, 0), (17, 3)] {
            for block in 0..3 {
                let streams: Vec<SampleStream> = (block << m..(block + 1) << m)
                    .map(|i| SampleStream::for_sample(SamplerKind::Sobol, x, y, i, 9))
                    .collect();
                for dim in 0..6 {
                    let points: Vec<(u32, u32)> = streams
                        .iter()
                        .map(|s| {
                            let mut s = s.clone();
                            for _ in 0..dim {
                                s.next_2d();
                            }
                            let p = s.next_2d() * (1u32 << 24) as f32;
                            (p.x as u32, p.y as u32)
                        })
                        .collect();
                    assert!(is_net(&points, m), "pixel {x},{y} block {block} dim {dim}");
                    // And one-number draws stratify: one per 1/2^m.
                    let mut ones: Vec<u32> = streams
                        .iter()
                        .map(|s| {
                            let mut s = s.clone();
                            for _ in 0..dim {
                                s.next_1d();
                            }
                            (s.next_1d() * (1 << m) as f32) as u32
                        })
                        .collect();
                    ones.sort_unstable();
                    assert_eq!(ones, (0..1 << m).collect::<Vec<u32>>());
                }
            }
        }
    }

    #[test]
    fn sobol_draws_are_the_scrambled_shuffled_sequence() {
        for index in [0, 1, 5, 1000, u32::MAX] {
            let mut s = SampleStream::for_sample(SamplerKind::Sobol, 2, 3, index, 4);
            let Kind::Sobol { seed, .. } = s.kind else {
                unreachable!()
            };
            for d in 0..3 {
                let mut dim = d;
                let [s_index, s_x, s_y] = dimension_seeds(seed, &mut dim);
                let i = owen_scramble(index, s_index);
                let x = owen_scramble(van_der_corput(i), s_x);
                let y = owen_scramble(sobol_second(i), s_y);
                assert_eq!(s.next_2d(), Vec2::new(unit_float(x), unit_float(y)));
            }
        }
    }

    #[test]
    fn sobol_repeats_and_pixels_and_dimensions_differ() {
        let draw = |x, y, i| {
            let mut s = SampleStream::for_sample(SamplerKind::Sobol, x, y, i, 5);
            [s.next_2d(), s.next_2d(), Vec2::splat(s.next_1d())]
        };
        assert_eq!(draw(3, 4, 7), draw(3, 4, 7));
        assert_ne!(draw(3, 4, 7), draw(4, 3, 7));
        assert_ne!(draw(3, 4, 7), draw(3, 4, 8));
        let d = draw(3, 4, 7);
        assert_ne!(d[0], d[1]);
    }

    #[test]
    fn sobol_numbers_are_uniform_and_dimensions_uncorrelated() {
        // Over many pixels (independent scrambles), the mean of each number is 1/2 and the
        // correlation between dimensions 0 and 1 is 0: 40000 samples, 5 sigma.
        let n = 40_000u32;
        let (mut s0, mut s1, mut s01) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..n {
            let mut s = SampleStream::for_sample(SamplerKind::Sobol, k % 200, k / 200, 3, 1);
            let a = f64::from(s.next_2d().x);
            let b = f64::from(s.next_2d().y);
            assert!((0.0..1.0).contains(&a) && (0.0..1.0).contains(&b));
            s0 += a;
            s1 += b;
            s01 += (a - 0.5) * (b - 0.5);
        }
        let n = f64::from(n);
        let sigma_mean = (1.0 / 12.0 / n).sqrt();
        assert!((s0 / n - 0.5).abs() < 5.0 * sigma_mean, "{}", s0 / n);
        assert!((s1 / n - 0.5).abs() < 5.0 * sigma_mean, "{}", s1 / n);
        assert!((s01 / n).abs() < 5.0 / 12.0 / n.sqrt(), "{}", s01 / n);
    }
}
