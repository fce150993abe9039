//! The side of a cloth a direction is on, and the map between the shading frame and the
//! local frame of the fabric on that side (spec sections 1 and 6).

use crate::Vec3;

/// One side of a cloth with its thread-frame rotation: the map from shading-frame
/// directions into the local frame of that side's fabric, and back.
///
/// The front's local frame is the shading frame rotated about `n` by the cloth's rotation
/// (the warp along `cos(rotation) u + sin(rotation) v`); the back's is that frame flipped to
/// `(u', -v', -n)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Side {
    /// Whether this is the back (the side below the surface).
    pub back: bool,
    /// `sin` and `cos` of the rotation.
    sin: f32,
    cos: f32,
}

impl Side {
    /// The side `wo` is on (the back when `wo.z < 0`), for a cloth rotated by `rotation`.
    #[inline]
    pub fn of(wo: Vec3, rotation: f32) -> Side {
        Side::new(wo.z < 0.0, rotation)
    }

    /// The front (`back = false`) or back of a cloth rotated by `rotation`.
    #[inline]
    pub fn new(back: bool, rotation: f32) -> Side {
        let (sin, cos) = rotation.sin_cos();
        Side { back, sin, cos }
    }

    /// Whether `wi` is on this side, so that the pair has a value: a direction in the
    /// surface plane (`wi.z = 0`) is on both.
    #[inline]
    pub fn contains(self, wi: Vec3) -> bool {
        self.back == (wi.z < 0.0) || wi.z == 0.0
    }

    #[inline]
    fn sign(self) -> f32 {
        if self.back { -1.0 } else { 1.0 }
    }

    /// A shading-frame direction in the local frame of this side's fabric.
    #[inline]
    pub fn to_local(self, w: Vec3) -> Vec3 {
        let (s, c, sign) = (self.sin, self.cos, self.sign());
        // Components in the rotated frame (u', v') = (c u + s v, -s u + c v), then the flip.
        Vec3::new(c * w.x + s * w.y, sign * (-s * w.x + c * w.y), sign * w.z)
    }

    /// A direction in the local frame of this side's fabric back in the shading frame: the
    /// inverse of [`Side::to_local`].
    #[inline]
    pub fn to_shading(self, w: Vec3) -> Vec3 {
        let (s, c, sign) = (self.sin, self.cos, self.sign());
        let y = sign * w.y;
        Vec3::new(c * w.x - s * y, s * w.x + c * y, sign * w.z)
    }
}
