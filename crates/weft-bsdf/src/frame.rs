//! The frames below the fabric's local frame `(u, v, n)` (spec section 2), each change of
//! frame written once: a thread set's frame `(d, e, n)`, and a quadrature node's frame
//! `(t, n_t, b)` within it.

use crate::Vec3;
use crate::curve::Node;

/// A direction in a thread set's frame: components along `d`, `e` and `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SetDir {
    /// Along the set's base direction `d` (`u` for the warp, `v` for the weft).
    pub d: f32,
    /// Along the set's in-plane axis `e` (`v` for the warp, `u` for the weft).
    pub e: f32,
    /// Along the normal `n`.
    pub z: f32,
}

impl SetDir {
    /// The local direction `w` in thread set `j`'s frame: the warp (0) runs along u, the
    /// weft (1) along v.
    #[inline]
    pub fn new(j: usize, w: Vec3) -> SetDir {
        if j == 0 {
            SetDir {
                d: w.x,
                e: w.y,
                z: w.z,
            }
        } else {
            SetDir {
                d: w.y,
                e: w.x,
                z: w.z,
            }
        }
    }

    /// This direction of thread set `j`'s frame back in the fabric's local frame: the
    /// inverse of [`SetDir::new`].
    #[inline]
    pub fn to_local(self, j: usize) -> Vec3 {
        if j == 0 {
            Vec3::new(self.d, self.e, self.z)
        } else {
            Vec3::new(self.e, self.d, self.z)
        }
    }
}

/// The frame of a node of offset `a` in its set's frame: `t = cos(a) d + sin(a) n`,
/// `n_t = -sin(a) d + cos(a) n`, `b = e` (spec section 2).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeFrame {
    /// `cos(a)`.
    pub cos_a: f32,
    /// `sin(a)`.
    pub sin_a: f32,
}

impl NodeFrame {
    /// The frame of `node`.
    #[inline]
    pub fn of(node: &Node) -> NodeFrame {
        NodeFrame {
            cos_a: node.cos_a,
            sin_a: node.sin_a,
        }
    }

    /// The set-frame direction `w` in this node's frame.
    #[inline]
    pub fn to_node(self, w: SetDir) -> NodeDir {
        NodeDir {
            t: self.cos_a * w.d + self.sin_a * w.z,
            n: -self.sin_a * w.d + self.cos_a * w.z,
            b: w.e,
        }
    }

    /// The node-frame direction `w` back in the set's frame: the inverse of
    /// [`NodeFrame::to_node`].
    #[inline]
    pub fn to_set(self, w: NodeDir) -> SetDir {
        SetDir {
            d: self.cos_a * w.t - self.sin_a * w.n,
            e: w.b,
            z: self.sin_a * w.t + self.cos_a * w.n,
        }
    }
}

/// A direction seen from one node: components along the thread tangent `t`, the thread
/// normal `n_t` and the binormal `b` (spec section 2).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeDir {
    pub t: f32,
    pub n: f32,
    pub b: f32,
}

impl NodeDir {
    /// `cos(theta)`: the length of the projection onto the normal plane.
    #[inline]
    pub fn cos_theta(&self) -> f32 {
        (self.n * self.n + self.b * self.b).sqrt()
    }

    /// The length of the projection onto the (t, n_t) plane.
    #[inline]
    pub fn len_tn(&self) -> f32 {
        (self.t * self.t + self.n * self.n).sqrt()
    }
}
