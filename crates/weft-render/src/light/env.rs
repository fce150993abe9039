//! Environment maps: equirectangular images around the scene, interpolated bilinearly and
//! importance-sampled exactly by that bilinear blend.
//!
//! Image column = azimuth phi (atan2(y, x)) over [0, 2 pi), image row = polar angle theta
//! from +z over [0, pi] (the top row is the zenith), after the light's rotation. As in
//! Mitsuba 3's `envmap`, the texel centres of a `w x h` image sit at u = (x + 1/2) / w
//! (columns wrap around) and theta = pi y / (h - 1) (the first and last rows lie on the
//! poles); radiance between them is the bilinear blend of the four surrounding texels.
//!
//! Sampling (`env_cells.rs`): each cell between four texel centres is picked by the
//! integral of its luminance's bilinear blend (the mean of its corners) times the mean of
//! sin(theta) over the cell, then a point in it by the blend itself (its marginal in v and
//! conditional in u inverted exactly), so radiance over density is nearly constant across
//! a cell, also across the edge of a small bright sun; the pdf is exactly that density.
//! Mitsuba 3 samples the blend of luminance times sin(theta) at the texel rows instead;
//! both keep the blend's shape within a cell.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use super::atan2::atan2;
use super::env_cells::{CellPicker, EnvCells};
use super::env_tiles::EnvTiles;
use super::{LightSample, LightTarget};
use crate::Rgb;
use crate::math::luminance;
use crate::texture::ImageTexture;

/// An equirectangular environment map.
#[derive(Clone, Debug)]
pub struct EnvMap {
    /// The image (linear RGB).
    pub image: Arc<ImageTexture>,
    /// Rotation from the map's frame to the world.
    pub rotation: Mat3,
    /// Radiance scale.
    pub scale: f32,
    /// The sampling cells, boxed so that a `Light` stays small.
    sampling: Box<Sampling>,
    integral: f32,
}

/// How an environment map is sampled.
#[derive(Clone, Debug)]
struct Sampling {
    cells: EnvCells,
    /// All cells, for a sample of the whole map.
    whole: CellPicker,
    /// The same cells in tiles, for selection at a shading point (`env_tiles.rs`).
    tiles: EnvTiles,
}

/// Why an environment map cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EnvMapError {
    /// The image has no pixels, or fewer or more than width x height.
    #[error("the environment image is {width}x{height} but has {pixels} pixels")]
    Size {
        /// Width.
        width: usize,
        /// Height.
        height: usize,
        /// Pixel count.
        pixels: usize,
    },
    /// A texel is negative or not finite (NaN or infinite).
    #[error(
        "texel ({x}, {y}) of the environment image is {value}: expected finite and non-negative"
    )]
    Texel {
        /// Column.
        x: usize,
        /// Row (0 at the top).
        y: usize,
        /// The texel's value, as text.
        value: String,
    },
    /// The scale is negative or not finite.
    #[error("the environment map's scale is {0}: expected finite and non-negative")]
    Scale(f32),
}

impl EnvMap {
    /// An environment map from an image, a rotation (map to world) and a scale.
    pub fn new(
        image: Arc<ImageTexture>,
        rotation: Mat3,
        scale: f32,
    ) -> Result<EnvMap, EnvMapError> {
        let (w, h) = (image.width, image.height);
        if w == 0 || h == 0 || image.pixels.len() != w * h {
            return Err(EnvMapError::Size {
                width: w,
                height: h,
                pixels: image.pixels.len(),
            });
        }
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(EnvMapError::Scale(scale));
        }
        if let Some(k) = image
            .pixels
            .iter()
            .position(|p| !p.is_finite() || p.min_element() < 0.0)
        {
            let p = image.pixels[k];
            return Err(EnvMapError::Texel {
                x: k % w,
                y: k / w,
                value: format!("({}, {}, {})", p.x, p.y, p.z),
            });
        }
        let lum: Vec<f32> = image
            .pixels
            .iter()
            .map(|&p| luminance(p).max(0.0))
            .collect();
        let cells = EnvCells::new(lum, w, h);
        let (cw, ch) = cells.size();
        let whole = CellPicker::new(&cells, (0, cw), (0, ch));
        // The weights are the blend's mean times the mean sin(theta), and a cell spans
        // 2 pi / w in phi and pi / cells_v in theta: their sum times that is the integral
        // of the luminance over the sphere.
        let integral = whole.total() * 2.0 * std::f64::consts::PI.powi(2) / (cw * ch) as f64;
        let tiles = EnvTiles::new(&cells, 0.5 / w as f32);
        Ok(EnvMap {
            image,
            rotation,
            scale,
            sampling: Box::new(Sampling {
                cells,
                whole,
                tiles,
            }),
            integral: integral as f32,
        })
    }

    /// Offset in u from the sampling grid to the map's uv: half a texel.
    #[inline]
    fn half_texel(&self) -> f32 {
        0.5 / self.image.width as f32
    }

    /// Bilinear lookup at map uv (u wraps, v in [0, 1]), unscaled.
    #[inline]
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        let (w, h) = (self.image.width, self.image.height);
        let x = uv.x * w as f32 - 0.5;
        let x0f = x.floor();
        let fx = x - x0f;
        let x0 = (x0f as i64).rem_euclid(w as i64) as usize;
        let x1 = (x0 + 1) % w;
        let (y0, y1, fy) = if h == 1 {
            (0, 0, 0.0)
        } else {
            let y = (uv.y * (h - 1) as f32).clamp(0.0, (h - 1) as f32);
            let y0 = (y as usize).min(h - 2);
            (y0, y0 + 1, y - y0 as f32)
        };
        let p = &self.image.pixels;
        // a + (b - a) t: exactly a when a == b, so a constant map stays constant.
        let lerp = |a: Rgb, b: Rgb, t: f32| a + (b - a) * t;
        let top = lerp(p[y0 * w + x0], p[y0 * w + x1], fx);
        let bottom = lerp(p[y1 * w + x0], p[y1 * w + x1], fx);
        lerp(top, bottom, fy)
    }

    /// Radiance arriving from world direction `w` (unit).
    #[inline]
    pub fn le(&self, w: Vec3) -> Rgb {
        let d = self.rotation.transpose() * w;
        self.lookup(dir_to_uv_closed(d).0) * self.scale
    }

    /// The world direction of grid point `grid` (the cell grid: u half a texel before
    /// the map's), its map uv and the solid-angle density over the grid's density
    /// (1 / (2 pi^2 sin theta)); `None` on a pole.
    #[inline]
    fn grid_to_world(&self, grid: Vec2) -> Option<(Vec3, Vec2, f32)> {
        let mut uv = grid;
        uv.x += self.half_texel();
        if uv.x >= 1.0 {
            uv.x -= 1.0;
        }
        let theta = uv.y * PI;
        let (sin_theta, cos_theta) = theta.sin_cos();
        if sin_theta <= 0.0 {
            return None;
        }
        let (sin_phi, cos_phi) = (uv.x * TAU).sin_cos();
        let d = Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta);
        Some((self.rotation * d, uv, 1.0 / (2.0 * PI * PI * sin_theta)))
    }

    /// The grid point of world direction `w` (unit) and the solid-angle density over the
    /// grid's density (0 on a pole).
    #[inline]
    fn world_to_grid(&self, w: Vec3) -> (Vec2, f32) {
        let d = self.rotation.transpose() * w;
        let (uv, sin_theta) = dir_to_uv_closed(d);
        let mut grid = Vec2::new(uv.x - self.half_texel(), uv.y);
        if grid.x < 0.0 {
            grid.x += 1.0;
        }
        let jacobian = if sin_theta > 0.0 {
            1.0 / (2.0 * PI * PI * sin_theta)
        } else {
            0.0
        };
        (grid, jacobian)
    }

    /// A sample of `picker`'s cells: the incident light, its direction and solid-angle
    /// density.
    #[inline]
    fn sample_cells(&self, picker: &CellPicker, u: Vec2) -> Option<LightSample> {
        let (grid, pdf_grid) = picker.sample(&self.sampling.cells, u)?;
        let (wi, uv, jacobian) = self.grid_to_world(grid)?;
        Some(LightSample {
            li: self.lookup(uv) * self.scale,
            wi,
            pdf: pdf_grid * jacobian,
            delta: false,
            target: LightTarget::Infinite,
        })
    }

    /// Sample a world direction; returns (direction, solid-angle pdf).
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let ls = self.sample_cells(&self.sampling.whole, u)?;
        Some((ls.wi, ls.pdf))
    }

    /// Solid-angle pdf of sampling world direction `w`.
    #[inline]
    pub fn pdf(&self, w: Vec3) -> f32 {
        let (grid, jacobian) = self.world_to_grid(w);
        let cells = &self.sampling.cells;
        let (i, j, local) = cells.locate(grid);
        self.sampling.whole.pdf(cells, i, j, local) * jacobian
    }

    /// Integral of luminance over the sphere (for power estimates).
    pub fn integral_luminance(&self) -> f32 {
        self.integral * self.scale
    }

    /// Sample a direction of incident light (the same from every reference point).
    #[inline]
    pub(crate) fn sample_li(&self, u: Vec2) -> Option<LightSample> {
        self.sample_cells(&self.sampling.whole, u)
    }
}

impl EnvMap {
    /// Number of tiles (selection at a point picks one, then a direction in it).
    #[inline]
    pub(crate) fn tile_count(&self) -> usize {
        self.sampling.tiles.len()
    }

    /// Each tile's energy (unscaled; proportional to its share of the map's sampling).
    #[inline]
    pub(crate) fn tile_energies(&self) -> &[f32] {
        &self.sampling.tiles.energy
    }

    /// The bin of normals holding world normal `n` (zero: the bin of no normal), by
    /// which tiles are weighed at a point whose BSDF reflects to the side of `n`.
    #[inline]
    pub(crate) fn tile_bin(&self, n: Vec3) -> usize {
        if n == Vec3::ZERO {
            self.sampling.tiles.bin(n)
        } else {
            self.sampling.tiles.bin(self.rotation.transpose() * n)
        }
    }

    /// Tile `t`'s selection weight in bin `b`.
    #[inline]
    pub(crate) fn bin_weight(&self, b: usize, t: usize) -> f32 {
        self.sampling.tiles.bin_weight(b, t) * self.scale
    }

    /// The sum of the tiles' selection weights in bin `b`.
    #[inline]
    pub(crate) fn bin_total(&self, b: usize) -> f32 {
        self.sampling.tiles.bin_total(b) * self.scale
    }

    /// The sum of bin `b`'s weights of the tiles before tile `t`: where tile `t`'s part
    /// of the running sum starts.
    #[inline]
    pub(crate) fn bin_before(&self, b: usize, t: usize) -> f32 {
        self.sampling.tiles.bin_before(b, t) * self.scale
    }

    /// The tile of bin `b` where the running sum of weights passes `target`.
    #[inline]
    pub(crate) fn bin_pick(&self, b: usize, target: f32) -> usize {
        self.sampling.tiles.bin_pick(b, target / self.scale)
    }

    /// Sample a direction of incident light in tile `t`; the pdf is that of the tile's
    /// own distribution (solid angle).
    #[inline]
    pub(crate) fn sample_tile(&self, t: usize, u: Vec2) -> Option<LightSample> {
        self.sample_cells(self.sampling.tiles.picker(t), u)
    }

    /// The tile holding world direction `w`, and the solid-angle density of
    /// [`EnvMap::sample_tile`] for that tile there.
    #[inline]
    pub(crate) fn tile_pdf(&self, w: Vec3) -> (usize, f32) {
        let (grid, jacobian) = self.world_to_grid(w);
        let cells = &self.sampling.cells;
        let (i, j, local) = cells.locate(grid);
        let t = self.sampling.tiles.tile_of(i, j);
        let pdf = self.sampling.tiles.picker(t).pdf(cells, i, j, local);
        (t, pdf * jacobian)
    }
}

/// Map-frame direction to equirectangular uv in [0, 1)^2.
#[inline]
pub fn dir_to_uv(d: Vec3) -> Vec2 {
    dir_to_uv_closed(d).0.min(Vec2::splat(1.0 - f32::EPSILON))
}

/// Map-frame direction to uv with v in [0, 1] (the south pole is v = 1 exactly, where
/// the bilinear lookup must give the last row), and sqrt(x^2 + y^2) (sin theta for a
/// unit direction).
#[inline]
fn dir_to_uv_closed(d: Vec3) -> (Vec2, f32) {
    // atan2 rather than acos: acos loses precision near the poles. Ours, not libm's: the
    // same bits on every processor (`atan2.rs`).
    let r = (d.x * d.x + d.y * d.y).sqrt();
    let theta = atan2(r, d.z);
    let mut phi = atan2(d.y, d.x);
    if phi < 0.0 {
        phi += TAU;
    }
    (Vec2::new(phi / TAU, (theta / PI).min(1.0)), r)
}

/// Equirectangular uv to map-frame direction.
#[inline]
pub fn uv_to_dir(uv: Vec2) -> Vec3 {
    let theta = uv.y * PI;
    let phi = uv.x * TAU;
    let st = theta.sin();
    Vec3::new(st * phi.cos(), st * phi.sin(), theta.cos())
}

#[cfg(test)]
mod tests {
    use super::*;
    use weft_core::sample_uniform_sphere;

    #[test]
    fn uv_roundtrip() {
        for &uv in &[
            Vec2::new(0.1, 0.3),
            Vec2::new(0.9, 0.7),
            Vec2::new(0.5, 0.5),
        ] {
            let d = uv_to_dir(uv);
            assert!((dir_to_uv(d) - uv).length() < 1e-5);
        }
    }

    #[test]
    fn env_pdf_matches_sample_and_integrates_to_one() {
        let img = ImageTexture {
            width: 8,
            height: 4,
            pixels: (0..32).map(|i| Rgb::splat(1.0 + i as f32)).collect(),
        };
        let e = EnvMap::new(Arc::new(img), Mat3::from_rotation_z(0.3), 1.0).unwrap();
        let empty = ImageTexture {
            width: 0,
            height: 0,
            pixels: vec![],
        };
        assert!(EnvMap::new(Arc::new(empty), Mat3::IDENTITY, 1.0).is_err());
        let (d, pdf) = e.sample(Vec2::new(0.3, 0.6)).unwrap();
        assert!((e.pdf(d) - pdf).abs() < 1e-3 * pdf);
        // Monte Carlo integral of the pdf over the sphere.
        let mut s = crate::rng::SampleStream::new(0, 0, 0, 0);
        let n = 200_000;
        let sum: f64 = (0..n)
            .map(|_| e.pdf(sample_uniform_sphere(s.next_2d())) as f64 * 4.0 * std::f64::consts::PI)
            .sum();
        assert!((sum / n as f64 - 1.0).abs() < 0.01, "{}", sum / n as f64);
    }

    fn image(width: usize, height: usize, f: impl Fn(usize, usize) -> Rgb) -> Arc<ImageTexture> {
        let pixels = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Arc::new(ImageTexture {
            width,
            height,
            pixels,
        })
    }

    /// A black `width` x `height` map with texel `lit` at radiance 1, as an env map.
    fn one_lit(width: usize, height: usize, lit: (usize, usize)) -> EnvMap {
        let map = image(width, height, |x, y| {
            if (x, y) == lit { Rgb::ONE } else { Rgb::ZERO }
        });
        EnvMap::new(map, Mat3::IDENTITY, 1.0).unwrap()
    }

    #[test]
    fn a_constant_map_gives_exactly_its_constant() {
        let c = Rgb::new(0.37, 1.3, 2.9);
        let e = EnvMap::new(image(7, 5, |_, _| c), Mat3::from_rotation_x(0.7), 1.0).unwrap();
        let mut s = crate::rng::SampleStream::new(0, 0, 0, 0);
        for _ in 0..10_000 {
            let w = sample_uniform_sphere(s.next_2d());
            assert_eq!(e.le(w), c, "{w}");
        }
        for w in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
            assert_eq!(e.le(w), c, "{w}");
        }
        // The power is the constant's luminance over the whole sphere.
        let expect = luminance(c) * 4.0 * PI;
        assert!((e.integral_luminance() - expect).abs() < 1e-5 * expect);
    }

    #[test]
    fn bilinear_lookup_between_two_texels() {
        // 4 columns, 3 rows: texel centres at u = 1/8, 3/8, 5/8, 7/8 and theta = 0, pi/2,
        // pi. Column 1 of the middle row is 2, column 2 is 6, the rest 1.
        let e = EnvMap::new(
            image(4, 3, |x, y| match (x, y) {
                (1, 1) => Rgb::splat(2.0),
                (2, 1) => Rgb::splat(6.0),
                _ => Rgb::ONE,
            }),
            Mat3::IDENTITY,
            1.0,
        )
        .unwrap();
        // On the equator, a quarter of the way from u = 3/8 to 5/8 (u = 7/16, so phi =
        // 7 pi / 8): 2 + (6 - 2) / 4 = 3.
        let phi = 7.0 * PI / 8.0;
        let w = Vec3::new(phi.cos(), phi.sin(), 0.0);
        assert!((e.le(w).x - 3.0).abs() < 1e-5, "{}", e.le(w).x);
        // Same u, a quarter of the way from the equator to the zenith (theta = 3 pi / 8):
        // 3 * 3/4 + 1 * 1/4 = 2.5.
        let theta = 3.0 * PI / 8.0;
        let w = Vec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        assert!((e.le(w).x - 2.5).abs() < 1e-5, "{}", e.le(w).x);
        // Across the seam: u = 0 is halfway between columns 3 and 0, both 1.
        assert!((e.le(Vec3::X).x - 1.0).abs() < 1e-6);
        // The zenith is the top row.
        assert_eq!(e.le(Vec3::Z), Rgb::ONE);
    }

    #[test]
    fn non_finite_or_negative_texels_and_scales_are_refused_by_name() {
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -1.0] {
            let map = image(5, 3, |x, y| {
                if (x, y) == (3, 1) {
                    Rgb::new(1.0, bad, 0.5)
                } else {
                    Rgb::ONE
                }
            });
            let err = EnvMap::new(map, Mat3::IDENTITY, 1.0).unwrap_err();
            let text = err.to_string();
            assert!(
                matches!(err, EnvMapError::Texel { x: 3, y: 1, .. }),
                "{text}"
            );
            assert!(
                text.contains("texel (3, 1)") && text.contains(&format!("{bad}")),
                "{text}"
            );
        }
        for bad in [f32::NAN, f32::INFINITY, -0.5] {
            let err = EnvMap::new(image(2, 2, |_, _| Rgb::ONE), Mat3::IDENTITY, bad).unwrap_err();
            assert!(matches!(err, EnvMapError::Scale(_)), "{err}");
        }
    }

    #[test]
    fn one_lit_corner_of_a_two_by_two_map_has_the_closed_form_solid_angle_density() {
        // Texel (1, 0) of a 2 x 2 map lit (luminance 1), the rest black: one row of two
        // cells between the poles (see `env_cells.rs`), density 4 f over the grid with
        // f = x (1 - y) in cell 0 and (1 - x)(1 - y) in cell 1, and 1 / (2 pi^2 sin theta)
        // from the grid to solid angle. The direction of grid point (x, y) is at u = x / 2
        // + 1/4 (half a texel), theta = pi y.
        let e = one_lit(2, 2, (1, 0));
        let dir = |g: Vec2| uv_to_dir(Vec2::new(g.x + 0.25, g.y));
        for (g, f) in [
            (Vec2::new(0.25, 0.5), 0.5 * 0.5),
            (Vec2::new(0.4, 0.3), 0.8 * 0.7),
            (Vec2::new(0.6, 0.2), 0.8 * 0.8),
            (Vec2::new(0.9, 0.7), 0.2 * 0.3),
        ] {
            let sin_theta = (PI * g.y).sin();
            let expect = 4.0 * f / (2.0 * PI * PI * sin_theta);
            let p = e.pdf(dir(g));
            assert!((p - expect).abs() < 1e-4 * expect, "{g}: {p} vs {expect}");
            // The radiance is the same blend: the luminance over the density is
            // 2 pi^2 sin(theta) / 4 there.
            assert!((e.le(dir(g)).x - f).abs() < 1e-5, "{g}");
        }
    }

    #[test]
    fn a_constant_map_samples_its_constant_with_its_solid_angle_density() {
        // Luminance c everywhere: the density is mean_sin(row) / (4 pi sin theta), so
        // radiance over density is 4 pi c up to sin theta's variation within a row.
        let c = Rgb::new(0.37, 1.3, 2.9);
        let (w, h) = (16usize, 9usize);
        // (No rotation: near a pole, a rotated direction's sin theta has too few bits.)
        let e = EnvMap::new(image(w, h, |_, _| c), Mat3::IDENTITY, 1.0).unwrap();
        let mut s = crate::rng::SampleStream::new(2, 0, 0, 0);
        for _ in 0..10_000 {
            let Some(ls) = e.sample_li(s.next_2d()) else {
                panic!("a lit map gave no sample")
            };
            assert_eq!(ls.li, c);
            let d = ls.wi.as_dvec3();
            let theta = (d.x.hypot(d.y)).atan2(d.z) as f32;
            let j = ((theta / PI * (h - 1) as f32) as usize).min(h - 2);
            let (t0, t1) = (PI * j as f32 / 8.0, PI * (j + 1) as f32 / 8.0);
            let mean_sin = (t0.cos() - t1.cos()) / (t1 - t0);
            let expect = mean_sin / (4.0 * PI * theta.sin());
            assert!(
                (ls.pdf - expect).abs() < 2e-3 * expect,
                "{} vs {expect}",
                ls.pdf
            );
            assert!((e.pdf(ls.wi) - ls.pdf).abs() < 2e-3 * ls.pdf);
        }
    }

    #[test]
    fn black_cells_are_never_sampled_and_have_no_density() {
        // A black band, black rows at the poles, a bright texel, black columns.
        let map = image(24, 14, |x, y| {
            if y == 8 || y <= 1 || y >= 12 || x == 5 || x == 6 {
                Rgb::ZERO
            } else if (x, y) == (17, 3) {
                Rgb::splat(50.0)
            } else {
                Rgb::new(0.2, 1.0, 0.1) * (1.0 + ((x * 3 + y) % 5) as f32)
            }
        });
        let e = EnvMap::new(map, Mat3::from_rotation_z(0.2), 1.0).unwrap();
        let mut s = crate::rng::SampleStream::new(4, 0, 0, 0);
        for _ in 0..20_000 {
            if let Some(ls) = e.sample_li(s.next_2d()) {
                assert!(ls.li.x > 0.0 && ls.pdf > 0.0, "{}", ls.wi);
            }
            let w = sample_uniform_sphere(s.next_2d());
            assert_eq!(e.le(w).x > 0.0, e.pdf(w) > 0.0, "{w}");
        }
        for t in 0..e.tile_count() {
            for k in 0..50 {
                let u = Vec2::new((k % 7) as f32 / 7.0 + 0.01, (k / 7) as f32 / 7.5 + 0.01);
                if let Some(ls) = e.sample_tile(t, u) {
                    assert!(ls.li.x > 0.0 && ls.pdf > 0.0, "tile {t}");
                    assert_eq!(e.tile_pdf(ls.wi).0, t);
                }
            }
        }
    }

    #[test]
    fn every_cell_where_the_blend_is_lit_can_be_sampled() {
        // One bright texel in a black map: the four cells around it have pdf > 0.
        let e = one_lit(8, 5, (3, 2));
        let mut s = crate::rng::SampleStream::new(1, 0, 0, 0);
        for _ in 0..20_000 {
            let w = sample_uniform_sphere(s.next_2d());
            if e.le(w).x > 0.0 {
                assert!(e.pdf(w) > 0.0, "{w}");
            }
        }
    }
}
