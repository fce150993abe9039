//! An environment map cut into tiles of directions, each a light of its own for light
//! selection at a shading point (`sampler.rs`): a tile below the point's horizon, or
//! behind the side a BSDF reflects to, is never picked, and a tile holding a small bright
//! sun gets its share of the samples by the light it gives the point rather than by its
//! share of the whole map's power.
//!
//! The tiles are rectangles of the map's sampling cells (the cells between four texel
//! centres of `env.rs`): `TILES_U` columns of cells in azimuth by `TILES_V` rows in the
//! polar angle (fewer for a smaller map). Each tile picks its cells by the same weights as
//! the whole map and samples the chosen cell by its bilinear blend (`env_cells.rs`), so a
//! direction sampled in tile `t` has the density of the map's sampling restricted to `t`.
//! For selection, each tile has the integral of its cell weights over solid angle (the
//! luminance it holds, up to the variation of sin theta within a cell) and a cone of
//! directions (its centre and the largest angle to a corner). Normals are binned the same
//! way (`BINS`, in the map's frame, plus a bin for no normal); a table holds, per bin and
//! tile, the tile's energy times the largest cosine between a normal of the bin and a
//! direction of the tile (from the angle between the two cones' axes less both
//! half-angles), and its running sums over the tiles, so a point finds its bin and picks
//! a tile by one binary search.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use super::env::{dir_to_uv, uv_to_dir};
use super::env_cells::{CellPicker, EnvCells};

/// Tiles in azimuth (22.5 degrees each).
pub const TILES_U: usize = 16;
/// Tiles in the polar angle (22.5 degrees each).
pub const TILES_V: usize = 8;
/// Bins of normals in azimuth and in the polar angle (22.5 degrees each), the map's frame.
const BINS: (usize, usize) = (16, 8);
// A point keeps its bin in a byte (`sampler.rs`): the bins and the bin of no normal.
const _: () = assert!(BINS.0 * BINS.1 < u8::MAX as usize);

/// The tiles of one map, in its frame.
#[derive(Clone, Debug)]
pub struct EnvTiles {
    /// The first cell column of each tile column, then the cell count (`tiles_u + 1`).
    col_edges: Vec<usize>,
    /// The first cell row of each tile row, then the cell count (`tiles_v + 1`).
    row_edges: Vec<usize>,
    /// Per tile (row-major, v then u): the picker of its cells.
    pickers: Vec<CellPicker>,
    /// Per tile: the integral over solid angle of its cell weights (unscaled luminance).
    pub(crate) energy: Vec<f32>,
    /// Per tile: the cone's axis (map frame) and half-angle.
    cones: Vec<(Vec3, f32)>,
    /// Per bin of normals (`BINS`, then one for no normal) and tile: the tile's weight,
    /// its energy times the largest cosine between a normal of the bin and a direction
    /// of the tile (`bin * len + tile`).
    bin_weight: Vec<f32>,
    /// The same, summed over the tiles up to and including each.
    bin_sum: Vec<f32>,
}

/// The cone around a lat-long rectangle's centre: (axis, half-angle), from its corners
/// in uv (the angle to a direction of a rectangle narrower than pi in phi is largest at
/// a corner); a half-angle of pi when it is wider than a quarter turn.
fn cone(u: (f32, f32), v: (f32, f32)) -> (Vec3, f32) {
    let centre = uv_to_dir(Vec2::new(0.5 * (u.0 + u.1), 0.5 * (v.0 + v.1)));
    if u.1 - u.0 > 0.25 {
        return (centre, PI);
    }
    let cos_d = [(u.0, v.0), (u.1, v.0), (u.0, v.1), (u.1, v.1)]
        .iter()
        .map(|&(a, b)| centre.dot(uv_to_dir(Vec2::new(a, b))))
        .fold(1.0f32, f32::min);
    // A little wider than measured, for rounding.
    (centre, cos_d.clamp(-1.0, 1.0).acos() + 1e-3)
}

/// The largest cosine between directions of two cones, at least 0.
fn cone_bound(a: (Vec3, f32), b: (Vec3, f32)) -> f32 {
    let gap = a.0.dot(b.0).clamp(-1.0, 1.0).acos() - a.1 - b.1;
    if gap <= 0.0 {
        1.0
    } else if gap >= 0.5 * PI {
        0.0
    } else {
        gap.cos()
    }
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
    /// The tiles of `cells`; `half_texel` is the offset in u from the cell grid to the
    /// map's uv.
    pub fn new(cells: &EnvCells, half_texel: f32) -> EnvTiles {
        let (w, cells_v) = cells.size();
        let (tu, tv) = (TILES_U.min(w), TILES_V.min(cells_v));
        let (col_edges, row_edges) = (edges(w, tu), edges(cells_v, tv));
        // Solid angle per unit weight: a cell spans 2 pi / w in phi and pi / cells_v in
        // theta, and its weight already holds the mean sin theta.
        let per_weight = 2.0 * std::f64::consts::PI.powi(2) / (w * cells_v) as f64;
        let mut tiles = EnvTiles {
            col_edges,
            row_edges,
            pickers: Vec::with_capacity(tu * tv),
            energy: Vec::with_capacity(tu * tv),
            cones: Vec::with_capacity(tu * tv),
            bin_weight: Vec::new(),
            bin_sum: Vec::new(),
        };
        for r in 0..tv {
            let (j0, j1) = (tiles.row_edges[r], tiles.row_edges[r + 1]);
            for c in 0..tu {
                let (i0, i1) = (tiles.col_edges[c], tiles.col_edges[c + 1]);
                let picker = CellPicker::new(cells, (i0, i1), (j0, j1));
                tiles.energy.push((picker.total() * per_weight) as f32);
                tiles.pickers.push(picker);
                let u = |i: usize| i as f32 / w as f32 + half_texel;
                let v = |j: usize| j as f32 / cells_v as f32;
                tiles.cones.push(cone((u(i0), u(i1)), (v(j0), v(j1))));
            }
        }
        // Per bin of normals, each tile's weight and their running sum.
        let (bu, bv) = BINS;
        for b in 0..=bu * bv {
            let bin = (b < bu * bv).then(|| {
                let (i, j) = ((b % bu) as f32, (b / bu) as f32);
                let (bu, bv) = (bu as f32, bv as f32);
                cone((i / bu, (i + 1.0) / bu), (j / bv, (j + 1.0) / bv))
            });
            let mut sum = 0.0f32;
            for (t, &e) in tiles.energy.iter().enumerate() {
                let bound = bin.map_or(1.0, |c| cone_bound(c, tiles.cones[t]));
                let weight = e * bound;
                sum += weight;
                tiles.bin_weight.push(weight);
                tiles.bin_sum.push(sum);
            }
        }
        tiles
    }

    /// The bin of map-frame normal `n` (zero: the bin of no normal, the energies alone).
    #[inline]
    pub fn bin(&self, n: Vec3) -> usize {
        let (bu, bv) = BINS;
        if n == Vec3::ZERO {
            return bu * bv;
        }
        let uv = dir_to_uv(n);
        let i = ((uv.x * bu as f32) as usize).min(bu - 1);
        let j = ((uv.y * bv as f32) as usize).min(bv - 1);
        j * bu + i
    }

    /// Tile `t`'s selection weight in bin `b` (unscaled).
    #[inline]
    pub fn bin_weight(&self, b: usize, t: usize) -> f32 {
        self.bin_weight[b * self.len() + t]
    }

    /// The sum of the tiles' weights in bin `b` (unscaled).
    #[inline]
    pub fn bin_total(&self, b: usize) -> f32 {
        self.bin_sum[(b + 1) * self.len() - 1]
    }

    /// The sum of bin `b`'s weights of the tiles before tile `t` (unscaled).
    #[inline]
    pub fn bin_before(&self, b: usize, t: usize) -> f32 {
        if t == 0 {
            0.0
        } else {
            self.bin_sum[b * self.len() + t - 1]
        }
    }

    /// The tile of bin `b` where the running sum of weights passes `target` (the last
    /// one of weight above zero, should rounding leave it short).
    #[inline]
    pub fn bin_pick(&self, b: usize, target: f32) -> usize {
        let n = self.len();
        let sums = &self.bin_sum[b * n..(b + 1) * n];
        let mut t = sums.partition_point(|&s| s <= target).min(n - 1);
        while t > 0 && self.bin_weight(b, t) == 0.0 {
            t -= 1;
        }
        t
    }

    /// Number of tiles.
    #[inline]
    pub fn len(&self) -> usize {
        self.energy.len()
    }

    /// Tile `t`'s picker of cells.
    #[inline]
    pub fn picker(&self, t: usize) -> &CellPicker {
        &self.pickers[t]
    }

    /// The tile holding cell `(i, j)`.
    #[inline]
    pub fn tile_of(&self, i: usize, j: usize) -> usize {
        let (c, r) = (run_of(&self.col_edges, i), run_of(&self.row_edges, j));
        r * (self.col_edges.len() - 1) + c
    }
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

    /// The cells of a map of constant luminance 1 with `w x h` cells (`h + 1` rows).
    fn constant(w: usize, h: usize) -> EnvCells {
        EnvCells::new(vec![1.0; w * (h + 1)], w, h + 1)
    }

    #[test]
    fn a_bins_weight_bounds_the_cosine_of_its_normals_and_the_tiles_directions() {
        // A constant map of 64 x 32 cells (the energies are the tiles' solid angles): for
        // normals on a grid inside each bin and directions on a grid inside each tile,
        // energy * cos never exceeds the bin's weight of the tile.
        let (w, h) = (64usize, 32usize);
        let cells = constant(w, h);
        let tiles = EnvTiles::new(&cells, 0.5 / w as f32);
        assert_eq!(tiles.len(), TILES_U * TILES_V);
        let (bu, bv) = BINS;
        for b in 0..bu * bv {
            for (a, c) in [(0.1, 0.1), (0.9, 0.2), (0.5, 0.5), (0.2, 0.95)] {
                let (i, j) = ((b % bu) as f32, (b / bu) as f32);
                let n = uv_to_dir(Vec2::new((i + a) / bu as f32, (j + c) / bv as f32));
                assert_eq!(tiles.bin(n), b);
                for t in 0..tiles.len() {
                    let bound = tiles.bin_weight(b, t) / tiles.energy[t];
                    for k in 0..=4 {
                        for l in 0..=4 {
                            let u = Vec2::new(k as f32 / 4.0, l as f32 / 4.0);
                            let (s, _) = tiles.picker(t).sample(&cells, u).unwrap();
                            let d = uv_to_dir(s + Vec2::new(0.5 / w as f32, 0.0));
                            assert!(n.dot(d) <= bound + 1e-5, "bin {b}, tile {t}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn energies_of_a_constant_map_are_the_tiles_solid_angles() {
        // Luminance 1 everywhere: a cell's weight is its mean sin theta, the energies
        // are the solid angle of each tile, 4 pi in all, and the tiles of one row are
        // equal.
        let (w, h) = (32usize, 16usize);
        let tiles = EnvTiles::new(&constant(w, h), 0.5 / w as f32);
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
    fn an_upward_normal_weighs_no_tile_far_below_its_horizon_and_picks_by_the_sums() {
        let (w, h) = (64usize, 32usize);
        let tiles = EnvTiles::new(&constant(w, h), 0.5 / w as f32);
        let b = tiles.bin(Vec3::new(0.01, 0.02, 1.0).normalize());
        // Rows of tiles 0..4 are above the horizon, 4..8 below: the first rows below it
        // touch the bin's cone, the last is far below.
        for c in 0..TILES_U {
            assert_eq!(tiles.bin_weight(b, c), tiles.energy[c]);
            assert!(tiles.bin_weight(b, 3 * TILES_U + c) > 0.0);
            assert_eq!(tiles.bin_weight(b, 7 * TILES_U + c), 0.0);
        }
        // No normal: the energies.
        let none = tiles.bin(Vec3::ZERO);
        assert_eq!(tiles.bin_weight(none, 5), tiles.energy[5]);
        // Picks: the tile where the running sum passes the target, never a black one.
        let total = tiles.bin_total(b);
        assert_eq!(tiles.bin_pick(b, 0.0), 0);
        let first = tiles.bin_weight(b, 0);
        assert_eq!(tiles.bin_pick(b, 0.5 * first), 0);
        assert_eq!(tiles.bin_pick(b, 1.5 * first), 1);
        let last = tiles.bin_pick(b, 2.0 * total);
        assert!(tiles.bin_weight(b, last) > 0.0 && last < 7 * TILES_U);
    }
}
