//! Pixel reconstruction filters, importance sampled.
//!
//! Each camera sample belongs to one pixel: its offset from the pixel centre is drawn
//! from the filter (importance sampled) and weighted by filter / pdf (pbrt-v4's
//! approach), so tiles never share pixels and the image does not depend on scheduling.

use glam::Vec2;

use crate::distribution::Distribution1D;

/// Pixel reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Box of the given radius in pixels (0.5 = the pixel itself).
    Box {
        /// Radius.
        radius: f32,
    },
    /// Gaussian of standard deviation `sigma`, truncated (and shifted to 0) at `radius`.
    Gaussian {
        /// Radius.
        radius: f32,
        /// Standard deviation.
        sigma: f32,
    },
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

    /// Filter value at offset `d` from the pixel centre.
    #[inline]
    pub fn eval(&self, d: Vec2) -> f32 {
        self.eval_with(d, self.gaussian_floor())
    }

    /// The Gaussian's value at its radius, which [`Filter::eval`] subtracts (0 for a
    /// box): a constant of the filter.
    fn gaussian_floor(&self) -> f32 {
        match *self {
            Filter::Box { .. } => 0.0,
            Filter::Gaussian { radius, sigma } => {
                (-(radius * radius) / (2.0 * sigma * sigma)).exp()
            }
        }
    }

    /// [`Filter::eval`] with the Gaussian's value at its radius given (`e_r`, from
    /// [`Filter::gaussian_floor`]): the same arithmetic, without two `exp` per call.
    #[inline]
    fn eval_with(&self, d: Vec2, e_r: f32) -> f32 {
        match *self {
            Filter::Box { .. } => 1.0,
            Filter::Gaussian { sigma, .. } => {
                let g = |x: f32| {
                    let e = (-(x * x) / (2.0 * sigma * sigma)).exp();
                    (e - e_r).max(0.0)
                };
                g(d.x) * g(d.y)
            }
        }
    }
}

/// Importance sampling of a (separable) filter: offsets are drawn from a tabulated
/// distribution of |f| per axis and weighted by f / pdf, which is nearly constant, so
/// every sample counts about equally (pbrt-v4's `FilterSampler`).
#[derive(Clone, Debug)]
pub struct FilterSampler {
    filter: Filter,
    dist: Option<Distribution1D>,
    /// The filter's [`Filter::gaussian_floor`], computed once.
    e_r: f32,
    /// The filter's radius.
    radius: f32,
}

impl FilterSampler {
    /// Tabulate `filter`.
    pub fn new(filter: Filter) -> FilterSampler {
        let dist = match filter {
            Filter::Box { .. } => None,
            Filter::Gaussian { radius, .. } => {
                let n = 256;
                let w: Vec<f32> = (0..n)
                    .map(|i| {
                        let x = radius * (2.0 * (i as f32 + 0.5) / n as f32 - 1.0);
                        filter.eval(Vec2::new(x, 0.0))
                    })
                    .collect();
                Some(Distribution1D::new(&w))
            }
        };
        FilterSampler {
            filter,
            dist,
            e_r: filter.gaussian_floor(),
            radius: filter.radius(),
        }
    }

    /// An offset from the pixel centre and its weight, from two uniform numbers.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let r = self.radius;
        match &self.dist {
            None => ((2.0 * u - Vec2::ONE) * r, 1.0),
            Some(d) => {
                let (x, px, _) = d.sample_continuous(u.x);
                let (y, py, _) = d.sample_continuous(u.y);
                let off = Vec2::new(x, y) * (2.0 * r) - Vec2::splat(r);
                // Densities of the offsets in pixel units.
                let pdf = px * py / (4.0 * r * r);
                let w = if pdf > 0.0 {
                    self.filter.eval_with(off, self.e_r) / pdf
                } else {
                    0.0
                };
                (off, w)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_sampler_weights_are_nearly_constant() {
        let s = FilterSampler::new(Filter::default());
        let mut rng = crate::rng::SampleStream::new(0, 0, 0, 0);
        // Effective sample size (sum w)^2 / sum w^2 close to the sample count.
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        let n = 10_000;
        for _ in 0..n {
            let (d, w) = s.sample(rng.next_2d());
            assert!(d.abs().max_element() <= 1.5);
            s1 += w as f64;
            s2 += (w * w) as f64;
        }
        let efficiency = s1 * s1 / s2 / n as f64;
        assert!(efficiency > 0.95, "{efficiency}");
    }

    #[test]
    fn sampler_weights_are_the_filter_over_the_density() {
        // The weight is filter / pdf with the filter evaluated afresh (`Filter::eval`,
        // its constant at the radius recomputed), bit for bit; the pdf is the product
        // of the table's densities of the two offsets in pixel units (radius 1.5, so
        // 4 r^2 = 9). Two Gaussians, so that a stale constant would show.
        for f in [
            Filter::default(),
            Filter::Gaussian {
                radius: 2.0,
                sigma: 0.8,
            },
        ] {
            let s = FilterSampler::new(f);
            let d = s.dist.as_ref().unwrap();
            let r = f.radius();
            let mut rng = crate::rng::SampleStream::new(0, 0, 0, 0);
            for _ in 0..1000 {
                let u = rng.next_2d();
                let (off, w) = s.sample(u);
                let (_, px, _) = d.sample_continuous(u.x);
                let (_, py, _) = d.sample_continuous(u.y);
                let pdf = px * py / (4.0 * r * r);
                assert_eq!(w.to_bits(), (f.eval(off) / pdf).to_bits(), "{f:?} {u}");
                assert!(w > 0.0 || f.eval(off) == 0.0);
            }
        }
    }

    #[test]
    fn gaussian_vanishes_at_radius() {
        let f = Filter::default();
        assert_eq!(f.eval(Vec2::new(1.5, 0.0)), 0.0);
        assert!(f.eval(Vec2::ZERO) > 0.0);
    }
}
