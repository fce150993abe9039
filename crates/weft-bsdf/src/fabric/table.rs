//! The node lobes of one `wo`, kept for all the passes and draws that need them: inline
//! for fabrics of up to [`INLINE_NODES`] nodes, so that nothing is allocated, on the
//! heap for larger ones.

use super::lobes::NodeLobes;

/// Fabrics with at most this many nodes (both sets) keep their node lobes inline.
pub(super) const INLINE_NODES: usize = 64;

/// Up to [`INLINE_NODES`] node lobes in an array.
#[derive(Debug, Clone)]
pub(super) struct InlineLobes {
    lobes: [NodeLobes; INLINE_NODES],
    len: usize,
}

impl InlineLobes {
    /// No lobes.
    #[inline]
    pub fn new() -> InlineLobes {
        InlineLobes {
            lobes: [NodeLobes::EMPTY; INLINE_NODES],
            len: 0,
        }
    }

    /// Appends `lobes`. Panics past [`INLINE_NODES`] lobes: callers check the node count.
    #[inline]
    pub fn extend(&mut self, lobes: impl Iterator<Item = NodeLobes>) {
        // Internal iteration: a `for` loop over the filtered, flattened node iterator
        // re-enters its `try_fold` at every lobe (measured with callgrind on
        // `examples/sample_probe.rs`: 10% more instructions in `FabricSampler::reset`).
        lobes.for_each(|l| {
            self.lobes[self.len] = l;
            self.len += 1;
        });
    }

    /// The lobes appended since the last [`InlineLobes::clear`].
    #[inline]
    pub fn as_slice(&self) -> &[NodeLobes] {
        &self.lobes[..self.len]
    }

    /// Removes every lobe.
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// The node lobes of one `wo`, inline or on the heap.
// The inline variant is large on purpose: a renderer keeps one sampler per thread and
// rebuilds it in place at every hit, without allocating.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(super) enum Table {
    Inline(InlineLobes),
    Heap(Vec<NodeLobes>),
}

impl Table {
    /// An empty table for a fabric of `nodes` nodes, reusing this one's inline array when
    /// it has one and the fabric fits.
    #[inline]
    pub fn clear(&mut self, nodes: usize) {
        match (&mut *self, nodes <= INLINE_NODES) {
            (Table::Inline(lobes), true) => lobes.clear(),
            (table, true) => *table = Table::Inline(InlineLobes::new()),
            (table, false) => *table = Table::Heap(Vec::new()),
        }
    }

    /// Appends `lobes`, at most as many as the node count given to [`Table::clear`].
    #[inline]
    pub fn extend(&mut self, lobes: impl Iterator<Item = NodeLobes>) {
        match self {
            Table::Inline(inline) => inline.extend(lobes),
            Table::Heap(v) => v.extend(lobes),
        }
    }

    /// The lobes in the table.
    #[inline]
    pub fn as_slice(&self) -> &[NodeLobes] {
        match self {
            Table::Inline(inline) => inline.as_slice(),
            Table::Heap(v) => v,
        }
    }
}

/// Where node lobes are appended: a [`Table`] or [`InlineLobes`].
pub(super) trait LobeSink {
    fn append(&mut self, lobes: impl Iterator<Item = NodeLobes>);
}

impl LobeSink for Table {
    #[inline]
    fn append(&mut self, lobes: impl Iterator<Item = NodeLobes>) {
        self.extend(lobes);
    }
}

impl LobeSink for InlineLobes {
    #[inline]
    fn append(&mut self, lobes: impl Iterator<Item = NodeLobes>) {
        self.extend(lobes);
    }
}
