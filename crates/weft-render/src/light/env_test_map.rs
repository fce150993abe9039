//! The environment map of the env-map chi-square tests, shared by
//! `tests/envmap_chi2.rs` and `src/light/selection_tests.rs` (each includes this file as a
//! module; its parent imports `ImageTexture` and `Rgb`): 24 x 14 texels, a bright texel, a
//! black band, black rows at the poles.

use super::{ImageTexture, Rgb};

pub(crate) fn map() -> ImageTexture {
    // 14 rows, so 13 interpolation cells in theta (rows lie on pi y / 13): the histogram's
    // theta cells, which must be odd in number, can share the cell edges (a step inside
    // a histogram cell would defeat the quadrature). Sampling cells in u start half a
    // texel in, on the edges of 48 histogram columns.
    let (w, h) = (24usize, 14usize);
    let mut pixels = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let mut v = 0.1 + (x as f32 / w as f32) * 2.0 + ((y * 5 + x * 3) % 7) as f32 * 0.2;
            if (x, y) == (17, 3) {
                v = 50.0;
            }
            // A black band is never sampled where the blend is zero. The two rows at
            // each pole are black too, so no cell touching a pole is sampled: there the
            // solid-angle pdf ~ 1 / sin(theta) is singular in (cos theta, phi), which
            // the harness's quadrature cannot integrate.
            if y == 8 || y <= 1 || y >= h - 2 {
                v = 0.0;
            }
            pixels.push(Rgb::new(v, 0.7 * v, 0.3 * v));
        }
    }
    ImageTexture {
        width: w,
        height: h,
        pixels,
    }
}
