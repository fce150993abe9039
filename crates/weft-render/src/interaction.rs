//! A ray's hit on a surface, with everything shading needs: the point and its error
//! bound, the geometric normal and the shading frame, the texture coordinates. The
//! interaction resolves its material into a [`Bsdf`] and spawns the rays that leave it,
//! offset by the point's error bound so they cannot re-hit the surface.

use glam::{Vec2, Vec3, Vec3A};
use weft_core::{Frame, Ray};

use crate::Rgb;
use crate::accel::Leaving;
use crate::differential::UvFootprint;
use crate::light::LightTarget;
use crate::material::{Bsdf, BsdfScratch, Material};
use crate::math::{offset_ray_origin, offset_ray_origin_to};
use crate::texture::{LocalGeometry, TextureContext};

/// The part of a shadow ray's length by which its far end must clear the plane of the
/// surface it leaves for the skip of that surface to be exact
/// ([`Interaction::shadow_ray`]): it covers the rounding of the signed distance (a few
/// ulps, 1e-7) and a stored normal off its triangle's true plane by up to about 1e-3
/// radians (a few ulps over the sine of the triangle's smallest angle: triangles with
/// angles under about 0.01 degrees are not covered). A shadow ray within it (its light
/// point nearly in the plane, or grazing it) tests the triangle.
const SIDE_MARGIN: f32 = 1.0 / 1024.0;

/// The origins of the rays that leave one hit, each side's computed when first asked for:
/// the offset depends on a ray's direction only through the side of the surface it leaves
/// to, and a hit's shadow ray and its next ray mostly leave to the same side (one offset
/// instead of two, bit for bit the same origin).
#[derive(Clone, Copy, Debug, Default)]
pub struct RayOrigins {
    front: Option<Vec3>,
    back: Option<Vec3>,
}

/// A ray's hit on a surface.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    /// Hit point.
    pub p: Vec3,
    /// Absolute error bound on `p`.
    pub p_error: Vec3,
    /// Geometric normal from the winding (front side).
    pub ng: Vec3,
    /// Shading frame: x = thread direction u, z = shading normal.
    pub frame: Frame,
    /// Texture coordinates.
    pub uv: Vec2,
    /// dp/du and dp/dv, world space, for bump maps: computed only on objects whose
    /// material reads them, both zero elsewhere.
    pub dp_duv: [Vec3; 2],
    /// Object index.
    pub object: u32,
    /// The scene triangle hit.
    pub prim: u32,
    /// The hit's barycentric weights of the triangle's second and third corners.
    pub bary: Vec2,
}

impl Interaction {
    /// Where textures are looked up at this point.
    #[inline]
    pub fn texture_context(&self) -> TextureContext {
        let mut ctx =
            TextureContext::new(self.uv, self.p, self.frame.z).on_triangle(self.prim, self.bary);
        if self.dp_duv != [Vec3::ZERO; 2] {
            ctx.local = LocalGeometry {
                dp_du: self.frame.to_local(self.dp_duv[0]),
                dp_dv: self.frame.to_local(self.dp_duv[1]),
                ng: self.frame.to_local(self.ng),
            };
        }
        ctx
    }

    /// The ray that carries on past this point along `ray`'s line, to the same end: for
    /// a ray that crosses the surface without meeting it (a mask's transparent part).
    /// It leaves the surface `from` (this point's hit) and comes with what its query may
    /// skip, as [`Interaction::continue_to`]'s.
    #[inline]
    pub fn continue_ray(&self, ray: &Ray, from: Leaving) -> (Ray, Leaving) {
        let end = ray.t_max.is_finite().then(|| ray.o + ray.d * ray.t_max);
        self.continue_to(ray.d, end, from)
    }

    /// The ray that leaves this point in direction `d` (to the side `d` points to) and
    /// goes to `end` (a segment, to `t = 1`) or, for `None`, on along `d` unbounded: a
    /// ray carried on through the surface to its original end. It comes with what its
    /// query may skip: `from` (the surface crossed here) for an unbounded ray, whose side
    /// is its direction's, and for a segment whose `end` lies on that side beyond the
    /// plane's uncertainty ([`Interaction::end_keeps_side`]); otherwise [`Leaving::NONE`].
    /// The crossing's side is the direction's, but a segment's end need not be on it: the
    /// end of a shadow ray whose light point lies within the crossed plane's error (a
    /// light touching a mask's plane) can lie on the near side or within rounding of the
    /// plane while the triangle test still finds the crossing before it, and the segment
    /// from the origin (offset to the far side) back to that end may cross the plane
    /// again, where the skip would hide the crossed triangle or its twin.
    #[inline]
    pub fn continue_to(&self, d: Vec3, end: Option<Vec3>, from: Leaving) -> (Ray, Leaving) {
        // The side as `offset_ray_origin` takes it.
        let back = Vec3A::from(d).dot(self.ng.into()) < 0.0;
        let o = offset_ray_origin_to(self.p, self.p_error, self.ng, back);
        match end {
            Some(end) => {
                let from = if self.end_keeps_side(end, back) {
                    from
                } else {
                    Leaving::NONE
                };
                let ray = Ray {
                    o,
                    d: end - o,
                    t_max: 1.0,
                };
                (ray, from)
            }
            None => (Ray::new(o, d), from),
        }
    }

    /// The BSDF of `material` here, seen from world direction `wo`, with the point's
    /// texture-space footprint from ray differentials (read by the woven cloth; `None`:
    /// no differentials); what it builds for `wo` goes into `scratch`.
    #[inline]
    pub fn bsdf_with_footprint<'a, 's>(
        &self,
        material: &'a Material,
        wo: Vec3,
        scratch: &'s mut BsdfScratch<'a>,
        footprint: Option<UvFootprint>,
    ) -> Bsdf<'a, 's> {
        // Made only where a model reads it (not for a constant diffuse).
        let ctx = || TextureContext {
            footprint,
            ..self.texture_context()
        };
        match material {
            Material::TwoSided(t) => {
                Bsdf::two_sided(&t.front, &t.back, ctx, self.frame, wo, scratch)
            }
            _ => Bsdf::new(material.bxdf(&ctx()), self.frame, wo, scratch),
        }
    }

    /// The albedo of `material` here, seen from world direction `wo` (the debug output).
    pub fn albedo(&self, material: &Material, wo: Vec3) -> Rgb {
        material
            .bxdf(&self.texture_context())
            .albedo(self.frame.to_local(wo))
    }

    /// A ray leaving this point in direction `d` (for the tests and the ray sets; the
    /// renderer keeps a hit's origins, [`Interaction::spawn_ray_from`]).
    #[cfg(any(test, feature = "ray-sets"))]
    #[inline]
    pub fn spawn_ray(&self, d: Vec3) -> Ray {
        self.spawn_ray_from(&mut RayOrigins::default(), d)
    }

    /// [`Interaction::spawn_ray`], its origin from (or kept in) `origins`, this point's.
    #[inline]
    pub fn spawn_ray_from(&self, origins: &mut RayOrigins, d: Vec3) -> Ray {
        Ray::new(self.ray_origin(origins, d), d)
    }

    /// Where a ray towards `w` leaves this point ([`offset_ray_origin`]), computed once
    /// per side of the surface in `origins`.
    #[inline]
    fn ray_origin(&self, origins: &mut RayOrigins, w: Vec3) -> Vec3 {
        let back = w.dot(self.ng) < 0.0;
        let side = if back {
            &mut origins.back
        } else {
            &mut origins.front
        };
        *side.get_or_insert_with(|| offset_ray_origin_to(self.p, self.p_error, self.ng, back))
    }

    /// The shadow ray from this point to a light sample's `target` in direction `wi`: to
    /// just short of a point on a light (both ends offset by their error bounds), or
    /// unbounded towards a light at infinity; its origin from (or kept in) `origins`,
    /// this point's. It leaves the surface `from` (this point's hit, or [`Leaving::NONE`]
    /// to skip nothing), and comes with what its query may skip: `from` when the
    /// segment's far end lies on its origin's side of the surface's plane, beyond the
    /// plane's uncertainty here ([`Interaction::end_keeps_side`]); otherwise
    /// [`Leaving::NONE`]. The origin's side
    /// is chosen by the light point, but the segment ends at that point moved off the
    /// light by its own error bound, and the hit point and the normal are not exact: a
    /// far end within that margin of the plane (a light touching a wall's plane) may lie
    /// across it, where the left triangle or its coplanar twin could be met and a skip
    /// would hide the hit. A bounce ray needs no such test: its side is its direction's.
    #[inline]
    pub fn shadow_ray(
        &self,
        origins: &mut RayOrigins,
        target: &LightTarget,
        wi: Vec3,
        from: Leaving,
    ) -> (Ray, Leaving) {
        match *target {
            LightTarget::Point { p, p_error, n } => {
                let to_light = p - self.p;
                let o = self.ray_origin(origins, to_light);
                let target = if n == Vec3::ZERO {
                    p
                } else {
                    offset_ray_origin(p, p_error, n, o - p)
                };
                let back = to_light.dot(self.ng) < 0.0;
                let from = if self.end_keeps_side(target, back) {
                    from
                } else {
                    Leaving::NONE
                };
                let ray = Ray {
                    o,
                    d: target - o,
                    t_max: 1.0 - 1e-4,
                };
                (ray, from)
            }
            LightTarget::Infinite => (self.spawn_ray_from(origins, wi), from),
        }
    }

    /// Whether `end` lies on the side `back` (as [`offset_ray_origin_to`]'s) of the plane
    /// of the surface hit here, farther from it than the plane can be from where `p` and
    /// `ng` put it: `|ng| . p_error` for the hit point (the distance the origin's offset
    /// moves), and [`SIDE_MARGIN`] of `|end - p| . |ng|` for the rounding of the signed
    /// distance and the stored normal's angle to the triangle's true plane. Then the
    /// whole segment from the origin (offset to that side) to `end` lies on that side and
    /// meets the plane nowhere, in real arithmetic: skipping the plane's triangles (the
    /// one left and its exactly coplanar twin) is exact. Both terms are bounded from
    /// above by sums of components (each `|ng_i| <= 1`, up to rounding the margin
    /// covers), which cost fewer instructions than the dot products.
    #[inline(always)]
    fn end_keeps_side(&self, end: Vec3, back: bool) -> bool {
        let (v, ng, e) = (end - self.p, self.ng, self.p_error);
        let s = v.x * ng.x + v.y * ng.y + v.z * ng.z;
        let s = if back { -s } else { s };
        let margin = (e.x + e.y + e.z) + SIDE_MARGIN * (v.x.abs() + v.y.abs() + v.z.abs());
        s > margin
    }

    /// This point as the target of a light sample (for the density of having sampled it).
    #[inline]
    pub fn as_light_target(&self) -> LightTarget {
        LightTarget::Point {
            p: self.p,
            p_error: self.p_error,
            n: self.ng,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use weft_core::Pcg32;

    /// Rays that share a hit's `RayOrigins` leave from the origin `offset_ray_origin`
    /// gives each of them on its own, bit for bit, whichever side is asked for first and
    /// for directions on the surface (the front, as `w.dot(n) < 0` is false).
    #[test]
    fn shared_origins_are_each_rays_own_offset() {
        let mut rng = Pcg32::new(3);
        let mut v =
            |s: f32| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * s - s / 2.0;
        for _ in 0..500 {
            let ng = v(2.0).normalize();
            let it = Interaction {
                p: v(20.0),
                p_error: v(1e-4).abs(),
                ng,
                frame: Frame::from_normal(ng),
                uv: Vec2::ZERO,
                dp_duv: [Vec3::ZERO; 2],
                object: 0,
                prim: 0,
                bary: Vec2::ZERO,
            };
            let on_surface = Frame::from_normal(ng).x;
            let dirs = [v(2.0), v(2.0), -ng, ng, on_surface, v(2.0)];
            let mut origins = RayOrigins::default();
            for d in dirs {
                let own = offset_ray_origin(it.p, it.p_error, it.ng, d);
                let shared = it.spawn_ray_from(&mut origins, d).o;
                assert_eq!(
                    own.to_array().map(f32::to_bits),
                    shared.to_array().map(f32::to_bits)
                );
                let target = LightTarget::Point {
                    p: it.p + d * 3.0,
                    p_error: Vec3::ZERO,
                    n: Vec3::ZERO,
                };
                let shadow = it.shadow_ray(&mut origins, &target, d, Leaving::NONE).0;
                let own = offset_ray_origin(it.p, it.p_error, it.ng, (it.p + d * 3.0) - it.p);
                assert_eq!(
                    own.to_array().map(f32::to_bits),
                    shadow.o.to_array().map(f32::to_bits)
                );
            }
        }
    }

    /// A wall (2 square) of two triangles (exactly coplanar: twins), placed by `xf`.
    fn wall(xf: glam::Affine3A) -> crate::scene::Scene {
        let mut b = crate::scene::SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::ONE));
        b.object(crate::mesh::Mesh::rectangle(2.0, 2.0).transformed(xf), m);
        b.build().unwrap()
    }

    /// The walls' placements of the random tests: at several tilts and distances from the
    /// world's origin (1 to 360).
    fn walls() -> [glam::Affine3A; 4] {
        [
            glam::Affine3A::from_translation(Vec3::new(0.0, 0.0, 100.0)),
            glam::Affine3A::from_translation(Vec3::new(0.2, -0.1, 1.7))
                * glam::Affine3A::from_rotation_x(0.7),
            glam::Affine3A::from_translation(Vec3::new(20.0, 60.0, 0.5))
                * glam::Affine3A::from_rotation_x(-0.4),
            glam::Affine3A::from_translation(Vec3::new(-300.0, 200.0, 50.0))
                * glam::Affine3A::from_rotation_y(-1.1)
                * glam::Affine3A::from_rotation_x(0.3),
        ]
    }

    /// The queries of `ray` skipping `from` and skipping nothing agree (the hit's
    /// triangle, `t` and barycentrics; occlusion).
    fn skip_is_exact(scene: &crate::scene::Scene, ray: &Ray, from: Leaving) -> bool {
        let key = |h: Option<crate::accel::TriHit>| {
            h.map(|h| (h.prim, h.instance, h.t.to_bits(), h.b.map(f32::to_bits)))
        };
        key(scene.intersect(ray, from)) == key(scene.intersect(ray, Leaving::NONE))
            && scene.occluded(ray, from) == scene.occluded(ray, Leaving::NONE)
    }

    /// By hand: a light panel leaning on a wall (2 wide, in the plane z = 100), its
    /// lower edge in the wall's plane, facing down towards it, seen from a point of the
    /// wall 1 to its left. The light point lies in the plane, so the shadow ray leaves
    /// to the front (about 4e-5 above the wall, the hit's error bound, large this far
    /// from the world's origin); its far end, moved off the light along the light's
    /// normal by the light point's error bound (3e-5, about pbrt's for a point at 100;
    /// towards the origin's side of the light), lands about 3e-5 behind the wall, and the
    /// segment crosses the wall's plane about half way, on the wall, steeply enough for
    /// the triangle test to prove the hit (near the origin, with error bounds of 1e-7,
    /// its bound on `t` rejects so grazing a crossing). Skipping the left triangle and
    /// its twin would hide that hit.
    #[test]
    fn a_shadow_ray_whose_end_crosses_the_left_plane_skips_nothing() {
        let scene = wall(glam::Affine3A::from_translation(Vec3::new(0.0, 0.0, 100.0)));
        let down = Ray::new(Vec3::new(-0.5, 0.0, 101.0), -Vec3::Z);
        let hit = scene.intersect(&down, Leaving::NONE).unwrap();
        let it = scene.interaction(&hit);
        let target = LightTarget::Point {
            p: Vec3::new(0.5, 0.0, 100.0),
            p_error: Vec3::splat(3e-5),
            n: Vec3::new(-1.0, 0.0, -1.0).normalize(),
        };
        let wi = (Vec3::new(0.5, 0.0, 100.0) - it.p).normalize();
        let mut origins = RayOrigins::default();
        let (ray, from) = it.shadow_ray(&mut origins, &target, wi, Leaving::hit(&hit));
        // The case is the one meant: the origin in front, the far end behind the wall,
        // the wall met without a skip and missed with the raw one.
        assert!(ray.o.z > 100.0 && (ray.o + ray.d).z < 100.0, "{ray:?}");
        assert!(scene.occluded(&ray, Leaving::NONE));
        assert!(!scene.occluded(&ray, Leaving::hit(&hit)));
        assert_eq!(from, Leaving::NONE);
        assert!(skip_is_exact(&scene, &ray, from));
    }

    /// Shadow rays from walls at several tilts and distances from the world's origin (1
    /// to 360) to light points 1e-3 to 3 away, at signed distances from the wall's plane
    /// of up to four of the hit's error bounds, 5e-3 or 0.5, with light normals in all
    /// directions (or none) and error bounds up to 4e-7 of the point's largest
    /// coordinate: whatever the query skips, it finds what the query skipping nothing
    /// finds. Some of these cases (29 of 12,800) are ones the skip alone gets wrong, and
    /// most shadow rays (10,350) keep their skip.
    #[test]
    fn shadow_rays_skip_the_left_surface_only_where_that_is_exact() {
        let mut rng = Pcg32::new(11);
        let mut u = move || rng.next_f32();
        let (mut wrong_raw, mut kept, mut cases) = (0, 0, 0);
        for xf in walls() {
            let scene = wall(xf);
            let n = xf.transform_vector3(Vec3::Z).normalize();
            let (tx, ty) = (xf.transform_vector3(Vec3::X), xf.transform_vector3(Vec3::Y));
            for _ in 0..400 {
                let on = |a: f32, b: f32| xf.transform_point3(Vec3::new(a, b, 0.0));
                let q = on(1.8 * u() - 0.9, 1.8 * u() - 0.9);
                let side = if u() < 0.5 { 1.0 } else { -1.0 };
                let Some(hit) = scene.intersect(&Ray::new(q + n * side, -n * side), Leaving::NONE)
                else {
                    continue;
                };
                let it = scene.interaction(&hit);
                let scale = it.p_error.length().max(1e-7);
                for _ in 0..8 {
                    let reach = 10f32.powf(-3.0 + 3.5 * u());
                    let along = (tx * (u() - 0.5) + ty * (u() - 0.5)).normalize() * reach;
                    let height = match (u() * 3.0) as u32 {
                        0 => (u() - 0.5) * 8.0 * scale,
                        1 => (u() - 0.5) * 1e-2,
                        _ => u() - 0.5,
                    };
                    let p = it.p + along + n * height;
                    let ln = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize_or(n);
                    let p_error = Vec3::new(u(), u(), u()) * (4e-7 * p.abs().max_element() * u());
                    let ln = if u() < 0.2 { Vec3::ZERO } else { ln };
                    let target = LightTarget::Point { p, p_error, n: ln };
                    let mut origins = RayOrigins::default();
                    let raw = Leaving::hit(&hit);
                    let (ray, from) = it.shadow_ray(&mut origins, &target, Vec3::ZERO, raw);
                    cases += 1;
                    assert!(
                        skip_is_exact(&scene, &ray, from),
                        "{xf:?} {ray:?} {target:?}"
                    );
                    wrong_raw += usize::from(!skip_is_exact(&scene, &ray, raw));
                    kept += usize::from(from == raw);
                }
            }
        }
        assert!(
            wrong_raw > 10,
            "{wrong_raw} cases the skip alone gets wrong"
        );
        assert!(kept > cases / 2, "{kept} of {cases} keep the skip");
    }

    /// By hand (a case the random test below found): a shadow ray to a light point
    /// within rounding of a mask's plane, the wall 360 from the world's origin (tilted,
    /// its hits' error bound about 1.5e-4), grazing it at a slope of about 1/3. The
    /// triangle test finds the wall at t = 0.991, just short of the end; the ray carried
    /// on through it leaves from the far side, one error bound off the plane, while the
    /// end lies within about 3e-6 of the plane through the hit point (closer than the
    /// plane's own uncertainty there): that segment, back towards the plane, is found
    /// by the query skipping nothing to meet the crossed triangle again (t = 0.964), and
    /// the skip would hide it.
    #[test]
    fn a_segment_carried_on_to_an_end_within_the_crossed_planes_error_skips_nothing() {
        let xf = walls()[3];
        let scene = wall(xf);
        let ray = Ray {
            o: Vec3::new(-300.74072, 198.2032, 47.318478),
            d: Vec3::new(0.41671753, 2.013565, 2.192772),
            t_max: 1.0 - 1e-4,
        };
        let hit = scene.intersect(&ray, Leaving::NONE).unwrap();
        let it = scene.interaction(&hit);
        let end = ray.o + ray.d * ray.t_max;
        // The case is the one meant: the end within the hit's error of its plane, the
        // crossed triangle met again without a skip and missed with the raw one.
        let bound = it.p_error.x + it.p_error.y + it.p_error.z;
        assert!((end - it.p).dot(it.ng).abs() < bound / 10.0, "{it:?}");
        let raw = Leaving::hit(&hit);
        let (next, from) = it.continue_ray(&ray, raw);
        let again = scene.intersect(&next, Leaving::NONE).unwrap();
        assert_eq!(Leaving::hit(&again), raw);
        assert!(scene.intersect(&next, raw).is_none());
        assert!(!scene.occluded(&next, raw));
        assert_eq!(from, Leaving::NONE);
        assert!(skip_is_exact(&scene, &next, from));
    }

    /// Segments from points on either side of walls at several tilts and distances from
    /// the world's origin, grazing (slopes down to 1e-4) or steep, 1e-3 to 3 long, to
    /// ends within four of a hit's error bounds of the wall's plane, within 5e-3, in it,
    /// or up to 0.5 off it, on either side: where a segment meets the wall, the ray
    /// carried on through it to the same end ([`Interaction::continue_ray`]) finds, with
    /// what it skips, what the query skipping nothing finds; so does the unbounded ray
    /// along the same line, which keeps its skip (its side is its direction's). Some of
    /// the segments that meet the wall (28 of 34,717) are ones the skip alone gets
    /// wrong, and 16,168 keep it.
    #[test]
    fn continued_segments_skip_the_crossed_surface_only_where_that_is_exact() {
        let mut rng = Pcg32::new(29);
        let mut u = move || rng.next_f32();
        let (mut wrong_raw, mut kept, mut cases) = (0, 0, 0);
        for xf in walls() {
            let scene = wall(xf);
            let n = xf.transform_vector3(Vec3::Z).normalize();
            let (tx, ty) = (xf.transform_vector3(Vec3::X), xf.transform_vector3(Vec3::Y));
            let on = |a: f32, b: f32| xf.transform_point3(Vec3::new(a, b, 0.0));
            // The error bound of a hit here (about the same all over the wall).
            let probe = Ray::new(on(0.0, 0.0) + n, -n);
            let probe = scene.interaction(&scene.intersect(&probe, Leaving::NONE).unwrap());
            let scale = probe.p_error.length().max(1e-7);
            for _ in 0..50000 {
                // The side the segment starts on, and its end's height on the other.
                let side = if u() < 0.5 { 1.0 } else { -1.0 };
                let height = match (u() * 4.0) as u32 {
                    0 => (u() - 0.5) * 8.0 * scale,
                    1 => (u() - 0.5) * 1e-2,
                    2 => 0.0,
                    _ => u() - 0.5,
                };
                let end = on(1.8 * u() - 0.9, 1.8 * u() - 0.9) - n * (side * height);
                let slope = 10f32.powf(-4.0 * u());
                let along = (tx * (u() - 0.5) + ty * (u() - 0.5)).normalize();
                let length = 10f32.powf(-3.0 + 3.5 * u());
                let o = end + (along + n * (side * slope)).normalize() * length;
                let t_max = if u() < 0.5 { 1.0 } else { 1.0 - 1e-4 };
                let unbounded = Ray::new(o, end - o);
                if let Some(hit) = scene.intersect(&unbounded, Leaving::NONE) {
                    let raw = Leaving::hit(&hit);
                    let (next, from) = scene.interaction(&hit).continue_ray(&unbounded, raw);
                    assert_eq!(from, raw);
                    assert!(skip_is_exact(&scene, &next, from), "{xf:?} {unbounded:?}");
                }
                let ray = Ray { t_max, ..unbounded };
                let Some(hit) = scene.intersect(&ray, Leaving::NONE) else {
                    continue;
                };
                let raw = Leaving::hit(&hit);
                let (next, from) = scene.interaction(&hit).continue_ray(&ray, raw);
                cases += 1;
                assert!(skip_is_exact(&scene, &next, from), "{xf:?} {ray:?}");
                wrong_raw += usize::from(!skip_is_exact(&scene, &next, raw));
                kept += usize::from(from == raw);
            }
        }
        eprintln!("{wrong_raw} wrong raw, {kept} kept of {cases}");
        assert!(
            wrong_raw > 10,
            "{wrong_raw} cases the skip alone gets wrong"
        );
        assert!(kept > cases / 3, "{kept} of {cases} keep the skip");
    }
}
