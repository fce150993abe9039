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
}

#[cfg(feature = "trav-stats")]
static COUNTS: [AtomicU64; 6] = [const { AtomicU64::new(0) }; 6];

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

/// A triangle is tested.
#[inline(always)]
pub(super) fn triangle(any: bool) {
    #[cfg(feature = "trav-stats")]
    COUNTS[4 + usize::from(any)].fetch_add(1, Relaxed);
    let _ = any;
}
