//! Area lights: the triangles of an emissive object, sampled uniformly by area over all
//! of them and converted to solid angle at the shading point, or, at points within
//! [`AreaLight::solid_angle_radii`] radii of the light (none by default: it did not pay
//! on the benchmark), for a light of at most [`SOLID_ANGLE_MAX_TRIANGLES`] triangles (a
//! rectangle is two), by solid angle as pbrt-v4 samples a triangle: a triangle picked in proportion
//! to the solid angle it subtends there (zero when a one-sided one faces away), then a
//! direction uniform in that solid angle (`spherical.rs`), warped by the cosine at the
//! receiver towards the triangle's vertices when the point's BSDF only reflects. A
//! triangle whose solid angle is below [`MIN_SPHERICAL`] or above [`MAX_SPHERICAL`] is
//! sampled uniformly by area instead (still picked by its solid angle).

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use weft_core::sample_uniform_triangle;

use super::spherical::{self, ONE_MINUS_EPSILON};
use super::{LightSample, LightTarget};
use crate::Rgb;
use crate::distribution::Distribution1D;
use crate::math::{gamma, luminance};

/// Lights of at most this many triangles are sampled by solid angle (every shading
/// point weighs each of them); lights of more, by area.
pub const SOLID_ANGLE_MAX_TRIANGLES: usize = 8;

/// Below this solid angle (sr) a triangle is sampled by area (pbrt-v4's bound): the
/// spherical triangle is too thin for f32, and area sampling nearly as good.
pub const MIN_SPHERICAL: f32 = 3e-4;

/// Above this solid angle (sr) too: the triangle nearly fills the hemisphere, where the
/// spherical construction degenerates (pbrt-v4's bound).
pub const MAX_SPHERICAL: f32 = 6.22;

/// The default of [`AreaLight::solid_angle_radii`]: 0, never by solid angle. On the
/// benchmark's Cornell box solid-angle sampling lowers the relative MSE per sample by
/// 1.3% from within 3 radii (instructions +2.4%), 4.5% within 5 (+20%) and 5.1% everywhere
/// (+46%): time to equal quality is worse at every reach (`docs/performance.md`).
pub const SOLID_ANGLE_RADII: f32 = 0.0;

/// Whether a triangle of solid angle `omega` is sampled by solid angle.
#[inline]
fn by_solid_angle(omega: f32) -> bool {
    (MIN_SPHERICAL..=MAX_SPHERICAL).contains(&omega)
}

/// Emission attached to an object: it becomes an area light.
#[derive(Clone, Copy, Debug)]
pub struct Emission {
    /// Emitted radiance.
    pub radiance: Rgb,
    /// Emit from both sides (otherwise only the front, where the winding's normal points).
    pub two_sided: bool,
}

/// An area light: the triangles of one emissive object.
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
    /// Centre of a sphere bounding the triangles (their vertices' box's centre).
    pub centre: Vec3,
    /// Radius of that sphere.
    pub radius: f32,
    /// Points within this many radii of `centre` sample the light by solid angle (when
    /// it has at most [`SOLID_ANGLE_MAX_TRIANGLES`] triangles); [`SOLID_ANGLE_RADII`]
    /// unless set.
    pub solid_angle_radii: f32,
    /// Emission.
    pub emission: Emission,
}

impl AreaLight {
    /// Build from world triangles starting at global index `first_prim`.
    pub fn new(triangles: Vec<[Vec3; 3]>, first_prim: u32, emission: Emission) -> AreaLight {
        let areas: Vec<f32> = triangles.iter().map(tri_area).collect();
        let area = areas.iter().map(|&a| a as f64).sum::<f64>() as f32;
        let (lo, hi) = triangles.iter().flatten().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        );
        let centre = if triangles.is_empty() {
            Vec3::ZERO
        } else {
            (lo + hi) / 2.0
        };
        let radius = triangles
            .iter()
            .flatten()
            .map(|v| v.distance(centre))
            .fold(0.0f32, f32::max);
        AreaLight {
            normals: triangles.iter().map(tri_normal).collect(),
            dist: Distribution1D::new(&areas),
            triangles,
            first_prim,
            area,
            centre,
            radius,
            solid_angle_radii: SOLID_ANGLE_RADII,
            emission,
        }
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

    /// Solid-angle pdf at reference point `p`, whose BSDF reflects to the side of `n`
    /// (zero: to both), of sampling the light point `pl` with geometric normal `nl`.
    #[inline]
    pub fn pdf(&self, p: Vec3, n: Vec3, pl: Vec3, nl: Vec3) -> f32 {
        if !self.by_solid_angle_at(p) {
            return self.area_pdf(p, pl, nl, self.area);
        }
        let mut omega = [0.0f32; SOLID_ANGLE_MAX_TRIANGLES];
        let total = self.solid_angles(p, &mut omega);
        if !(total > 0.0 && total.is_finite()) {
            return 0.0;
        }
        let i = self.triangle_at(pl);
        if omega[i] == 0.0 {
            return 0.0;
        }
        let t = &self.triangles[i];
        if by_solid_angle(omega[i]) {
            let warp = if n == Vec3::ZERO {
                1.0
            } else {
                let w = (pl - p).normalize_or_zero();
                let weights = spherical::warp_weights(t, p, n);
                spherical::bilinear_pdf(spherical::invert(t, p, w), weights)
            };
            warp / total
        } else {
            omega[i] / total * self.area_pdf(p, pl, nl, tri_area(t))
        }
    }

    /// Whether the light is sampled by solid angle at `p`: when it has few triangles and
    /// `p` is within [`AreaLight::solid_angle_radii`] radii of its bounding sphere's
    /// centre (farther, the area density in solid angle varies little over the light,
    /// and area sampling costs a fraction).
    #[inline]
    fn by_solid_angle_at(&self, p: Vec3) -> bool {
        // The default first, in one comparison: off costs the area sampling nothing.
        if self.solid_angle_radii <= 0.0 {
            return false;
        }
        let near = self.solid_angle_radii * self.radius;
        self.triangles.len() <= SOLID_ANGLE_MAX_TRIANGLES
            && (p - self.centre).length_squared() < near * near
    }

    /// The solid-angle pdf at `p` of `pl` (normal `nl`) on a surface of area `area`
    /// sampled uniformly.
    #[inline]
    fn area_pdf(&self, p: Vec3, pl: Vec3, nl: Vec3, area: f32) -> f32 {
        let d = pl - p;
        let dist2 = d.length_squared();
        let cos = nl.dot(d).abs() / dist2.sqrt();
        if cos == 0.0 || area == 0.0 {
            return 0.0;
        }
        dist2 / (cos * area)
    }

    /// Each triangle's solid angle at `p` into `out`, zero for one facing away from `p`
    /// when the light is one-sided; returns their sum. Only for lights of at most
    /// [`SOLID_ANGLE_MAX_TRIANGLES`] triangles.
    #[inline]
    fn solid_angles(&self, p: Vec3, out: &mut [f32; SOLID_ANGLE_MAX_TRIANGLES]) -> f32 {
        let mut total = 0.0f32;
        for (o, t) in out.iter_mut().zip(&self.triangles) {
            let (omega, front) = spherical::solid_angle(t, p);
            *o = if self.emission.two_sided || front {
                omega
            } else {
                0.0
            };
            total += *o;
        }
        total
    }

    /// The triangle a point of the light's surface lies on: the nearest, by the distance
    /// to its plane plus how far outside its edges the point is (on a shared edge either
    /// will do).
    #[inline]
    pub(super) fn triangle_at(&self, pl: Vec3) -> usize {
        let mut best = (0, f32::INFINITY);
        for (i, t) in self.triangles.iter().enumerate() {
            let (e1, e2, v) = (t[1] - t[0], t[2] - t[0], pl - t[0]);
            let (d00, d01, d11) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
            let (d20, d21) = (v.dot(e1), v.dot(e2));
            let denom = d00 * d11 - d01 * d01;
            if denom.is_nan() || denom <= 0.0 {
                continue;
            }
            let b1 = (d11 * d20 - d01 * d21) / denom;
            let b2 = (d00 * d21 - d01 * d20) / denom;
            let outside = (-(1.0 - b1 - b2).min(b1).min(b2)).max(0.0) * d00.max(d11).sqrt();
            let score = self.normals[i].dot(v).abs() + outside;
            if score < best.1 {
                best = (i, score);
            }
        }
        best.0
    }

    /// Sample a point of the light as seen from reference point `p`, whose BSDF
    /// reflects to the side of `n` (zero: to both): by solid angle for a light of few
    /// triangles (a triangle picked by its solid angle, then a direction in it warped
    /// by the cosine at `p`), by area otherwise or where a triangle's solid angle is
    /// too small or too large for the spherical sampling.
    #[inline]
    pub(crate) fn sample_li(&self, p: Vec3, n: Vec3, u: Vec2) -> Option<LightSample> {
        if !self.by_solid_angle_at(p) {
            let (i, _, rem) = self.dist.sample_discrete(u.x);
            let (b0, b1) = sample_uniform_triangle(Vec2::new(rem, u.y));
            return self.sample_at(p, i, [b0, b1, 1.0 - b0 - b1], |pl, nl| {
                self.area_pdf(p, pl, nl, self.area)
            });
        }
        let mut omega = [0.0f32; SOLID_ANGLE_MAX_TRIANGLES];
        let total = self.solid_angles(p, &mut omega);
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        // The triangle where the running sum passes u.x * total (the last lit one should
        // rounding leave it short), and u.x rescaled within it.
        let target = u.x * total;
        let (mut before, mut pick) = (0.0f32, None);
        for (i, &o) in omega[..self.triangles.len()].iter().enumerate() {
            if o > 0.0 {
                pick = Some((i, before));
                if before + o > target {
                    break;
                }
                before += o;
            }
        }
        let (i, before) = pick?;
        let ux = ((target - before) / omega[i]).clamp(0.0, ONE_MINUS_EPSILON);
        let t = &self.triangles[i];
        if by_solid_angle(omega[i]) {
            let (u, warp) = if n == Vec3::ZERO {
                (Vec2::new(ux, u.y), 1.0)
            } else {
                let weights = spherical::warp_weights(t, p, n);
                let u = spherical::sample_bilinear(Vec2::new(ux, u.y), weights);
                (u, spherical::bilinear_pdf(u, weights))
            };
            let b = spherical::sample(t, p, u)?;
            self.sample_at(p, i, b, |_, _| warp / total)
        } else {
            let (b0, b1) = sample_uniform_triangle(Vec2::new(ux, u.y));
            let share = omega[i] / total;
            self.sample_at(p, i, [b0, b1, 1.0 - b0 - b1], |pl, nl| {
                share * self.area_pdf(p, pl, nl, tri_area(t))
            })
        }
    }

    /// The light sample at barycentrics `b` of triangle `i` seen from `p`, with the
    /// solid-angle density `pdf(point, normal)`.
    #[inline]
    fn sample_at(
        &self,
        p: Vec3,
        i: usize,
        b: [f32; 3],
        pdf: impl FnOnce(Vec3, Vec3) -> f32,
    ) -> Option<LightSample> {
        let t = &self.triangles[i];
        let pl = t[0] * b[0] + t[1] * b[1] + t[2] * b[2];
        let p_error = gamma(6) * ((t[0] * b[0]).abs() + (t[1] * b[1]).abs() + (t[2] * b[2]).abs());
        let nl = self.normals[i];
        let d = pl - p;
        let dist2 = d.length_squared();
        if dist2 == 0.0 {
            return None;
        }
        let wi = d / dist2.sqrt();
        let li = self.l(nl, -wi);
        if li == Rgb::ZERO {
            return None;
        }
        let pdf = pdf(pl, nl);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(LightSample {
            li,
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

    /// Two unit right triangles facing +z (counter-clockwise seen from above) and one
    /// facing -z, area 1.5 in all, then `pad` degenerate ones (no area, never sampled
    /// by area).
    fn light(pad: usize) -> AreaLight {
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
        let mut tris = vec![up(0.0), down, up(-2.0)];
        tris.extend(std::iter::repeat_n([Vec3::splat(9.0); 3], pad));
        AreaLight::new(
            tris,
            0,
            Emission {
                radiance: Rgb::ONE,
                two_sided: false,
            },
        )
    }

    #[test]
    fn a_light_of_many_triangles_is_sampled_by_area() {
        // Seen from (0.3, 0.2, 2) only the +z triangles emit towards the point
        // (one-sided). Normals and pdf by hand: n = (0, 0, 1), pdf = dist^2 / (cos *
        // area) with cos = 2 / dist.
        let light = light(SOLID_ANGLE_MAX_TRIANGLES);
        assert_eq!(light.normals[..3], [Vec3::Z, -Vec3::Z, Vec3::Z]);
        let p = Vec3::new(0.3, 0.2, 2.0);
        let (mut front, mut back) = (0, 0);
        for i in 0..64 {
            for j in 0..8 {
                let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 8.0);
                let Some(s) = light.sample_li(p, Vec3::NEG_Z, u) else {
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

    #[test]
    fn a_light_of_few_triangles_never_samples_one_facing_away() {
        // The same three triangles by solid angle: none lands on the one facing away,
        // and without a receiver normal the density is one over the solid angle of the
        // two facing the point, whichever of them the sample is on.
        let mut light = light(0);
        light.solid_angle_radii = f32::INFINITY;
        let p = Vec3::new(0.3, 0.2, 2.0);
        let omega = spherical::solid_angle(&light.triangles[0], p).0
            + spherical::solid_angle(&light.triangles[2], p).0;
        for i in 0..64 {
            for j in 0..8 {
                let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 8.0);
                let s = light.sample_li(p, Vec3::ZERO, u).expect("a front triangle");
                let LightTarget::Point { p: pl, n, .. } = s.target else {
                    panic!("an area light sample is a point");
                };
                assert_eq!(n, Vec3::Z);
                assert!(pl.z.abs() < 1e-6 && pl.x <= 1.0, "{pl}");
                assert!((s.pdf * omega - 1.0).abs() < 1e-4, "{} {omega}", s.pdf);
                let again = light.pdf(p, Vec3::ZERO, pl, n);
                assert!((again * omega - 1.0).abs() < 1e-4, "{again} {omega}");
            }
        }
    }
}
