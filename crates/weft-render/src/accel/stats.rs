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
    /// Outcomes of the triangle tests of closest-hit queries, by [`Outcome`].
    pub closest_outcomes: [u64; 4],
    /// Outcomes of the triangle tests of occlusion queries, by [`Outcome`].
    pub any_outcomes: [u64; 4],
}

/// How a ray-triangle test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The ray's line misses the triangle (the edge functions differ in sign).
    Missed = 0,
    /// The line crosses the triangle at or behind the origin, within the error bound of
    /// it, or the triangle is seen edge-on (determinant zero): a test of the surface the
    /// ray leaves, typically.
    Behind = 1,
    /// The line crosses the triangle at or beyond the range end.
    Beyond = 2,
    /// A hit in the range.
    Hit = 3,
}

#[cfg(feature = "trav-stats")]
static COUNTS: [AtomicU64; 14] = [const { AtomicU64::new(0) }; 14];

#[cfg(feature = "trav-stats")]
thread_local! {
    /// Whether this thread's current query is an occlusion query.
    static ANY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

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
        closest_outcomes: std::array::from_fn(|k| c(6 + k)),
        any_outcomes: std::array::from_fn(|k| c(10 + k)),
    }
}

/// A query starts (`any`: an occlusion query).
#[inline(always)]
pub(super) fn query(any: bool) {
    #[cfg(feature = "trav-stats")]
    {
        COUNTS[usize::from(any)].fetch_add(1, Relaxed);
        ANY.with(|a| a.set(any));
    }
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

/// A triangle test of the current query ended so.
#[inline(always)]
pub(super) fn outcome(o: Outcome) {
    #[cfg(feature = "trav-stats")]
    COUNTS[if ANY.with(|a| a.get()) { 10 } else { 6 } + o as usize].fetch_add(1, Relaxed);
    let _ = o;
}
