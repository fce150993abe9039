//! Pixel reconstruction filters.
//!
//! A box filter gives each camera sample to one pixel: its offset from the pixel centre is
//! uniform over the box, its weight 1. A Gaussian is splatted, as Mitsuba 3's `hdrfilm`
//! does with any filter but a box: each sample is uniform in its own pixel and counts in
//! every pixel whose centre the filter's support reaches, with the filter's value there as
//! its weight; a pixel is the weighted mean of the samples that reach it (`splat.rs`).

use glam::Vec2;

use super::gauss::Gaussian1d;

/// Pixel reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Box of the given radius in pixels (0.5 = the pixel itself).
    Box {
        /// Radius.
        radius: f32,
    },
    /// Gaussian of standard deviation `sigma`, truncated (and shifted to 0) at `radius`;
    /// its weights are computed with IEEE `f64` arithmetic alone (`gauss.rs`).
    Gaussian {
        /// Radius.
        radius: f32,
        /// Standard deviation.
        sigma: f32,
    },
}

/// How a film turns samples into pixel values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reconstruction {
    /// Each sample belongs to one pixel, with weight 1 (box filters).
    Pixel,
    /// Each sample counts in every pixel its filter reaches, weighted by the filter
    /// (Gaussians).
    Splat,
}

impl Default for Filter {
    fn default() -> Self {
        Filter::Gaussian {
            radius: 1.5,
            sigma: 0.5,
        }
    }
}

impl Filter {
    /// Support radius in pixels.
    pub fn radius(&self) -> f32 {
        match *self {
            Filter::Box { radius } | Filter::Gaussian { radius, .. } => radius.max(1e-3),
        }
    }

    /// How a film of this filter reconstructs pixels.
    pub fn reconstruction(&self) -> Reconstruction {
        match self {
            Filter::Box { .. } => Reconstruction::Pixel,
            Filter::Gaussian { .. } => Reconstruction::Splat,
        }
    }

    /// How many pixels beyond its own a sample uniform in its pixel can reach: the
    /// largest whole `k` with `k < radius + 1/2`, since a sample of pixel `q` lies in
    /// `[q, q + 1)` and reaches the pixel `k` away, centre `q + k + 1/2`, when some point
    /// of that interval is nearer than `radius` to it (the filter is 0 at the radius).
    /// That is `ceil(radius + 1/2) - 1`: 1 for radius 1.5, 2 for radius 2. 0 for a box,
    /// whose samples are not splatted.
    pub fn margin(&self) -> u32 {
        match self.reconstruction() {
            Reconstruction::Pixel => 0,
            Reconstruction::Splat => ((self.radius() + 0.5).ceil() - 1.0).max(0.0) as u32,
        }
    }

    /// Filter value at offset `d` from the pixel centre (a Gaussian's weights as
    /// [`Gaussian1d`] computes them, the same bits on every processor).
    #[inline]
    pub fn eval(&self, d: Vec2) -> f32 {
        match *self {
            Filter::Box { radius } => {
                if d.abs().max_element() < radius.max(1e-3) {
                    1.0
                } else {
                    0.0
                }
            }
            Filter::Gaussian { .. } => self.eval_1d(d.x) * self.eval_1d(d.y),
        }
    }

    /// One axis of the (separable) Gaussian's weights; `None` for a box.
    pub(crate) fn gaussian(&self) -> Option<Gaussian1d> {
        match *self {
            Filter::Box { .. } => None,
            Filter::Gaussian { radius, sigma } => Some(Gaussian1d::new(radius, sigma)),
        }
    }

    /// One axis of the (separable) Gaussian at offset `x`; 1 for a box.
    pub(crate) fn eval_1d(&self, x: f32) -> f32 {
        match self.gaussian() {
            None => 1.0,
            Some(g) => g.weight(x as f64),
        }
    }

    /// Where in the film a box filter's sample falls, from two uniform numbers: the
    /// offset from its pixel's centre, uniform over the box.
    #[inline]
    pub(crate) fn box_offset(&self, u: Vec2) -> Vec2 {
        (2.0 * u - Vec2::ONE) * self.radius()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_vanishes_at_radius() {
        let f = Filter::default();
        assert_eq!(f.eval(Vec2::new(1.5, 0.0)), 0.0);
        assert!(f.eval(Vec2::ZERO) > 0.0);
    }

    #[test]
    fn margins_are_the_pixels_a_sample_in_its_pixel_reaches() {
        let g = |radius| Filter::Gaussian { radius, sigma: 0.5 };
        // ceil(r + 1/2) - 1.
        assert_eq!(g(1.5).margin(), 1);
        assert_eq!(g(2.0).margin(), 2);
        assert_eq!(g(0.5).margin(), 0);
        assert_eq!(g(0.6).margin(), 1);
        assert_eq!(g(2.6).margin(), 3);
        assert_eq!(Filter::Box { radius: 1.5 }.margin(), 0);
        // The bound is tight: a sample at the near edge of the pixel `margin` away is
        // within the radius of this pixel's centre, one a pixel further never is.
        for f in [g(1.5), g(2.0), g(0.6), g(2.6)] {
            let m = f.margin() as f32;
            // Pixel 0's centre 0.5; the pixel m away spans [m, m + 1).
            assert!(f.eval(Vec2::new(m + 1e-3 - 0.5, 0.0)) > 0.0, "{f:?}");
            assert_eq!(f.eval(Vec2::new(m + 1.0 - 0.5, 0.0)), 0.0, "{f:?}");
        }
    }
}
