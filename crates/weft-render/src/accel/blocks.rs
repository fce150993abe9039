//! The leaf triangles of the wide BVH in structure-of-arrays blocks of [`LANES`], the
//! layout Embree's `triangle4v`/`triangle8v` leaves have: the triangles of a node's leaf
//! children are one run of whole blocks, each block holding each coordinate of each vertex
//! of its triangles as one lane array. A ray's axis permutation of the watertight test then
//! picks which array to load (three per vertex, the same for every lane), so all lanes of a
//! block are tested by one SIMD test without gathering records (`triangle8`).
//!
//! The node's `primitive_base_idx` is rewritten to the run's first slot (a multiple of
//! [`LANES`]), so bit `i` of a node's triangle hit mask is slot `base + i`: lane `i % 8` of
//! block `base / 8 + i / 8`. Slots past a node's last triangle are padding (all vertices
//! zero, global index `u32::MAX`); the node's hit mask never names them.

use glam::Vec3;
use rayon::prelude::*;

use super::triangle::Corners;
use super::wide::WideNode;

/// Triangles per block: one 256-bit vector of `f32`.
pub(super) const LANES: usize = 8;

/// The global index of a padding slot.
pub(super) const PADDING: u32 = u32::MAX;

/// Up to [`LANES`] triangles, coordinate by coordinate.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(super) struct TriBlock {
    /// `p[v][axis][lane]`: coordinate `axis` of vertex `v` of the lane's triangle.
    pub(super) p: [[[f32; LANES]; 3]; 3],
}

impl TriBlock {
    /// A block of padding only.
    const EMPTY: TriBlock = TriBlock {
        p: [[[0.0; LANES]; 3]; 3],
    };

    /// The triangle in lane `l` (`[vertex][axis]`).
    #[cfg(test)]
    pub(super) fn lane(&self, l: usize) -> [[f32; 3]; 3] {
        self.p.map(|v| v.map(|a| a[l]))
    }
}

/// Lane `.1` of block `.0`, read in place by the scalar test.
pub(super) struct Lane<'a>(pub(super) &'a TriBlock, pub(super) usize);

impl Corners for Lane<'_> {
    #[inline(always)]
    fn at(&self, v: usize, axis: usize) -> f32 {
        self.0.p[v][axis][self.1]
    }
}

/// The blocks, and the global triangle index of each slot (lane `l` of block `b` is slot
/// `b * LANES + l`).
pub(super) struct LeafBlocks {
    pub(super) blocks: Vec<TriBlock>,
    pub(super) prims: Vec<u32>,
}

impl LeafBlocks {
    /// Blocks for the tree `nodes`, whose leaves hold the triangles `leaf_order` (global
    /// indices, in obvhs's leaf order: a node's leaf triangles are `leaf_order[base..base +
    /// n]`); rewrites each node's `primitive_base_idx` to the first slot of its run.
    pub(super) fn new(
        nodes: &mut [WideNode],
        leaf_order: &[u32],
        corners: &(impl Fn(usize) -> [Vec3; 3] + Sync),
    ) -> LeafBlocks {
        // Each block's source: (first leaf-order index, triangles).
        let mut source: Vec<(u32, u32)> = Vec::new();
        for node in nodes.iter_mut() {
            let n = node.leaf_triangles();
            if n == 0 {
                continue;
            }
            let first = node.primitive_base_idx;
            node.primitive_base_idx = (source.len() * LANES) as u32;
            source.extend(
                (0..n)
                    .step_by(LANES)
                    .map(|k| (first + k, (n - k).min(LANES as u32))),
            );
        }
        let blocks = source
            .par_iter()
            .map(|&(first, n)| {
                let mut b = TriBlock::EMPTY;
                for l in 0..n as usize {
                    let tri = corners(leaf_order[first as usize + l] as usize);
                    for (v, corner) in tri.iter().enumerate() {
                        for (axis, &x) in corner.to_array().iter().enumerate() {
                            b.p[v][axis][l] = x;
                        }
                    }
                }
                b
            })
            .collect();
        let prims = source
            .par_iter()
            .flat_map_iter(|&(first, n)| {
                (0..LANES as u32).map(move |l| {
                    if l < n {
                        leaf_order[(first + l) as usize]
                    } else {
                        PADDING
                    }
                })
            })
            .collect();
        LeafBlocks { blocks, prims }
    }

    /// Bytes held by the blocks and the slots' global indices.
    pub(super) fn memory_bytes(&self) -> usize {
        self.blocks.len() * std::mem::size_of::<TriBlock>() + self.prims.len() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Bvh;

    #[test]
    fn every_triangle_sits_in_one_slot_of_its_nodes_run() {
        // A drape of 3,200 triangles: each triangle in exactly one slot, holding its own
        // corners; each node's run starts on a block; padding is zero and unnamed.
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 40);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        let bvh = Bvh::build(&tris);
        let leaves = &bvh.leaves;
        assert_eq!(leaves.prims.len(), leaves.blocks.len() * LANES);
        let mut seen = vec![0u32; tris.len()];
        for (slot, &p) in leaves.prims.iter().enumerate() {
            let b = &leaves.blocks[slot / LANES];
            if p == PADDING {
                assert_eq!(b.lane(slot % LANES), [[0.0; 3]; 3]);
                continue;
            }
            seen[p as usize] += 1;
            assert_eq!(b.lane(slot % LANES), tris[p as usize].map(|v| v.to_array()));
        }
        assert!(seen.iter().all(|&c| c == 1));
        for node in &bvh.bvh.as_ref().unwrap().nodes {
            let n = node.leaf_triangles() as usize;
            if n > 0 {
                let base = node.primitive_base_idx as usize;
                assert_eq!(base % LANES, 0);
                assert!(leaves.prims[base..base + n].iter().all(|&p| p != PADDING));
            }
        }
    }
}
