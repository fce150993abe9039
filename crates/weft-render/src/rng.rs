//! The per-pixel, per-sample random stream.
//!
//! Every camera sample gets its own PCG32 stream seeded by a hash of (pixel, sample index,
//! scene seed), so the image does not depend on how pixels are shared among threads.

use glam::Vec2;

/// A PCG32 generator (O'Neill 2014, XSH-RR output) for one camera sample.
#[derive(Clone, Debug)]
pub struct Sampler {
    state: u64,
    inc: u64,
}

/// SplitMix64 finaliser: a good 64-bit mixing function.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Sampler {
    /// The stream for pixel (x, y), sample `index` and scene `seed`.
    #[inline]
    pub fn new(x: u32, y: u32, index: u32, seed: u64) -> Sampler {
        let pixel = ((y as u64) << 32) | x as u64;
        let a = mix64(pixel ^ mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let b = mix64(a ^ (index as u64).wrapping_mul(0xd6e8_feb8_6659_fd93));
        Sampler::from_seed(a ^ b.rotate_left(17), b)
    }

    /// A stream from a raw seed and stream selector.
    pub fn from_seed(seed: u64, stream: u64) -> Sampler {
        let mut s = Sampler {
            state: 0,
            inc: (stream << 1) | 1,
        };
        s.next_u32();
        s.state = s.state.wrapping_add(seed);
        s.next_u32();
        s
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// A uniform float in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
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
        let mut a = Sampler::new(3, 4, 0, 1);
        let mut b = Sampler::new(3, 4, 1, 1);
        let mut c = Sampler::new(3, 4, 0, 1);
        let va: Vec<u32> = (0..8).map(|_| a.next_u32()).collect();
        let vb: Vec<u32> = (0..8).map(|_| b.next_u32()).collect();
        let vc: Vec<u32> = (0..8).map(|_| c.next_u32()).collect();
        assert_ne!(va, vb);
        assert_eq!(va, vc);
    }

    #[test]
    fn floats_in_unit_interval_with_right_mean() {
        let mut s = Sampler::new(0, 0, 0, 7);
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
