//! The random stream of one camera sample.
//!
//! Every camera sample gets its own PCG32 stream seeded by a hash of (pixel, sample index,
//! scene seed), so the image does not depend on how pixels are shared among threads.

use glam::Vec2;
use weft_core::{Pcg32, mix64};

/// The random numbers of one camera sample: a PCG32 stream (weft-core's [`Pcg32`]) read
/// as uniform floats in [0, 1), one or two at a time.
#[derive(Clone, Debug)]
pub struct SampleStream {
    rng: Pcg32,
}

impl SampleStream {
    /// The stream for pixel (x, y), sample `index` and scene `seed`.
    #[inline]
    pub fn new(x: u32, y: u32, index: u32, seed: u64) -> SampleStream {
        let pixel = ((y as u64) << 32) | x as u64;
        let a = mix64(pixel ^ mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let b = mix64(a ^ (index as u64).wrapping_mul(0xd6e8_feb8_6659_fd93));
        SampleStream::from_seed(a ^ b.rotate_left(17), b)
    }

    /// A stream from a raw seed and stream selector (PCG's own seeding, no hashing).
    #[inline]
    pub fn from_seed(seed: u64, stream: u64) -> SampleStream {
        SampleStream {
            rng: Pcg32::from_seed(seed, stream),
        }
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        self.rng.next_u32()
    }

    /// A uniform float in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        self.rng.next_f32()
    }

    /// Two uniform floats in [0, 1).
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let a = self.next_1d();
        Vec2::new(a, self.next_1d())
    }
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
}
