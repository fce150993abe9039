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

/// What a traversal does at a node and with its hit triangles. Methods rather than
/// closures, so that they can be `#[inline(always)]`: a closure holding AVX2 intrinsics
/// that the compiler leaves out of line is compiled without AVX2, each intrinsic then a
/// call (measured: the bench box's 643 M instructions became 863 M).
pub(super) trait Visitor {
    /// The node test (obvhs's hit mask: the hit inner children in the top byte, the hit
    /// leaves' triangles in the low 24 bits).
    fn hitmask(&mut self, node: &WideNode) -> u32;
    /// A node's hit triangles, `base + i` for every set bit `i` of `mask` (to be tested
    /// from the highest bit down, obvhs's order); `true` ends the traversal.
    fn leaf(&mut self, base: u32, mask: u32) -> bool;
}

/// A [`Visitor`] of two closures, for portable code (the top level of instancing).
pub(super) struct Closures<H, L>(pub(super) H, pub(super) L);

impl<H: FnMut(&WideNode) -> u32, L: FnMut(u32, u32) -> bool> Visitor for Closures<H, L> {
    #[inline(always)]
    fn hitmask(&mut self, node: &WideNode) -> u32 {
        (self.0)(node)
    }

    #[inline(always)]
    fn leaf(&mut self, base: u32, mask: u32) -> bool {
        (self.1)(base, mask)
    }
}

/// Visit the tree `nodes` for a ray of octant code `oct_inv4` (obvhs's
/// `ray_get_octant_inv4`) with the node test and leaf work of `v`.
#[inline(always)]
pub(super) fn traverse(nodes: &[WideNode], oct_inv4: u32, v: &mut impl Visitor) {
    // obvhs's first step, written out: its start state (0, 0x8000_0000) picks node 0, the
    // root, with nothing to push and nothing to hand out, so the root is tested directly
    // (the general step costs some 15 instructions more), and a ray missing all of it
    // returns before the stack is made.
    let Some(root) = nodes.first() else {
        return;
    };
    let hits = v.hitmask(root);
    // (first child node, hit inner children in the top byte | the node's inner mask).
    let mut current = UVec2::new(
        root.child_base_idx,
        (hits & 0xff00_0000) | u32::from(root.imask),
    );
    // (first triangle, hit triangles).
    let mut prims = UVec2::new(root.primitive_base_idx, hits & 0x00ff_ffff);
    if prims.y == 0 && current.y & 0xff00_0000 == 0 {
        return;
    }
    let mut stack = Stack {
        data: [UVec2::ZERO; STACK_SIZE],
        len: 0,
    };
    loop {
        if prims.y != 0 && v.leaf(prims.x, prims.y) {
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
            let hits = v.hitmask(node);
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

/// The slots a leaf's hit mask names, highest bit first: `base` plus each set bit's index
/// (the order every leaf loop tests its triangles in).
#[inline(always)]
pub(super) fn slots(base: u32, mut mask: u32) -> impl Iterator<Item = u32> {
    core::iter::from_fn(move || {
        (mask != 0).then(|| {
            let i = highest_bit(mask);
            mask &= !(1u32 << i);
            base + i
        })
    })
}

/// One traversal's state between its steps, for [`traverse_pair`]: `traverse`'s locals.
#[cfg(any(test, feature = "ray-sets"))]
struct Walk {
    /// (first child node, hit inner children in the top byte | the node's inner mask).
    current: UVec2,
    /// (first triangle, hit triangles).
    prims: UVec2,
    stack: Stack,
    /// Whether the traversal has ended.
    done: bool,
}

#[cfg(any(test, feature = "ray-sets"))]
impl Walk {
    /// `traverse`'s first step: the root tested (done when there is no root, or the ray
    /// misses all of it).
    #[inline(always)]
    fn start(nodes: &[WideNode], v: &mut impl Visitor) -> Walk {
        let mut w = Walk {
            current: UVec2::ZERO,
            prims: UVec2::ZERO,
            stack: Stack {
                data: [UVec2::ZERO; STACK_SIZE],
                len: 0,
            },
            done: true,
        };
        if let Some(root) = nodes.first() {
            let hits = v.hitmask(root);
            w.current = UVec2::new(
                root.child_base_idx,
                (hits & 0xff00_0000) | u32::from(root.imask),
            );
            w.prims = UVec2::new(root.primitive_base_idx, hits & 0x00ff_ffff);
            w.done = w.prims.y == 0 && w.current.y & 0xff00_0000 == 0;
        }
        w
    }

    /// One pass of `traverse`'s loop (the same steps; its `return`s set `done`).
    #[inline(always)]
    fn step(&mut self, nodes: &[WideNode], oct_inv4: u32, v: &mut impl Visitor) {
        if self.prims.y != 0 && v.leaf(self.prims.x, self.prims.y) {
            self.done = true;
            return;
        }
        self.prims.y = 0;
        if self.current.y & 0xff00_0000 != 0 {
            let hits_imask = self.current.y;
            let child_index_offset = 31 - hits_imask.leading_zeros();
            self.current.y &= !(1u32 << child_index_offset);
            if self.current.y & 0xff00_0000 != 0 {
                self.stack.push(self.current);
            }
            let slot_index = (child_index_offset - 24) ^ (oct_inv4 & 0xff);
            let relative_index = (hits_imask & !(u32::MAX << slot_index)).count_ones();
            let node = &nodes[(self.current.x + relative_index) as usize];
            let hits = v.hitmask(node);
            self.current = UVec2::new(
                node.child_base_idx,
                (hits & 0xff00_0000) | u32::from(node.imask),
            );
            self.prims = UVec2::new(node.primitive_base_idx, hits & 0x00ff_ffff);
        } else {
            self.current = UVec2::ZERO;
        }
        if self.prims.y == 0 && self.current.y & 0xff00_0000 == 0 {
            if self.stack.len == 0 {
                self.done = true;
                return;
            }
            self.current = self.stack.pop();
        }
    }
}

/// [`traverse`] for two rays at once, `a` (octant code `oct_a`) and `b` (`oct_b`), their
/// steps alternated (a node and its leaf work for `a`, then for `b`), so that the two
/// chains of dependent loads overlap; when one ends the other runs on alone. Each visits
/// exactly the nodes and hands out exactly the leaves, in the same order, that its own
/// [`traverse`] would: the two share nothing but the tree.
#[cfg(any(test, feature = "ray-sets"))]
#[inline(always)]
pub(super) fn traverse_pair(
    nodes: &[WideNode],
    oct_a: u32,
    a: &mut impl Visitor,
    oct_b: u32,
    b: &mut impl Visitor,
) {
    let mut wa = Walk::start(nodes, a);
    let mut wb = Walk::start(nodes, b);
    // One loop for both and for either alone (each step written once: this loop is
    // compiled for every pair of axis permutations).
    while !(wa.done && wb.done) {
        if !wa.done {
            wa.step(nodes, oct_a, a);
        }
        if !wb.done {
            wb.step(nodes, oct_b, b);
        }
    }
}
