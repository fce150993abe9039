//! The surface a ray leaves ([`Leaving`]): the one triangle a query spawned from a hit
//! need not test.

use super::{NO_INSTANCE, TriHit};

/// The surface a ray leaves, whose triangle test its query skips: the leaf slot of the
/// hit it spawns from in the BVH that found it (the scene's, or the group's of
/// `instance`), which names the triangle and the instance uniquely.
///
/// Skipping it is exact: a flat triangle meets a line at most once, and a spawned ray's
/// origin is offset off the triangle's plane (past the hit point's error bound, to the
/// side the ray goes: [`crate::math::offset_ray_origin`]), so the ray cannot meet its
/// own triangle at `t > 0` and the watertight test would reject it anyway; the skip only
/// saves that test (rays leaving a wall tested it in every query, as the node boxes are
/// exact and entered from `t = 0`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaving {
    /// The hit's leaf slot, or [`Leaving::NO_SLOT`].
    slot: u32,
    /// [`TriHit::instance`] of the hit.
    instance: u32,
}

impl Leaving {
    /// No slot: a leaf slot index never reaches it (at most 2^32 - 1 triangles).
    pub(super) const NO_SLOT: u32 = u32::MAX;

    /// A ray that leaves no surface (a camera ray): nothing skipped.
    pub const NONE: Leaving = Leaving {
        slot: Leaving::NO_SLOT,
        instance: NO_INSTANCE,
    };

    /// A ray spawned from `hit`.
    #[inline]
    pub fn hit(hit: &TriHit) -> Leaving {
        Leaving {
            slot: hit.slot,
            instance: hit.instance,
        }
    }

    /// The slot to skip in the scene's own BVH.
    #[inline]
    pub(crate) fn own_slot(self) -> u32 {
        if self.instance == NO_INSTANCE {
            self.slot
        } else {
            Leaving::NO_SLOT
        }
    }

    /// The slot to skip in the group BVH of instance `i`.
    #[inline]
    pub(crate) fn slot_in(self, i: u32) -> u32 {
        if self.instance == i {
            self.slot
        } else {
            Leaving::NO_SLOT
        }
    }
}
