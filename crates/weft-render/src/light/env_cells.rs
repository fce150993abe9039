//! The sampling cells of an environment map (`env.rs`), sampled exactly by the bilinear
//! blend that lights them.
//!
//! A cell lies between four texel centres (columns `i`, `i + 1` wrapping, rows `j`,
//! `j + 1`); the map's radiance in it is the bilinear blend of those texels, and so is its
//! luminance: with local coordinates `(x, y)` in `[0, 1]^2` and corner luminances `v00`
//! (column `i`, row `j`), `v10`, `v01`, `v11`,
//!
//! `f(x, y) = (1 - x)(1 - y) v00 + x (1 - y) v10 + (1 - x) y v01 + x y v11`.
//!
//! A cell is picked in proportion to its weight, the blend's mean over the cell (the mean
//! of its corners) times the mean of `sin(theta)` over its rows (the solid angle a cell of
//! the grid spans, per unit area of the grid), and a point in it with density
//! `f / mean(f)`: first `y` from the marginal `((1 - y) r0 + y r1)`, `r0 = v00 + v10`,
//! `r1 = v01 + v11`, then `x` from the conditional `((1 - x) c0 + x c1)`, `c0`, `c1` the
//! blend of each column's corners at `y`, each by inverting its quadratic cdf. So the
//! density over the grid's unit square is `f(x, y) mean_sin(row) N / W` (`N` cells, `W`
//! the weights' sum over the cells one can pick from), and radiance over the solid-angle
//! density, `L 2 pi^2 sin(theta) W / (f mean_sin N)`, varies within a cell only by the
//! luminance's share of the colour and by `sin(theta) / mean_sin` (1 at the cell's
//! middle rows of a fine map, within 1.5% for a 128-row map away from the poles). A cell
//! whose four corners are black has weight 0 and is never picked; a lit cell can be
//! sampled wherever its blend is not zero.

use glam::Vec2;

use crate::distribution::Distribution1D;

/// The largest `f32` below 1.
const ONE_BELOW: f32 = 1.0 - f32::EPSILON / 2.0;

/// The corner luminances of an environment map's cells and each cell row's mean
/// `sin(theta)`.
#[derive(Clone, Debug)]
pub struct EnvCells {
    /// Texel columns (= cell columns, wrapping) and rows.
    width: usize,
    height: usize,
    /// Cell rows: `max(height - 1, 1)` (one texel row: constant in theta).
    rows: usize,
    /// Per texel: its luminance (non-negative).
    lum: Vec<f32>,
    /// Per cell row: the mean of `sin(theta)` over its theta range.
    mean_sin: Vec<f32>,
}

impl EnvCells {
    /// The cells of a `width x height` map of texel luminances `lum` (row-major,
    /// non-negative and finite; `width, height >= 1`).
    pub fn new(lum: Vec<f32>, width: usize, height: usize) -> EnvCells {
        debug_assert_eq!(lum.len(), width * height);
        let rows = (height - 1).max(1);
        let mean_sin = (0..rows)
            .map(|j| {
                let pi = std::f64::consts::PI;
                let (t0, t1) = (
                    pi * j as f64 / rows as f64,
                    pi * (j + 1) as f64 / rows as f64,
                );
                ((t0.cos() - t1.cos()) / (t1 - t0)) as f32
            })
            .collect();
        EnvCells {
            width,
            height,
            rows,
            lum,
            mean_sin,
        }
    }

    /// Cells in u (the map's width) and in v.
    #[inline]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.rows)
    }

    /// Cell `(i, j)`'s corner luminances `[v00, v10, v01, v11]` (first index: column).
    #[inline]
    pub fn corners(&self, i: usize, j: usize) -> [f32; 4] {
        let w = self.width;
        let (r0, r1) = (j * w, (j + 1).min(self.height - 1) * w);
        let i1 = if i + 1 == w { 0 } else { i + 1 };
        [
            self.lum[r0 + i],
            self.lum[r0 + i1],
            self.lum[r1 + i],
            self.lum[r1 + i1],
        ]
    }

    /// Cell `(i, j)`'s weight: the mean of its corners times its mean `sin(theta)`.
    pub fn weight(&self, i: usize, j: usize) -> f64 {
        let c = self.corners(i, j);
        let sum: f64 = c.iter().map(|&v| f64::from(v)).sum();
        0.25 * sum * f64::from(self.mean_sin[j])
    }

    /// The cell holding grid point `grid` (u in [0, 1), v in [0, 1]) and the point's
    /// local coordinates in it.
    #[inline]
    pub fn locate(&self, grid: Vec2) -> (usize, usize, Vec2) {
        let (w, h) = (self.width as f32, self.rows as f32);
        let x = (grid.x * w).clamp(0.0, w);
        let y = (grid.y * h).clamp(0.0, h);
        let (i, j) = (
            (x as usize).min(self.width - 1),
            (y as usize).min(self.rows - 1),
        );
        let local = Vec2::new(
            (x - i as f32).clamp(0.0, 1.0),
            (y - j as f32).clamp(0.0, 1.0),
        );
        (i, j, local)
    }

    /// The blend of cell `(i, j)` at local `(x, y)` times its mean `sin(theta)`: the
    /// density over the grid's unit square up to the factor `N / W` of the cells one
    /// picks from (the same arithmetic for a sample and for a density asked later).
    #[inline]
    pub fn density(&self, i: usize, j: usize, local: Vec2) -> f32 {
        blend(self.corners(i, j), local) * self.mean_sin[j]
    }
}

/// The bilinear blend of corners `[v00, v10, v01, v11]` at `(x, y)`: along y first, then
/// along x.
#[inline]
fn blend(c: [f32; 4], p: Vec2) -> f32 {
    let c0 = c[0] + (c[2] - c[0]) * p.y;
    let c1 = c[1] + (c[3] - c[1]) * p.y;
    c0 + (c1 - c0) * p.x
}

/// The point `t` in [0, 1) where the cdf of the density `(1 - t) a + t b` (normalised,
/// `a, b >= 0`, not both 0) reaches `u` in [0, 1): with `p = a / (a + b)`, the root of
/// `(1 - 2p) t^2 + 2p t = u` in the form `u / (p + sqrt(p^2 + (1 - 2p) u))`, which does not
/// cancel, needs no case for `a == b` (then `t = u` exactly) and cannot overflow.
#[inline]
pub fn sample_linear(a: f32, b: f32, u: f32) -> f32 {
    let s = a + b;
    if s <= 0.0 {
        return u;
    }
    let p = a / s;
    let d = p + (p * p + (1.0 - 2.0 * p) * u).max(0.0).sqrt();
    if d > 0.0 {
        (u / d).clamp(0.0, ONE_BELOW)
    } else {
        0.0
    }
}

/// Cells of a rectangle of the grid (the whole map, or a tile of it) picked by their
/// weights: a row by the marginal, a column in it by the row's conditional.
#[derive(Clone, Debug)]
pub struct CellPicker {
    /// The rectangle's first column and row.
    i0: usize,
    j0: usize,
    marginal: Distribution1D,
    conditional: Vec<Distribution1D>,
    /// Cells of the whole grid over the sum of this rectangle's weights (0 when they are
    /// all 0): a cell's density factor.
    scale: f32,
    /// The sum of this rectangle's weights.
    total: f64,
}

impl CellPicker {
    /// The picker of columns `i0..i1` and rows `j0..j1` of `cells`.
    pub fn new(cells: &EnvCells, (i0, i1): (usize, usize), (j0, j1): (usize, usize)) -> Self {
        let mut total = 0.0f64;
        let conditional: Vec<Distribution1D> = (j0..j1)
            .map(|j| {
                let w: Vec<f64> = (i0..i1).map(|i| cells.weight(i, j)).collect();
                total += w.iter().sum::<f64>();
                Distribution1D::new(&w.iter().map(|&x| x as f32).collect::<Vec<_>>())
            })
            .collect();
        let rows: Vec<f32> = conditional.iter().map(|c| c.integral).collect();
        let (w, h) = cells.size();
        CellPicker {
            i0,
            j0,
            marginal: Distribution1D::new(&rows),
            conditional,
            scale: if total > 0.0 {
                ((w * h) as f64 / total) as f32
            } else {
                0.0
            },
            total,
        }
    }

    /// The sum of the rectangle's cell weights.
    #[inline]
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Sample a point of the grid (u in [0, 1), v in [0, 1]) in the rectangle; returns
    /// it and its density over the grid's unit square, `None` where that is 0 (a black
    /// rectangle, or a point on a black edge of a cell).
    #[inline]
    pub fn sample(&self, cells: &EnvCells, u: Vec2) -> Option<(Vec2, f32)> {
        if self.scale == 0.0 {
            return None;
        }
        let (r, pr, uy) = self.marginal.sample_discrete(u.y);
        let (c, pc, ux) = self.conditional[r].sample_discrete(u.x);
        if pr == 0.0 || pc == 0.0 {
            return None;
        }
        let (i, j) = (self.i0 + c, self.j0 + r);
        let v = cells.corners(i, j);
        let y = sample_linear(v[0] + v[1], v[2] + v[3], uy);
        let x = sample_linear(v[0] + (v[2] - v[0]) * y, v[1] + (v[3] - v[1]) * y, ux);
        let local = Vec2::new(x, y);
        let pdf = cells.density(i, j, local) * self.scale;
        if pdf <= 0.0 {
            return None;
        }
        let (w, h) = cells.size();
        let grid = Vec2::new(
            ((i as f32 + x) / w as f32).min(ONE_BELOW),
            (j as f32 + y) / h as f32,
        );
        Some((grid, pdf))
    }

    /// The density of [`CellPicker::sample`] at cell `(i, j)` (of this rectangle) and
    /// local point `local`.
    #[inline]
    pub fn pdf(&self, cells: &EnvCells, i: usize, j: usize, local: Vec2) -> f32 {
        cells.density(i, j, local) * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_linear_warp_inverts_its_cdf() {
        // cdf of (1 - t) a + t b, normalised: (2 a t + (b - a) t^2) / (a + b).
        for (a, b) in [
            (1.0f32, 1.0f32),
            (0.0, 1.0),
            (1.0, 0.0),
            (3.0, 0.5),
            (1e-30, 2e30),
        ] {
            for k in 0..=20 {
                let u = k as f32 / 20.0 * ONE_BELOW;
                let t = sample_linear(a, b, u) as f64;
                let (a, b) = (a as f64, b as f64);
                let cdf = (2.0 * a * t + (b - a) * t * t) / (a + b);
                assert!(
                    (cdf - u as f64).abs() < 1e-6,
                    "{a} {b} {u}: t {t}, cdf {cdf}"
                );
            }
        }
        // Equal ends: t = u exactly; one black end: t = sqrt(u) or 1 - sqrt(1 - u).
        assert_eq!(sample_linear(2.5, 2.5, 0.3), 0.3);
        assert!((sample_linear(0.0, 4.0, 0.25) - 0.5).abs() < 1e-7);
        assert!((sample_linear(4.0, 0.0, 0.75) - 0.5).abs() < 1e-6);
        assert_eq!(sample_linear(0.0, 4.0, 0.0), 0.0);
    }

    #[test]
    fn one_lit_corner_of_a_two_by_two_map_has_the_closed_form_density() {
        // 2 x 2 texels, only texel (1, 0) lit with luminance 1. One cell row (texel rows 0
        // and 1 lie on the poles; mean sin 2 / pi), two cell columns: cell 0 (columns 0,
        // 1) has v10 = 1 and the rest 0, so f = x (1 - y); cell 1 (columns 1, 0 across
        // the seam) has v00 = 1, f = (1 - x)(1 - y). Both weigh 1/4 * 2/pi, W = 1 / pi,
        // N = 2: the density over the grid is f * (2 / pi) * 2 pi = 4 f.
        let mut lum = vec![0.0; 4];
        lum[1] = 1.0;
        let cells = EnvCells::new(lum, 2, 2);
        assert_eq!(cells.size(), (2, 1));
        assert_eq!(cells.corners(0, 0), [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(cells.corners(1, 0), [1.0, 0.0, 0.0, 0.0]);
        let all = CellPicker::new(&cells, (0, 2), (0, 1));
        for (g, expect) in [
            (Vec2::new(0.25, 0.5), 4.0 * 0.5 * 0.5),
            (Vec2::new(0.4, 0.1), 4.0 * 0.8 * 0.9),
            (Vec2::new(0.9, 0.25), 4.0 * 0.2 * 0.75),
            (Vec2::new(0.1, 1.0), 0.0),
        ] {
            let (i, j, local) = cells.locate(g);
            let p = all.pdf(&cells, i, j, local);
            assert!((p - expect).abs() < 1e-5, "{g}: {p} vs {expect}");
        }
        // Sampling: y has density 2 (1 - y), so u.y = 3/4 gives y = 1/2 (cdf
        // 1 - (1 - y)^2); in cell 0 x has density 2 x, so x = sqrt(u'), where the
        // conditional gives column 0 for u.x < 1/2 and u' = 2 u.x.
        let (g, pdf) = all.sample(&cells, Vec2::new(0.125, 0.75)).unwrap();
        assert!((g - Vec2::new(0.25, 0.5)).length() < 1e-6, "{g}");
        assert!((pdf - 1.0).abs() < 1e-5, "{pdf}");
    }
}
