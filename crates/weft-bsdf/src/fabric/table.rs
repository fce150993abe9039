//! The node lobes of one `wo`, kept for all the passes and draws that need them, one
//! array per field (structure of arrays), so that the density loads each field of a
//! vector of lobes as it is stored: in one block inline for fabrics of up to
//! [`INLINE_NODES`] nodes, so that nothing is allocated, in blocks on the heap for larger
//! ones.
//!
//! Every node has its place, in node order (the fabric's packed order: warp, then weft),
//! so that [`fill`](super::fill) stores whole vectors where they go. A node without energy
//! (`wo` does not see it: the sum of its energies is not positive) is kept with energies,
//! their sum and broad part +0, which adds nothing to any sum over the table (the sums start at
//! +0, and `x + 0 = x` for every `x` but -0), gives density +0, and is never chosen (it adds +0
//! to the choice's running sum, which a target must exceed): the same sums, densities and
//! choices as a table of only the nodes with energy.

use super::lobes::NodeLobes;
use crate::frame::NodeFrame;
use crate::lanes::Lane;
use crate::warp::TruncatedNormal;

/// Fabrics with at most this many nodes (both sets) keep their node lobes inline; the
/// size of a [`LobeBlock`] (a multiple of every level's width).
pub(super) const INLINE_NODES: usize = 64;

/// The columns of a [`LobeBlock`] (and of [`LaneLobes`]): the set (0.0 for the warp, 1.0
/// for the weft), the frame, `theta_o`, the two means, the five parts of each truncated
/// normal (`TruncatedNormal::new_lanes`'s order), the broad part, the three energies,
/// and their sum `energy[0] + energy[1] + energy[2]` (stored once, so that the totals,
/// the choice and the density read one column instead of adding three).
pub(super) const SET: usize = 0;
pub(super) const COS_A: usize = 1;
pub(super) const SIN_A: usize = 2;
pub(super) const THETA_O: usize = 3;
pub(super) const MEAN: [usize; 2] = [4, 5];
pub(super) const NORMAL: [usize; 2] = [6, 11];
pub(super) const BROAD: usize = 16;
pub(super) const ENERGY: [usize; 3] = [17, 18, 19];
pub(super) const TOTAL: usize = 20;
/// The number of columns.
pub(super) const COLUMNS: usize = 21;
/// Within a normal's five columns, the density's constants `norm` and `exp2_scale`.
pub(super) const NORM: usize = 2;
pub(super) const EXP2_SCALE: usize = 1;

/// The widest vector of any level.
pub(super) const MAX_LANES: usize = 16;

/// Up to [`INLINE_NODES`] node lobes, one array per field (see [`COLUMNS`]). Past
/// `len` the columns hold what earlier lobes left there (or padding): the density
/// computes whole vectors and sums only the lanes below `len`.
#[derive(Clone)]
pub(super) struct LobeBlock {
    columns: [[f32; INLINE_NODES]; COLUMNS],
    len: usize,
}

impl std::fmt::Debug for LobeBlock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list()
            .entries((0..self.len).map(|k| self.get(k)))
            .finish()
    }
}

impl LobeBlock {
    /// No lobes.
    #[inline]
    pub fn new() -> LobeBlock {
        LobeBlock {
            columns: [[0.0; INLINE_NODES]; COLUMNS],
            len: 0,
        }
    }

    /// The number of lobes.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Column `c` (one of [`COLUMNS`]), all [`INLINE_NODES`] entries.
    #[inline(always)]
    pub fn column(&self, c: usize) -> &[f32; INLINE_NODES] {
        &self.columns[c]
    }

    /// Removes every lobe.
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Stores the `L::WIDTH` lobes `columns` (one lane per lobe, in the order of
    /// [`COLUMNS`]) from lobe `first` on (a multiple of `L::WIDTH`), of which the first
    /// `valid` are nodes; the block then ends after them.
    #[inline(always)]
    pub fn store<L: Lane>(&mut self, first: usize, valid: usize, columns: &[L; COLUMNS]) {
        for (column, x) in self.columns.iter_mut().zip(columns) {
            x.store(&mut column[first..]);
        }
        self.len = first + valid;
    }

    /// Whether lobe `k` has energy (the sum of its energies is positive).
    #[cfg(test)]
    pub fn has_energy(&self, k: usize) -> bool {
        self.columns[TOTAL][k] > 0.0
    }

    /// Appends one lobe (for tests; [`LobeBlock::store`] is the fast way).
    #[cfg(test)]
    pub fn push(&mut self, l: &NodeLobes) {
        let mut columns = [0.0f32; COLUMNS];
        let mut put = |c: usize, x: f32| columns[c] = x;
        put(SET, l.set as f32);
        put(COS_A, l.frame.cos_a);
        put(SIN_A, l.frame.sin_a);
        put(THETA_O, l.theta_o);
        for k in 0..2 {
            put(MEAN[k], l.theta_mean[k]);
            for (p, x) in l.theta[k].parts().into_iter().enumerate() {
                put(NORMAL[k] + p, x);
            }
        }
        put(BROAD, l.broad);
        for k in 0..3 {
            put(ENERGY[k], l.energy[k]);
        }
        put(TOTAL, l.total());
        self.store(self.len, 1, &columns);
    }

    /// Lobe `k` (below [`LobeBlock::len`]).
    #[inline]
    pub fn get(&self, k: usize) -> NodeLobes {
        let c = |column: usize| self.columns[column][k];
        let normal = |l: usize| {
            let p = |i: usize| c(NORMAL[l] + i);
            TruncatedNormal::from_parts([p(0), p(1), p(2), p(3), p(4)])
        };
        NodeLobes {
            set: usize::from(c(SET) > 0.5),
            frame: NodeFrame {
                cos_a: c(COS_A),
                sin_a: c(SIN_A),
            },
            theta_o: c(THETA_O),
            theta_mean: [c(MEAN[0]), c(MEAN[1])],
            theta: [normal(0), normal(1)],
            broad: c(BROAD),
            energy: [c(ENERGY[0]), c(ENERGY[1]), c(ENERGY[2])],
        }
    }
}

/// The node lobes of one `wo`, inline or in blocks on the heap.
// The inline variant is large on purpose: a renderer keeps one sampler per thread and
// rebuilds it in place at every hit, without allocating.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(super) enum Table {
    Inline(LobeBlock),
    Heap(Vec<LobeBlock>),
}

impl Table {
    /// An empty table for a fabric of `nodes` nodes, reusing this one's inline block (or
    /// heap blocks) when it has one and the fabric fits (needs them).
    #[inline]
    pub fn clear(&mut self, nodes: usize) {
        match (&mut *self, nodes <= INLINE_NODES) {
            (Table::Inline(block), true) => block.clear(),
            (Table::Heap(blocks), false) => blocks.clear(),
            (table, true) => *table = Table::Inline(LobeBlock::new()),
            (table, false) => *table = Table::Heap(Vec::new()),
        }
    }

    /// The lobes in the table, in blocks (in order; every block but the last is full).
    #[inline]
    pub fn blocks(&self) -> &[LobeBlock] {
        match self {
            Table::Inline(block) => std::slice::from_ref(block),
            Table::Heap(blocks) => blocks,
        }
    }
}

/// Where [`fill`](super::fill) stores the node lobes: a [`Table`] or a [`LobeBlock`].
pub(super) trait LobeSink {
    /// [`LobeBlock::store`] at node `first` of the whole table.
    fn store<L: Lane>(&mut self, first: usize, valid: usize, columns: &[L; COLUMNS]);
}

impl LobeSink for Table {
    #[inline(always)]
    fn store<L: Lane>(&mut self, first: usize, valid: usize, columns: &[L; COLUMNS]) {
        match self {
            Table::Inline(block) => block.store(first, valid, columns),
            Table::Heap(blocks) => {
                // Vectors do not straddle blocks: the block size is a multiple of the width.
                let b = first / INLINE_NODES;
                if blocks.len() <= b {
                    blocks.resize_with(b + 1, LobeBlock::new);
                }
                blocks[b].store(first % INLINE_NODES, valid, columns);
            }
        }
    }
}

impl LobeSink for LobeBlock {
    #[inline(always)]
    fn store<L: Lane>(&mut self, first: usize, valid: usize, columns: &[L; COLUMNS]) {
        LobeBlock::store(self, first, valid, columns);
    }
}
