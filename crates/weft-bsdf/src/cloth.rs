//! A two-sided cloth material: front and back fabrics and a thread-frame rotation
//! (spec sections 1 and 6).

use crate::{Fabric, Rgb, Vec3};

/// A cloth material as a renderer uses it.
///
/// Directions are in the shading frame `(u, v, n)` of the surface. When `wo` is below the
/// surface the back fabric is evaluated in the flipped frame `(u, -v, -n)`; a pair on
/// opposite sides gives 0.
#[derive(Debug, Clone)]
pub struct Cloth {
    /// The fabric seen from the side the normal points to.
    pub front: Fabric,
    /// The fabric seen from the other side.
    pub back: Fabric,
    /// Rotation of the thread frame about n, radians: the warp runs along
    /// `cos(rotation) u + sin(rotation) v`.
    pub rotation: f32,
}

impl Cloth {
    /// A cloth with the same fabric on both sides and no rotation.
    pub fn new(fabric: Fabric) -> Cloth {
        Cloth {
            back: fabric.clone(),
            front: fabric,
            rotation: 0.0,
        }
    }

    /// The fabric that faces `wo` and the map from shading-frame directions into its
    /// local frame, or `None` for a pair on opposite sides.
    #[inline]
    pub fn side(&self, wi: Vec3, wo: Vec3) -> Option<(&Fabric, impl Fn(Vec3) -> Vec3 + Copy)> {
        let back = wo.z < 0.0;
        if back != (wi.z < 0.0) && wi.z != 0.0 {
            return None;
        }
        let (s, c) = self.rotation.sin_cos();
        let sign = if back { -1.0 } else { 1.0 };
        // Components in the rotated frame (u', v') = (c u + s v, -s u + c v), then the flip.
        let to_local =
            move |w: Vec3| Vec3::new(c * w.x + s * w.y, sign * (-s * w.x + c * w.y), sign * w.z);
        Some((if back { &self.back } else { &self.front }, to_local))
    }

    /// The projected BSDF F of the side facing `wo`.
    #[inline]
    pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        match self.side(wi, wo) {
            Some((fabric, to_local)) => fabric.eval(to_local(wi), to_local(wo)),
            None => Rgb::ZERO,
        }
    }

    /// [`Cloth::eval`] with the facing fabric's per-set albedos replaced.
    #[inline]
    pub fn eval_with_albedo(&self, wi: Vec3, wo: Vec3, albedo: [Rgb; 2]) -> Rgb {
        match self.side(wi, wo) {
            Some((fabric, to_local)) => fabric.eval_with_albedo(to_local(wi), to_local(wo), albedo),
            None => Rgb::ZERO,
        }
    }
}
