//! The traversal loop of the wide BVH: obvhs's `traverse!` macro written out as a
//! function, the same steps in the same order (so the same nodes are visited and the same
//! leaves handed out), with its stack on the function's own frame and the leaf children of
//! a node handed out as one group of triangles (a base index and a bit mask), so that the
//! caller can test them together.
//!
//! Why not the macro: its state (`obvhs::cwbvh::Traversal`) is built with `Default`,
//! which zeroes the 256-byte stack with a call to `memset` on every query (15 M of the
//! Cornell box's 793 M instructions); and it hands out triangles one at a time.

use glam::UVec2;

use super::wide::WideNode;

/// obvhs's `TRAVERSAL_STACK_SIZE`: its builder keeps trees shallower than this.
const STACK_SIZE: usize = 32;

/// The stack of node groups still to visit, with obvhs's `StackStack` behaviour when full
/// (a push overwrites the top), which the builder's depth bound keeps from happening.
struct Stack {
    data: [UVec2; STACK_SIZE],
    len: usize,
}

impl Stack {
    #[inline(always)]
    fn push(&mut self, v: UVec2) {
        self.data[self.len] = v;
        self.len = (self.len + 1).min(STACK_SIZE - 1);
    }

    #[inline(always)]
    fn pop(&mut self) -> UVec2 {
        self.len = self.len.saturating_sub(1);
        self.data[self.len]
    }
}

/// Visit the tree `nodes` for a ray of octant code `oct_inv4` (obvhs's
/// `ray_get_octant_inv4`). `hitmask(node)` is the node test (obvhs's hit mask: the
/// hit inner children in the top byte, the hit leaves' triangles in the low 24 bits);
/// `leaf(base, mask)` is given each node's hit triangles, `base + i` for every set bit `i`
/// of `mask` (to be tested from the highest bit down, obvhs's order), and returns `true`
/// to end the traversal.
#[inline(always)]
pub(super) fn traverse(
    nodes: &[WideNode],
    oct_inv4: u32,
    mut hitmask: impl FnMut(&WideNode) -> u32,
    mut leaf: impl FnMut(u32, u32) -> bool,
) {
    let mut stack = Stack {
        data: [UVec2::ZERO; STACK_SIZE],
        len: 0,
    };
    // (first child node, hit inner children in the top byte | the node's inner mask).
    let mut current = UVec2::new(0, 0x8000_0000);
    // (first triangle, hit triangles).
    let mut prims = UVec2::ZERO;
    loop {
        if prims.y != 0 && leaf(prims.x, prims.y) {
            return;
        }
        prims.y = 0;
        if current.y & 0xff00_0000 != 0 {
            let hits_imask = current.y;
            let child_index_offset = 31 - hits_imask.leading_zeros();
            current.y &= !(1u32 << child_index_offset);
            if current.y & 0xff00_0000 != 0 {
                stack.push(current);
            }
            let slot_index = (child_index_offset - 24) ^ (oct_inv4 & 0xff);
            let relative_index = (hits_imask & !(u32::MAX << slot_index)).count_ones();
            let node = &nodes[(current.x + relative_index) as usize];
            let hits = hitmask(node);
            current = UVec2::new(
                node.child_base_idx,
                (hits & 0xff00_0000) | u32::from(node.imask),
            );
            prims = UVec2::new(node.primitive_base_idx, hits & 0x00ff_ffff);
        } else {
            current = UVec2::ZERO;
        }
        if prims.y == 0 && current.y & 0xff00_0000 == 0 {
            if stack.len == 0 {
                return;
            }
            current = stack.pop();
        }
    }
}

/// The index of the highest set bit of a non-zero mask (obvhs's `firstbithigh`).
#[inline(always)]
pub(super) fn highest_bit(mask: u32) -> u32 {
    31 - mask.leading_zeros()
}
