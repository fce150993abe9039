//! Ray differentials (pbrt-v4 book sections 10.1.1 to 10.1.3, weave spec 5.1): the rays
//! through the neighbouring pixels that a camera ray carries, their hit on the tangent
//! plane of a surface point, the texture-space footprint they give there, and their
//! propagation through delta reflection, refraction and straight pass-through.
//!
//! Only the woven cloth reads a footprint; a scene without one traces no differentials.

use glam::{Vec2, Vec3};
use weft_core::{Frame, Ray};

use crate::camera::Camera;

/// The offset rays of a ray: through the pixel one step to the right (x) and one step down
/// (y), already scaled by the sample count (weave spec 5.1 item 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayDifferential {
    /// Origin of the x offset ray.
    pub rx_o: Vec3,
    /// Direction of the x offset ray.
    pub rx_d: Vec3,
    /// Origin of the y offset ray.
    pub ry_o: Vec3,
    /// Direction of the y offset ray.
    pub ry_d: Vec3,
}

/// The texture-space footprint of a hit: the uv derivatives along the image axes and the
/// triangle's position derivatives in the local shading frame (for the orientation signs
/// of weave spec 1.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvFootprint {
    /// `(du/dx, dv/dx, du/dy, dv/dy)`.
    pub duv: [f32; 4],
    /// dP/du of the triangle, local shading frame.
    pub dpdu: Vec3,
    /// dP/dv of the triangle, local shading frame.
    pub dpdv: Vec3,
}

/// A hit's differentials on its tangent plane: the point offsets and the footprint.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HitDifferential {
    /// dP/dx and dP/dy.
    pub dpdx: Vec3,
    pub dpdy: Vec3,
    /// The footprint in texture space.
    pub uv: UvFootprint,
}

/// s_fp = max(1/8, 1/sqrt(spp)) of weave spec 5.1 (pbrt-v4's scale).
pub(crate) fn differential_scale(spp: u32) -> f32 {
    (1.0 / (spp.max(1) as f32).sqrt()).max(0.125)
}

/// The camera ray `ray` (through film point `film` with lens sample `u_lens`) with its
/// differentials, scaled by `scale`.
pub(crate) fn camera_differential(
    camera: &Camera,
    ray: &Ray,
    film: Vec2,
    resolution: (u32, u32),
    u_lens: Vec2,
    scale: f32,
) -> RayDifferential {
    let rx = camera.ray(film + Vec2::X, resolution, u_lens);
    let ry = camera.ray(film + Vec2::Y, resolution, u_lens);
    let (o, d) = (ray.o, ray.d.normalize());
    RayDifferential {
        rx_o: o + (rx.o - o) * scale,
        rx_d: d + (rx.d.normalize() - d) * scale,
        ry_o: o + (ry.o - o) * scale,
        ry_d: d + (ry.d.normalize() - d) * scale,
    }
}

/// Clamped to [-1e8, 1e8], 0 when not finite (weave spec 5.1 item 2).
fn clean(x: f32) -> f32 {
    if x.is_finite() {
        x.clamp(-1e8, 1e8)
    } else {
        0.0
    }
}

/// The differentials at a hit `p` with geometric normal `ng` and triangle derivatives
/// `dpdu`, `dpdv` (world): the offset rays cut the tangent plane, and the offsets are
/// solved for uv by least squares (pbrt-v4 book 10.1.1).
pub(crate) fn hit_differential(
    rd: &RayDifferential,
    p: Vec3,
    ng: Vec3,
    frame: &Frame,
    dpdu: Vec3,
    dpdv: Vec3,
) -> HitDifferential {
    let offset = |o: Vec3, d: Vec3| {
        let t = -ng.dot(o - p) / ng.dot(d);
        let v = (o - p) + d * t;
        if v.is_finite() { v } else { Vec3::ZERO }
    };
    let dpdx = offset(rd.rx_o, rd.rx_d);
    let dpdy = offset(rd.ry_o, rd.ry_d);
    let (a00, a01, a11) = (dpdu.dot(dpdu), dpdu.dot(dpdv), dpdv.dot(dpdv));
    let inv = 1.0 / (a00 * a11 - a01 * a01);
    let inv = if inv.is_finite() { inv } else { 0.0 };
    let solve = |d: Vec3| {
        let (b0, b1) = (dpdu.dot(d), dpdv.dot(d));
        (
            clean((a11 * b0 - a01 * b1) * inv),
            clean((a00 * b1 - a01 * b0) * inv),
        )
    };
    let (dudx, dvdx) = solve(dpdx);
    let (dudy, dvdy) = solve(dpdy);
    HitDifferential {
        dpdx,
        dpdy,
        uv: UvFootprint {
            duv: [dudx, dvdx, dudy, dvdy],
            dpdu: frame.to_local(dpdu),
            dpdv: frame.to_local(dpdv),
        },
    }
}

/// How a delta bounce left a hit, for propagating its differentials.
#[derive(Clone, Copy, Debug)]
pub(crate) enum DeltaBounce {
    /// Straight through (a see-through gap, a thin sheet): directions unchanged.
    Through,
    /// Mirror reflection about the shading normal.
    Reflect,
    /// Refraction with relative index `etap` (transmitted over incident side, the
    /// incident side being `wo`'s).
    Refract(f32),
}

/// The differentials after a delta bounce at `p` from `wo` (towards the previous vertex)
/// to `wi`, with shading normal `n` (pbrt-v4 book 10.1.3; the normal's own derivatives
/// are taken as 0, flat shading). `None` once a squared length exceeds 1e16.
pub(crate) fn propagate(
    rd: &RayDifferential,
    hd: &HitDifferential,
    p: Vec3,
    n: Vec3,
    wo: Vec3,
    wi: Vec3,
    bounce: DeltaBounce,
) -> Option<RayDifferential> {
    let (rx_o, ry_o) = (p + hd.dpdx, p + hd.dpdy);
    let (rx_d, ry_d) = match bounce {
        DeltaBounce::Through => (rd.rx_d, rd.ry_d),
        DeltaBounce::Reflect => {
            let d = |rd: Vec3| {
                let dwo = -rd - wo;
                wi - dwo + 2.0 * dwo.dot(n) * n
            };
            (d(rd.rx_d), d(rd.ry_d))
        }
        DeltaBounce::Refract(etap) => {
            let (n, eta) = if wo.dot(n) < 0.0 {
                (-n, etap)
            } else {
                (n, etap)
            };
            let eta = 1.0 / eta;
            let cos_t = wi.dot(n).abs();
            if cos_t == 0.0 {
                return None;
            }
            let d = |rd: Vec3| {
                let dwo = -rd - wo;
                let dmu = (eta - eta * eta * wo.dot(n) / cos_t) * dwo.dot(n);
                wi - eta * dwo + dmu * n
            };
            (d(rd.rx_d), d(rd.ry_d))
        }
    };
    let far = |v: Vec3| v.length_squared().is_nan() || v.length_squared() > 1e16;
    if far(rx_d) || far(ry_d) || far(hd.dpdx) || far(hd.dpdy) {
        return None;
    }
    Some(RayDifferential {
        rx_o,
        rx_d,
        ry_o,
        ry_d,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_seen_head_on_has_the_pixel_size_as_footprint() {
        // Offset rays one unit apart along x and y, parallel, onto the plane z = 0 with
        // uv = (x/2, y/4).
        let rd = RayDifferential {
            rx_o: Vec3::new(1.0, 0.0, 1.0),
            rx_d: -Vec3::Z,
            ry_o: Vec3::new(0.0, 1.0, 1.0),
            ry_d: -Vec3::Z,
        };
        let f = Frame::from_normal(Vec3::Z);
        let h = hit_differential(
            &rd,
            Vec3::ZERO,
            Vec3::Z,
            &f,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 4.0, 0.0),
        );
        assert_eq!(h.uv.duv, [0.5, 0.0, 0.0, 0.25]);
        // A degenerate triangle gives zeros, never NaN.
        let h = hit_differential(&rd, Vec3::ZERO, Vec3::Z, &f, Vec3::X, Vec3::X);
        assert_eq!(h.uv.duv, [0.0; 4]);
    }

    #[test]
    fn a_mirror_keeps_the_spread_of_parallel_rays() {
        // Parallel rays at 45 degrees onto a mirror stay parallel: the reflected offset
        // directions equal the reflected direction.
        let d = Vec3::new(1.0, 0.0, -1.0).normalize();
        let rd = RayDifferential {
            rx_o: Vec3::new(0.1, 0.0, 1.0),
            rx_d: d,
            ry_o: Vec3::new(0.0, 0.1, 1.0),
            ry_d: d,
        };
        let hd = HitDifferential {
            dpdx: Vec3::new(0.1, 0.0, 0.0),
            dpdy: Vec3::new(0.0, 0.1, 0.0),
            uv: UvFootprint {
                duv: [0.0; 4],
                dpdu: Vec3::X,
                dpdv: Vec3::Y,
            },
        };
        let wi = Vec3::new(d.x, d.y, -d.z);
        let out = propagate(&rd, &hd, Vec3::ZERO, Vec3::Z, -d, wi, DeltaBounce::Reflect).unwrap();
        assert!((out.rx_d - wi).length() < 1e-6 && (out.ry_d - wi).length() < 1e-6);
        // Diverging rays through a refraction from air into glass diverge less.
        let spread = Vec3::new(0.0, 0.01, 0.0);
        let rd = RayDifferential {
            ry_d: (-Vec3::Z + spread).normalize(),
            ..rd
        };
        let out = propagate(
            &rd,
            &hd,
            Vec3::ZERO,
            Vec3::Z,
            Vec3::Z,
            -Vec3::Z,
            DeltaBounce::Refract(1.5),
        )
        .unwrap();
        let bent = out.ry_d - -Vec3::Z;
        assert!((bent.y - 0.01 / 1.5).abs() < 1e-4, "{bent}");
    }
}
