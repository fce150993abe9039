//! Traversal counters for measuring tree quality (nodes visited and triangles tested per
//! query), compiled in only with the feature `trav-stats`; without it every counter is an
//! empty inline function, so the release build's queries do not change.

#[cfg(feature = "trav-stats")]
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

/// Counts since the start of the process (all threads).
#[cfg(feature = "trav-stats")]
#[derive(Clone, Copy, Debug, Default)]
pub struct TravStats {
    /// Closest-hit queries.
    pub closest: u64,
    /// Occlusion (any-hit) queries.
    pub any: u64,
    /// Nodes tested (one 8-wide node test each) by closest-hit queries.
    pub closest_nodes: u64,
    /// Nodes tested by occlusion queries.
    pub any_nodes: u64,
    /// Triangles tested by closest-hit queries.
    pub closest_tris: u64,
    /// Triangles tested by occlusion queries.
    pub any_tris: u64,
    /// Leaf blocks tested (one test of up to eight triangles each) by closest-hit queries.
    pub closest_blocks: u64,
    /// Leaf blocks tested by occlusion queries.
    pub any_blocks: u64,
}

#[cfg(feature = "trav-stats")]
static COUNTS: [AtomicU64; 8] = [const { AtomicU64::new(0) }; 8];

/// The counts so far.
#[cfg(feature = "trav-stats")]
pub fn trav_stats() -> TravStats {
    let c = |i: usize| COUNTS[i].load(Relaxed);
    TravStats {
        closest: c(0),
        any: c(1),
        closest_nodes: c(2),
        any_nodes: c(3),
        closest_tris: c(4),
        any_tris: c(5),
        closest_blocks: c(6),
        any_blocks: c(7),
    }
}

/// A query starts (`any`: an occlusion query).
#[inline(always)]
pub(super) fn query(any: bool) {
    #[cfg(feature = "trav-stats")]
    COUNTS[usize::from(any)].fetch_add(1, Relaxed);
    let _ = any;
}

/// A node is tested.
#[inline(always)]
pub(super) fn node(any: bool) {
    #[cfg(feature = "trav-stats")]
    COUNTS[2 + usize::from(any)].fetch_add(1, Relaxed);
    let _ = any;
}

/// A block is tested for the triangles of its lanes `lanes` (one per set bit).
#[inline(always)]
pub(super) fn block(any: bool, lanes: u32) {
    #[cfg(feature = "trav-stats")]
    {
        COUNTS[4 + usize::from(any)].fetch_add(u64::from(lanes.count_ones()), Relaxed);
        COUNTS[6 + usize::from(any)].fetch_add(1, Relaxed);
    }
    let _ = (any, lanes);
}
