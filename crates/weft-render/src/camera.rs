//! Cameras: perspective (pinhole or thin lens) and orthographic. Film coordinates run from
//! (0, 0) at the top left of the image to (width, height) at the bottom right.

use glam::{Vec2, Vec3};

use weft_core::{Ray, sample_disk_concentric};

/// The kind of projection.
#[derive(Clone, Copy, Debug)]
pub enum Projection {
    /// Perspective with a vertical field of view; a thin lens when `lens_radius > 0`.
    Perspective {
        /// Vertical field of view, radians.
        fov_y: f32,
        /// Radius of the lens aperture (0 = pinhole).
        lens_radius: f32,
        /// Distance of the plane in focus.
        focus_distance: f32,
    },
    /// Orthographic with the given visible height (scene units).
    Orthographic {
        /// Height of the visible region.
        height: f32,
    },
}

/// The image as a window of a larger film: Mitsuba's film crop and perspective principal
/// point shift. Camera rays are those of the whole film, through the film point under
/// each image point. Both fields are in units of the image's size, so the window is the
/// same whatever resolution the image is rendered at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmWindow {
    /// The film's size over the image's, per axis (1 when the image is the whole film).
    pub scale: Vec2,
    /// The film point under the image's top left corner (x right, y down).
    pub offset: Vec2,
}

/// A camera placed with look-at.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    /// Position.
    pub origin: Vec3,
    /// Unit right vector.
    pub right: Vec3,
    /// Unit up vector (orthogonal to `forward`).
    pub up: Vec3,
    /// Unit viewing direction.
    pub forward: Vec3,
    /// Projection.
    pub projection: Projection,
    /// Clipping distances `(near, far)` along `forward`: camera rays start at the near
    /// plane and end at the far one. `(0, inf)` clips nothing.
    pub clip: (f32, f32),
    /// The window of the film the image shows; `None` for the whole film.
    pub window: Option<FilmWindow>,
    /// The distance along `forward` of the plane from which the depth AOV counts along
    /// each ray: Mitsuba counts from its near clip plane (1e-2 unless a file sets
    /// `near_clip`), whether or not weft clips there. 0 counts from the camera's origin.
    pub depth_from: f32,
    /// `tan(fov_y / 2)` of the perspective projection the camera was made with, and that
    /// `fov_y`'s bits: a ray of the same field of view reads it instead of calling `tan`
    /// (about 70 instructions per camera ray); a projection set after construction
    /// (another `fov_y`) computes its own.
    half_fov_tan: (u32, f32),
}

/// [`Camera::half_fov_tan`] for `projection`.
fn half_fov_tan(projection: &Projection) -> (u32, f32) {
    match *projection {
        Projection::Perspective { fov_y, .. } => (fov_y.to_bits(), (fov_y / 2.0).tan()),
        // No perspective: a key no perspective's `fov_y` compares to (a NaN's bits).
        Projection::Orthographic { .. } => (f32::NAN.to_bits(), f32::NAN),
    }
}

impl Camera {
    /// A camera at `origin` looking at `target` with `up` hint.
    pub fn look_at(origin: Vec3, target: Vec3, up: Vec3, projection: Projection) -> Camera {
        let forward = (target - origin).normalize_or(Vec3::NEG_Z);
        let mut right = forward.cross(up);
        if right.length_squared() < 1e-12 {
            right = forward.cross(if forward.z.abs() < 0.9 {
                Vec3::Z
            } else {
                Vec3::X
            });
        }
        let right = right.normalize();
        let up = right.cross(forward);
        Camera {
            origin,
            right,
            up,
            forward,
            projection,
            clip: (0.0, f32::INFINITY),
            window: None,
            depth_from: 0.0,
            half_fov_tan: half_fov_tan(&projection),
        }
    }

    /// A camera at `origin` with the frame (`right`, `up`, `forward`) and clipping
    /// distances `clip` (`(0, inf)` clips nothing).
    ///
    /// The frame is used exactly as given, not renormalized. A frame computed in f32 (a
    /// look-at, a scene file's transform) is orthonormal only to rounding: a look-at's
    /// axes come out a few ulp short of unit length, and renormalizing them moves every
    /// camera ray by about an ulp, which changes rendered images in their last bits.
    /// A perspective ray's direction does not depend on the axes' common length (rays
    /// are normalized where they are shaded), but the clipping distances and the thin
    /// lens (aperture and focus distance) scale with it, so give axes of unit length up
    /// to rounding.
    pub fn from_frame(
        origin: Vec3,
        right: Vec3,
        up: Vec3,
        forward: Vec3,
        projection: Projection,
        clip: (f32, f32),
    ) -> Camera {
        Camera {
            origin,
            right,
            up,
            forward,
            projection,
            clip,
            window: None,
            depth_from: 0.0,
            half_fov_tan: half_fov_tan(&projection),
        }
    }

    /// A pinhole perspective camera with vertical field of view in degrees.
    pub fn perspective(origin: Vec3, target: Vec3, up: Vec3, fov_y_deg: f32) -> Camera {
        Camera::look_at(
            origin,
            target,
            up,
            Projection::Perspective {
                fov_y: fov_y_deg.to_radians(),
                lens_radius: 0.0,
                focus_distance: 1.0,
            },
        )
    }

    /// A camera ray through film point `film` (pixels) of a `resolution` image;
    /// `u_lens` samples the aperture.
    #[inline]
    pub fn ray(&self, film: Vec2, resolution: (u32, u32), u_lens: Vec2) -> Ray {
        let ray = self.unclipped_ray(film, resolution, u_lens);
        let (near, far) = self.clip;
        if near <= 0.0 && far == f32::INFINITY {
            return ray;
        }
        // Distances along the ray per unit of depth along `forward`.
        let per_depth = 1.0 / ray.d.dot(self.forward).max(1e-6);
        Ray {
            o: ray.o + ray.d * (near * per_depth),
            d: ray.d,
            t_max: (far - near) * per_depth,
        }
    }

    /// The depth AOV of a hit at `t` along `ray` (a ray of [`Camera::ray`]): its distance
    /// from the plane at [`Camera::depth_from`], along the ray. weft's ray starts at the
    /// plane at `clip.0`, which lies `clip.0 / cos` along it.
    pub(crate) fn depth(&self, ray: &Ray, t: f32) -> f32 {
        let per_depth = 1.0 / ray.d.dot(self.forward).max(1e-6);
        (t + (self.clip.0 - self.depth_from) * per_depth) * ray.d.length()
    }

    #[inline]
    fn unclipped_ray(&self, film: Vec2, resolution: (u32, u32), u_lens: Vec2) -> Ray {
        let (mut w, mut h) = (resolution.0 as f32, resolution.1 as f32);
        // The point on the whole film, and the film's size.
        let film = match self.window {
            None => film,
            Some(win) => {
                let size = Vec2::new(w, h);
                (w, h) = (size * win.scale).into();
                film + win.offset * size
            }
        };
        // Screen coordinates: y in [-1, 1] up, x scaled by aspect.
        let sx = (2.0 * film.x - w) / h;
        let sy = (h - 2.0 * film.y) / h;
        match self.projection {
            Projection::Perspective {
                fov_y,
                lens_radius,
                focus_distance,
            } => {
                let t = if fov_y.to_bits() == self.half_fov_tan.0 {
                    self.half_fov_tan.1
                } else {
                    (fov_y / 2.0).tan()
                };
                let dir_cam = Vec3::new(sx * t, sy * t, 1.0);
                if lens_radius > 0.0 {
                    let lens = lens_radius * sample_disk_concentric(u_lens);
                    let focus = dir_cam * focus_distance;
                    let o_cam = Vec3::new(lens.x, lens.y, 0.0);
                    let d_cam = (focus - o_cam).normalize();
                    Ray::new(self.world_point(o_cam), self.world_dir(d_cam))
                } else {
                    Ray::new(self.origin, self.world_dir(dir_cam.normalize()))
                }
            }
            Projection::Orthographic { height } => {
                let o_cam = Vec3::new(sx * height / 2.0, sy * height / 2.0, 0.0);
                Ray::new(self.world_point(o_cam), self.forward)
            }
        }
    }

    #[inline]
    fn world_dir(&self, d: Vec3) -> Vec3 {
        self.right * d.x + self.up * d.y + self.forward * d.z
    }

    #[inline]
    fn world_point(&self, p: Vec3) -> Vec3 {
        self.origin + self.world_dir(p)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn clipping_moves_the_origin_to_the_near_plane_and_ends_at_the_far_one() {
        let mut c = super::Camera::perspective(Vec3::ZERO, Vec3::Y, Vec3::Z, 60.0);
        c.clip = (0.5, 4.0);
        for film in [
            Vec2::new(8.0, 8.0),
            Vec2::new(0.0, 3.0),
            Vec2::new(16.0, 16.0),
        ] {
            let r = c.ray(film, (16, 16), Vec2::ZERO);
            // The origin lies on the plane at depth 0.5, the end on the one at depth 4.
            assert!((r.o.dot(c.forward) - 0.5).abs() < 1e-5, "{r:?}");
            assert!(
                ((r.o + r.d * r.t_max).dot(c.forward) - 4.0).abs() < 1e-4,
                "{r:?}"
            );
        }
    }

    use super::*;

    /// A window's ray is the whole film's ray through the film point under it: a 40x30
    /// film cropped to its 10x15 block at (20, 6), shifted by a principal point offset of
    /// (0.1, -0.2) of the window (1 and -3 pixels).
    #[test]
    fn a_window_sees_its_part_of_the_film() {
        let whole = |p| Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::Z, p);
        let mut lens = Camera::perspective(Vec3::ZERO, Vec3::Y, Vec3::Z, 50.0);
        lens.projection = Projection::Perspective {
            fov_y: 0.8,
            lens_radius: 0.3,
            focus_distance: 2.0,
        };
        for full in [
            lens,
            Camera::perspective(Vec3::ZERO, Vec3::Y, Vec3::Z, 50.0),
            whole(Projection::Orthographic { height: 3.0 }),
        ] {
            let mut crop = full;
            crop.window = Some(FilmWindow {
                scale: Vec2::new(4.0, 2.0),
                offset: Vec2::new(2.0 + 0.1, 0.4 - 0.2),
            });
            for (p, u) in [
                (Vec2::new(0.0, 0.0), Vec2::new(0.3, 0.6)),
                (Vec2::new(5.5, 7.25), Vec2::new(0.9, 0.1)),
                (Vec2::new(10.0, 15.0), Vec2::new(0.5, 0.5)),
            ] {
                let a = crop.ray(p, (10, 15), u);
                let b = full.ray(p + Vec2::new(21.0, 3.0), (40, 30), u);
                assert!(
                    (a.o - b.o).length() < 1e-5 && (a.d - b.d).length() < 1e-5,
                    "{a:?} {b:?}"
                );
            }
        }
    }

    #[test]
    fn centre_ray_looks_at_target() {
        let c = Camera::perspective(Vec3::new(0.0, -5.0, 1.0), Vec3::ZERO, Vec3::Z, 40.0);
        let r = c.ray(Vec2::new(50.0, 25.0), (100, 50), Vec2::ZERO);
        assert!((r.d - (-c.origin).normalize()).length() < 1e-5);
        // Top of the image is up.
        let top = c.ray(Vec2::new(50.0, 0.0), (100, 50), Vec2::ZERO);
        assert!(top.d.dot(c.up) > 0.0);
        // A thin lens focuses: rays through the same film point meet at the focus plane.
        let mut t = c;
        t.projection = Projection::Perspective {
            fov_y: 0.7,
            lens_radius: 0.2,
            focus_distance: 5.0,
        };
        let a = t.ray(Vec2::new(30.0, 20.0), (100, 50), Vec2::new(0.1, 0.2));
        let b = t.ray(Vec2::new(30.0, 20.0), (100, 50), Vec2::new(0.9, 0.7));
        let pa = a.o + a.d * (5.0 / a.d.dot(t.forward));
        let pb = b.o + b.d * ((5.0 - (b.o - t.origin).dot(t.forward)) / b.d.dot(t.forward));
        assert!((pa - pb).length() < 1e-3, "{pa} {pb}");
    }

    /// The ray through the middle of the top edge is half the vertical field of view
    /// from the axis, for the field of view the camera was made with (whose tangent it
    /// keeps) and for one set after construction (which must not use the kept one); and
    /// a camera given that projection afterwards makes the same rays, bit for bit, as one
    /// made with it.
    #[test]
    fn the_field_of_view_is_the_projections_even_when_set_later() {
        let (o, target) = (Vec3::new(0.3, -5.0, 1.0), Vec3::new(0.1, 0.0, 0.2));
        let made = Camera::perspective(o, target, Vec3::Z, 40.0);
        let later_fov = 1.2f32;
        let projection = Projection::Perspective {
            fov_y: later_fov,
            lens_radius: 0.0,
            focus_distance: 1.0,
        };
        let mut later = made;
        later.projection = projection;
        let fresh = Camera::look_at(o, target, Vec3::Z, projection);
        for (c, fov) in [(made, 40f32.to_radians()), (later, later_fov)] {
            let top = c.ray(Vec2::new(50.0, 0.0), (100, 50), Vec2::ZERO);
            let angle = top.d.normalize().dot(c.forward).acos();
            assert!((angle - fov / 2.0).abs() < 1e-5, "{angle} {fov}");
        }
        for film in [
            Vec2::new(3.0, 7.0),
            Vec2::new(50.0, 25.0),
            Vec2::new(99.5, 0.5),
        ] {
            let (a, b) = (
                later.ray(film, (100, 50), Vec2::ZERO),
                fresh.ray(film, (100, 50), Vec2::ZERO),
            );
            assert_eq!(a.d.to_array(), b.d.to_array());
            assert_eq!(a.o.to_array(), b.o.to_array());
        }
    }

    #[test]
    fn orthographic_rays_are_parallel() {
        let c = Camera::look_at(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Orthographic { height: 2.0 },
        );
        let a = c.ray(Vec2::new(0.0, 0.0), (10, 10), Vec2::ZERO);
        let b = c.ray(Vec2::new(10.0, 10.0), (10, 10), Vec2::ZERO);
        assert_eq!(a.d, b.d);
        assert!(((a.o - b.o).length() - 8.0f32.sqrt()).abs() < 1e-4);
    }
}
