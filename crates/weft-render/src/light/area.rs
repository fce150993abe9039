//! Area lights: the triangles of an emissive object, sampled uniformly by area and
//! converted to solid angle at the reference point.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use weft_core::sample_uniform_triangle;

use super::{LightSample, LightTarget};
use crate::Rgb;
use crate::distribution::Distribution1D;
use crate::math::{gamma, luminance};

/// Emission attached to an object: it becomes an area light.
#[derive(Clone, Copy, Debug)]
pub struct Emission {
    /// Emitted radiance.
    pub radiance: Rgb,
    /// Emit from both sides (otherwise only the front, where the winding's normal points).
    pub two_sided: bool,
}

/// An area light: the triangles of one emissive object, sampled uniformly by area.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// World-space triangles.
    pub triangles: Vec<[Vec3; 3]>,
    /// Global triangle index of `triangles[0]` (the object's triangles are contiguous).
    pub first_prim: u32,
    /// Unit geometric normal of each of `triangles` (from its winding; zero for a
    /// degenerate one), computed once here rather than at every sample.
    pub normals: Vec<Vec3>,
    /// Area distribution over `triangles`.
    pub dist: Distribution1D,
    /// Total area.
    pub area: f32,
    /// Emission.
    pub emission: Emission,
    /// What a sample reads of each triangle, in one record ([`Sampled`]).
    sampled: Vec<Sampled>,
    /// Whether the radiance is zero (no sample carries light).
    black: bool,
}

/// One triangle of an area light as [`AreaLight::sample_li`] reads it: its corners, its
/// normal and its cell of the area distribution (where the cell starts in the cdf and
/// its probability, the same `f32`s as `dist`'s), together so that a sample makes one
/// bounds-checked access instead of four, and finds its cell without a binary search.
#[derive(Clone, Copy, Debug)]
struct Sampled {
    corners: [Vec3; 3],
    normal: Vec3,
    cdf_start: f32,
    p: f32,
}

/// Up to this many triangles an area light finds a sample's cell by counting the cells
/// that start at or below it; above, by `dist`'s binary search.
const LINEAR_PICK: usize = 8;

impl AreaLight {
    /// Build from world triangles starting at global index `first_prim`.
    pub fn new(triangles: Vec<[Vec3; 3]>, first_prim: u32, emission: Emission) -> AreaLight {
        let areas: Vec<f32> = triangles.iter().map(tri_area).collect();
        let area = areas.iter().map(|&a| a as f64).sum::<f64>() as f32;
        let normals: Vec<Vec3> = triangles.iter().map(tri_normal).collect();
        let dist = Distribution1D::new(&areas);
        let sampled = triangles
            .iter()
            .zip(&normals)
            .enumerate()
            .map(|(i, (&corners, &normal))| Sampled {
                corners,
                normal,
                cdf_start: dist.cdf[i],
                p: dist.discrete_pdf(i),
            })
            .collect();
        AreaLight {
            black: emission.radiance == Rgb::ZERO,
            normals,
            dist,
            triangles,
            first_prim,
            area,
            emission,
            sampled,
        }
    }

    /// The triangle `u` picks and `u` remapped within its cell: what
    /// `dist.sample_discrete(u)` gives, value for value. `Distribution1D::find` takes the
    /// last cell whose cdf start is at or below `u` (and cell 0 for a `u` below every
    /// start, or NaN); the cdf starts at 0 and never decreases, so for a light of few
    /// triangles that is the number of cells after the first that start at or below
    /// `u`.
    #[inline(always)]
    fn pick(&self, u: f32) -> Option<(&Sampled, f32)> {
        let i = if self.sampled.len() <= LINEAR_PICK {
            self.sampled
                .iter()
                .skip(1)
                .map(|s| usize::from(s.cdf_start <= u))
                .sum()
        } else {
            self.dist.sample_discrete(u).0
        };
        let s = self.sampled.get(i)?;
        let rem = if s.p > 0.0 {
            ((u - s.cdf_start) / s.p).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.0
        };
        Some((s, rem))
    }

    /// Emitted radiance leaving a point with geometric normal `n` in direction `w`.
    #[inline]
    pub fn l(&self, n: Vec3, w: Vec3) -> Rgb {
        if self.emission.two_sided || n.dot(w) > 0.0 {
            self.emission.radiance
        } else {
            Rgb::ZERO
        }
    }

    /// Solid-angle pdf at reference point `p` of sampling the light point `pl` with
    /// geometric normal `nl`.
    #[inline]
    pub fn pdf(&self, p: Vec3, pl: Vec3, nl: Vec3) -> f32 {
        let d = pl - p;
        let dist2 = d.length_squared();
        let cos = nl.dot(d).abs() / dist2.sqrt();
        if cos == 0.0 || self.area == 0.0 {
            return 0.0;
        }
        dist2 / (cos * self.area)
    }

    /// Sample a point of the light as seen from reference point `p`.
    #[inline]
    pub(crate) fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        self.sample_li_inline(p, u)
    }

    /// [`AreaLight::sample_li`], always inlined (for the light sampler's path of one
    /// light).
    #[inline(always)]
    pub(crate) fn sample_li_inline(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        let (s, rem) = self.pick(u.x)?;
        let t = &s.corners;
        let (b0, b1) = sample_uniform_triangle(Vec2::new(rem, u.y));
        let b2 = 1.0 - b0 - b1;
        let pl = t[0] * b0 + t[1] * b1 + t[2] * b2;
        let p_error = gamma(6) * ((t[0] * b0).abs() + (t[1] * b1).abs() + (t[2] * b2).abs());
        let nl = s.normal;
        let d = pl - p;
        let dist2 = d.length_squared();
        if dist2 == 0.0 {
            return None;
        }
        let wi = d / dist2.sqrt();
        // `l(nl, -wi)` is zero exactly when the point is behind a one-sided light or the
        // radiance is zero (tested once, at build).
        if self.black || !(self.emission.two_sided || nl.dot(-wi) > 0.0) {
            return None;
        }
        let pdf = self.pdf(p, pl, nl);
        // Positive and finite (`is_finite` cost a classification of the bits here).
        if !(pdf > 0.0 && pdf < f32::INFINITY) {
            return None;
        }
        Some(LightSample {
            li: self.emission.radiance,
            wi,
            pdf,
            delta: false,
            target: LightTarget::Point {
                p: pl,
                p_error,
                n: nl,
            },
        })
    }

    /// Emitted power (luminance, W).
    pub fn power(&self) -> f32 {
        let sides = if self.emission.two_sided { 2.0 } else { 1.0 };
        PI * sides * self.area * luminance(self.emission.radiance)
    }
}

/// The unit normal of `t` by its winding, zero when degenerate.
#[inline]
fn tri_normal(t: &[Vec3; 3]) -> Vec3 {
    (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero()
}

#[inline]
fn tri_area(t: &[Vec3; 3]) -> f32 {
    0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `AreaLight::pick` gives the triangle and remapped number
    /// `Distribution1D::sample_discrete` gives, bit for bit: for lights of 1, 2, 3 and 8
    /// triangles (counted) and of 9 (searched), with triangles of equal, unequal and zero
    /// area (cells that start where the one before starts), at every cell's start and
    /// the floats beside it, 0, just below 1, 1, a negative number, NaN and random ones.
    #[test]
    fn pick_is_the_distributions_sample() {
        let tri = |x: f32, a: f32| {
            [
                Vec3::new(x, 0.0, 0.0),
                Vec3::new(x + a, 0.0, 0.0),
                Vec3::new(x, 1.0, 0.0),
            ]
        };
        let lights: Vec<Vec<f32>> = vec![
            vec![1.0],
            vec![0.5, 0.5],
            vec![1.0, 0.0, 2.0],
            vec![0.0, 1.0, 0.3, 0.3, 0.0, 5.0, 1e-6, 2.0],
            vec![1.0, 2.0, 0.0, 3.0, 0.5, 0.5, 0.1, 4.0, 1.0],
        ];
        let mut x = 0x1234_5678u32;
        for sizes in lights {
            let tris: Vec<_> = sizes
                .iter()
                .enumerate()
                .map(|(i, &a)| tri(3.0 * i as f32, a))
                .collect();
            let light = AreaLight::new(
                tris,
                0,
                Emission {
                    radiance: Rgb::ONE,
                    two_sided: true,
                },
            );
            let mut us = vec![0.0, -0.0, 1.0 - f32::EPSILON / 2.0, 1.0, -0.25, f32::NAN];
            for &c in &light.dist.cdf {
                us.extend([
                    c,
                    f32::from_bits(c.to_bits().saturating_sub(1)),
                    f32::from_bits(c.to_bits() + 1),
                ]);
            }
            for _ in 0..2000 {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                us.push((x >> 8) as f32 / (1u32 << 24) as f32);
            }
            for u in us {
                let (i, _, rem) = light.dist.sample_discrete(u);
                let (s, got) = light.pick(u).expect("a light with triangles picks one");
                assert_eq!(s.corners, light.triangles[i], "{sizes:?} {u}");
                assert_eq!(got.to_bits(), rem.to_bits(), "{sizes:?} {u}");
            }
        }
    }

    #[test]
    fn samples_carry_their_triangle_normal_and_the_solid_angle_pdf() {
        // Two unit right triangles facing +z (counter-clockwise seen from above) and one
        // facing -z, area 1.5 in all; seen from (0.3, 0.2, 2) only the +z ones emit
        // towards the point (one-sided). Normals and pdf by hand: n = (0, 0, 1),
        // pdf = dist^2 / (cos * area) with cos = 2 / dist.
        let up = |x: f32| {
            [
                Vec3::new(x, 0.0, 0.0),
                Vec3::new(x + 1.0, 0.0, 0.0),
                Vec3::new(x, 1.0, 0.0),
            ]
        };
        let down = [
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
        ];
        let light = AreaLight::new(
            vec![up(0.0), down, up(-2.0)],
            0,
            Emission {
                radiance: Rgb::ONE,
                two_sided: false,
            },
        );
        assert_eq!(light.normals, vec![Vec3::Z, -Vec3::Z, Vec3::Z]);
        let p = Vec3::new(0.3, 0.2, 2.0);
        let (mut front, mut back) = (0, 0);
        for i in 0..64 {
            for j in 0..8 {
                let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 8.0);
                let Some(s) = light.sample_li(p, u) else {
                    back += 1;
                    continue;
                };
                front += 1;
                let LightTarget::Point { p: pl, n, .. } = s.target else {
                    panic!("an area light sample is a point");
                };
                assert_eq!(n, Vec3::Z);
                assert!(pl.z == 0.0 && pl.x <= 1.0);
                let dist = (pl - p).length();
                let want = dist * dist / (2.0 / dist * 1.5);
                assert!((s.pdf - want).abs() <= 1e-5 * want, "{} {want}", s.pdf);
            }
        }
        // A third of the area faces away: a third of the samples are dropped.
        assert!(
            front > 0 && (back as f32 - 512.0 / 3.0).abs() < 20.0,
            "{front} {back}"
        );
    }
}
