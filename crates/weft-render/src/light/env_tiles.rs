//! An environment map cut into tiles of directions, each a light of its own for light
//! selection at a shading point (`sampler.rs`): a tile below the point's horizon, or
//! behind the side a BSDF reflects to, is never picked, and a tile holding a small bright
//! sun gets its share of the samples by the light it gives the point rather than by its
//! share of the whole map's power.
//!
//! The tiles are rectangles of the map's sampling cells (the cells between four texel
//! centres of `env.rs`): `TILES_U` columns of cells in azimuth by `TILES_V` rows in the
//! polar angle (fewer for a smaller map). Each tile has its own piecewise-constant
//! distribution over its cells, the same cell weights as the whole map's, so a direction
//! sampled in tile `t` has the density of the map's distribution restricted to `t`. For
//! selection, each tile has the integral of its cell weights over solid angle (a bound of
//! the light it gives, since a cell's weight is its largest corner) and a cone of
//! directions (its centre and the largest angle to a corner) that bounds the cosine a
//! normal makes with any direction of the tile.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use super::env::uv_to_dir;
use crate::distribution::Distribution2D;

/// Tiles in azimuth (22.5 degrees each).
pub const TILES_U: usize = 16;
/// Tiles in the polar angle (22.5 degrees each).
pub const TILES_V: usize = 8;

/// The tiles of one map, in its frame.
#[derive(Clone, Debug)]
pub struct EnvTiles {
    /// Sampling cells in u and v (map width, max(height - 1, 1)).
    cells: (usize, usize),
    /// The first cell column of each tile column, then the cell count (`tiles_u + 1`).
    col_edges: Vec<usize>,
    /// The first cell row of each tile row, then the cell count (`tiles_v + 1`).
    row_edges: Vec<usize>,
    /// Per tile (row-major, v then u): its distribution over its cells.
    dists: Vec<Distribution2D>,
    /// Per tile: the integral over solid angle of its cell weights (unscaled luminance).
    pub(crate) energy: Vec<f32>,
    /// Per tile: the cone's axis (map frame), x, y, z apart for the loop over tiles.
    pub(crate) axis: [Vec<f32>; 3],
    /// Per tile: `1 - cos d + sin d` for the cone's half-angle d (2 when d >= pi / 2):
    /// `n . axis + margin` bounds the cosine between `n` and any direction of the tile.
    pub(crate) margin: Vec<f32>,
}

/// Edges splitting `n` cells into `k` runs as even as integers allow.
fn edges(n: usize, k: usize) -> Vec<usize> {
    (0..=k).map(|i| i * n / k).collect()
}

/// The run of `edges` holding cell `c`.
#[inline]
fn run_of(edges: &[usize], c: usize) -> usize {
    edges[1..].partition_point(|&e| e <= c).min(edges.len() - 2)
}

impl EnvTiles {
    /// Tiles over `w x cells_v` cells with row-major `weights` (largest corner luminance
    /// times the cell's mean sin theta, as `env.rs` builds them); `half_texel` is the
    /// offset in u from the cell grid to the map's uv.
    pub fn new(weights: &[f32], w: usize, cells_v: usize, half_texel: f32) -> EnvTiles {
        let (tu, tv) = (TILES_U.min(w), TILES_V.min(cells_v));
        let (col_edges, row_edges) = (edges(w, tu), edges(cells_v, tv));
        // Solid angle per unit weight: a cell spans 2 pi / w in phi and pi / cells_v in
        // theta, and its weight already holds the mean sin theta.
        let per_weight = 2.0 * PI * PI / (w * cells_v) as f32;
        let mut tiles = EnvTiles {
            cells: (w, cells_v),
            col_edges,
            row_edges,
            dists: Vec::with_capacity(tu * tv),
            energy: Vec::with_capacity(tu * tv),
            axis: [Vec::new(), Vec::new(), Vec::new()],
            margin: Vec::with_capacity(tu * tv),
        };
        for r in 0..tv {
            let (j0, j1) = (tiles.row_edges[r], tiles.row_edges[r + 1]);
            for c in 0..tu {
                let (i0, i1) = (tiles.col_edges[c], tiles.col_edges[c + 1]);
                let mut cell_weights = Vec::with_capacity((i1 - i0) * (j1 - j0));
                for j in j0..j1 {
                    cell_weights.extend_from_slice(&weights[j * w + i0..j * w + i1]);
                }
                let sum: f64 = cell_weights.iter().map(|&x| f64::from(x)).sum();
                tiles.energy.push((sum * f64::from(per_weight)) as f32);
                tiles
                    .dists
                    .push(Distribution2D::new(&cell_weights, i1 - i0, j1 - j0));
                // The cone: the tile's centre and the largest angle to a corner (the
                // angle to a direction of a lat-long rectangle narrower than pi in phi
                // is largest at a corner).
                let uv = |i: usize, j: usize| {
                    Vec2::new(i as f32 / w as f32 + half_texel, j as f32 / cells_v as f32)
                };
                let centre = uv_to_dir(Vec2::new(
                    (i0 + i1) as f32 / (2 * w) as f32 + half_texel,
                    (j0 + j1) as f32 / (2 * cells_v) as f32,
                ));
                let wide = (i1 - i0) * 4 > w;
                let cos_d = [(i0, j0), (i1, j0), (i0, j1), (i1, j1)]
                    .iter()
                    .map(|&(i, j)| centre.dot(uv_to_dir(uv(i, j))))
                    .fold(1.0f32, f32::min);
                // A little wider than measured, for rounding.
                let d = cos_d.clamp(-1.0, 1.0).acos() + 1e-3;
                let margin = if wide || d >= 0.5 * PI {
                    2.0
                } else {
                    1.0 - d.cos() + d.sin()
                };
                for (k, a) in tiles.axis.iter_mut().enumerate() {
                    a.push(centre[k]);
                }
                tiles.margin.push(margin);
            }
        }
        tiles
    }

    /// Number of tiles.
    #[inline]
    pub fn len(&self) -> usize {
        self.energy.len()
    }

    /// The tile's cell ranges: (columns, rows).
    #[inline]
    fn ranges(&self, t: usize) -> ((usize, usize), (usize, usize)) {
        let tu = self.col_edges.len() - 1;
        let (r, c) = (t / tu, t % tu);
        (
            (self.col_edges[c], self.col_edges[c + 1]),
            (self.row_edges[r], self.row_edges[r + 1]),
        )
    }

    /// Sample a point of the cell grid (u, v in [0, 1]) in tile `t`; returns it and its
    /// density over the grid's unit square (0 when the tile is black).
    #[inline]
    pub fn sample(&self, t: usize, u: Vec2) -> (Vec2, f32) {
        let ((i0, i1), (j0, j1)) = self.ranges(t);
        let (s, pdf) = self.dists[t].sample(u);
        let (w, h) = (self.cells.0 as f32, self.cells.1 as f32);
        let (tw, th) = ((i1 - i0) as f32, (j1 - j0) as f32);
        let grid = Vec2::new((i0 as f32 + s.x * tw) / w, (j0 as f32 + s.y * th) / h);
        (grid, pdf * (w / tw) * (h / th))
    }

    /// The tile holding grid point `grid` (u in [0, 1), v in [0, 1]), and the density of
    /// [`EnvTiles::sample`] for that tile there.
    #[inline]
    pub fn pdf(&self, grid: Vec2) -> (usize, f32) {
        let (w, h) = self.cells;
        let x = (grid.x * w as f32).clamp(0.0, w as f32);
        let y = (grid.y * h as f32).clamp(0.0, h as f32);
        let (i, j) = ((x as usize).min(w - 1), (y as usize).min(h - 1));
        let (c, r) = (run_of(&self.col_edges, i), run_of(&self.row_edges, j));
        let t = r * (self.col_edges.len() - 1) + c;
        let ((i0, i1), (j0, j1)) = self.ranges(t);
        let (tw, th) = ((i1 - i0) as f32, (j1 - j0) as f32);
        let s = Vec2::new(
            ((x - i0 as f32) / tw).clamp(0.0, 1.0),
            ((y - j0 as f32) / th).clamp(0.0, 1.0),
        );
        let pdf = if self.energy[t] > 0.0 {
            self.dists[t].pdf(s) * (w as f32 / tw) * (h as f32 / th)
        } else {
            0.0
        };
        (t, pdf)
    }

    /// Each tile's selection weight seen from normal `n` (map frame; zero: no side, the
    /// energy alone), times `scale`, written to `out` (which must hold [`EnvTiles::len`]).
    /// The same value as [`EnvTiles::weight`], to the bit.
    #[inline]
    pub fn importance(&self, n: Vec3, scale: f32, out: &mut [f32]) {
        let out = &mut out[..self.energy.len()];
        if n == Vec3::ZERO {
            for (o, &e) in out.iter_mut().zip(&self.energy) {
                *o = e * scale;
            }
            return;
        }
        // Slices zipped, without indices, so that the loop is vectorised.
        let [ax, ay, az] = &self.axis;
        let per_tile = ax
            .iter()
            .zip(ay)
            .zip(az)
            .zip(&self.margin)
            .zip(&self.energy);
        for (o, ((((&x, &y), &z), &m), &e)) in out.iter_mut().zip(per_tile) {
            *o = tile_weight(n, scale, x, y, z, m, e);
        }
    }

    /// Tile `t`'s selection weight seen from normal `n` (as [`EnvTiles::importance`]).
    #[inline]
    pub fn weight(&self, n: Vec3, scale: f32, t: usize) -> f32 {
        if n == Vec3::ZERO {
            return self.energy[t] * scale;
        }
        let [ax, ay, az] = &self.axis;
        tile_weight(
            n,
            scale,
            ax[t],
            ay[t],
            az[t],
            self.margin[t],
            self.energy[t],
        )
    }
}

/// A tile's weight: its energy times the bound of the cosine over its cone.
#[inline(always)]
fn tile_weight(n: Vec3, scale: f32, x: f32, y: f32, z: f32, margin: f32, energy: f32) -> f32 {
    let cos = n.x * x + n.y * y + n.z * z + margin;
    energy * scale * cos.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_split_evenly_and_runs_find_their_cells() {
        assert_eq!(edges(10, 4), vec![0, 2, 5, 7, 10]);
        let e = edges(127, 8);
        for c in 0..127 {
            let r = run_of(&e, c);
            assert!(e[r] <= c && c < e[r + 1], "{c} in run {r}");
        }
    }

    #[test]
    fn the_cone_bounds_every_direction_of_its_tile() {
        // A uniform 64 x 33 grid; for each tile, directions on a fine grid inside it make
        // an angle with a normal whose cosine never exceeds the bound.
        let (w, h) = (64usize, 32usize);
        let tiles = EnvTiles::new(&vec![1.0; w * h], w, h, 0.5 / w as f32);
        assert_eq!(tiles.len(), TILES_U * TILES_V);
        let normals = [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.5, 0.2).normalize(),
        ];
        for t in 0..tiles.len() {
            let axis = Vec3::new(tiles.axis[0][t], tiles.axis[1][t], tiles.axis[2][t]);
            for a in 0..=8 {
                for b in 0..=8 {
                    let (s, _) = tiles.sample(t, Vec2::new(a as f32 / 8.0, b as f32 / 8.0));
                    let d = uv_to_dir(s + Vec2::new(0.5 / w as f32, 0.0));
                    for n in normals {
                        let bound = n.dot(axis) + tiles.margin[t];
                        assert!(n.dot(d) <= bound + 1e-5, "tile {t}");
                    }
                }
            }
        }
    }

    #[test]
    fn energies_sum_to_the_sphere_for_unit_weights_times_mean_sin() {
        // Weights = mean sin theta of each row of cells: the energies are the solid
        // angle of each tile, 4 pi in all, and the tiles of one row are equal.
        let (w, h) = (32usize, 16usize);
        let mut weights = Vec::new();
        for j in 0..h {
            let (t0, t1) = (PI * j as f32 / h as f32, PI * (j + 1) as f32 / h as f32);
            let mean_sin = (t0.cos() - t1.cos()) / (t1 - t0);
            weights.extend(std::iter::repeat_n(mean_sin, w));
        }
        let tiles = EnvTiles::new(&weights, w, h, 0.5 / w as f32);
        let total: f32 = tiles.energy.iter().sum();
        assert!((total - 4.0 * PI).abs() < 1e-4, "{total}");
        // The first row of tiles spans theta in [0, pi / 8]: 2 pi (1 - cos(pi / 8)) / 16.
        let expect = 2.0 * PI * (1.0 - (PI / 8.0).cos()) / 16.0;
        assert!(
            (tiles.energy[3] - expect).abs() < 1e-5,
            "{}",
            tiles.energy[3]
        );
    }

    #[test]
    fn importance_is_zero_only_for_tiles_wholly_behind_the_normal() {
        let (w, h) = (64usize, 32usize);
        let tiles = EnvTiles::new(&vec![1.0; w * h], w, h, 0.5 / w as f32);
        let mut imp = vec![0.0; tiles.len()];
        tiles.importance(Vec3::Z, 1.0, &mut imp);
        // Rows of tiles 0..4 are above the horizon, 4..8 below: the first row below the
        // horizon touches it (its cone reaches the horizon) and the last is far below.
        for c in 0..TILES_U {
            assert!(imp[c] > 0.0 && imp[3 * TILES_U + c] > 0.0);
            assert_eq!(imp[7 * TILES_U + c], 0.0);
        }
        tiles.importance(Vec3::ZERO, 2.0, &mut imp);
        assert_eq!(imp[0], 2.0 * tiles.energy[0]);
    }
}
