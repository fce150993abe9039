//! The twin of a triangle: a triangle of the same leaf group that shares an edge with it
//! and lies exactly in its plane (the other half of a flat quad), which a ray leaving the
//! triangle cannot hit either, so a query skips it with the triangle it leaves
//! ([`super::Leaving`]).
//!
//! Why exact: a ray spawned from a hit is offset off the hit triangle's plane to the side
//! it goes, so its segment lies on that side and meets the plane at no `t > 0` (the
//! argument for skipping the triangle left). A twin lies in that same plane, exactly (all
//! four corners on one plane in real arithmetic, decided with integers below, no
//! tolerance), so the segment meets the twin at no `t > 0` either, and the watertight
//! test, which accepts only distances provably above 0, rejects it as it rejects the
//! triangle left. A pair folded by as little as one unit in the last place is not a twin.
//! Rays leaving a wall of the bench's Cornell box tested the wall's second triangle in
//! every query: its exact, flat box is entered at `t = 0`.

use glam::Vec3A;
use obvhs::cwbvh::node::CwBvhNode;
use rayon::prelude::*;

use super::leaving::Leaving;
use super::triangle::TriRecord;

/// For each leaf slot of the tree `nodes` (whose triangles in leaf order are `tris`), the
/// slot of its twin, or [`Leaving::NO_SLOT`]. Candidates are the other triangles of the
/// slot's own leaf child (whose box a ray leaving the triangle starts in), and for a
/// triangle alone in its leaf child the other lone triangles of the node's leaf children
/// (a quad whose halves went to two children); the first twin in leaf order is kept.
/// Searching every leaf child of the node cost the 1M-triangle sheet's build 1.1 G
/// instructions (callgrind) for no twin: its neighbours are not flat.
pub(super) fn twins(nodes: &[CwBvhNode], tris: &[TriRecord]) -> Vec<u32> {
    let found: Vec<(u32, u32)> = nodes
        .par_iter()
        .flat_map_iter(|n| node_twins(n, tris))
        .collect();
    let mut twins = vec![Leaving::NO_SLOT; tris.len()];
    for (slot, twin) in found {
        twins[slot as usize] = twin;
    }
    twins
}

/// The (slot, twin) pairs among node `n`'s leaf children.
fn node_twins(n: &CwBvhNode, tris: &[TriRecord]) -> Vec<(u32, u32)> {
    let mut leaves = [(0u32, 0u32); 8];
    let mut count = 0;
    for slot in 0..8 {
        if !n.is_child_empty(slot) && n.is_leaf(slot) {
            leaves[count] = n.child_primitives(slot);
            count += 1;
        }
    }
    let leaves = &leaves[..count];
    let lone = || leaves.iter().filter(|l| l.1 == 1).map(|l| l.0);
    let mut out = Vec::new();
    for &(first, count) in leaves {
        for k in first..first + count {
            let is = |j: &u32| *j != k && is_twin(&tris[k as usize].p, &tris[*j as usize].p);
            let twin = if count > 1 {
                (first..first + count).find(is)
            } else {
                lone().find(is)
            };
            out.extend(twin.map(|j| (k, j)));
        }
    }
    out
}

/// Whether `b` shares an edge with `a` (two corners bit for bit) and its other corner lies
/// exactly in the plane of `a`, which is not degenerate.
pub(super) fn is_twin(a: &[[f32; 3]; 3], b: &[[f32; 3]; 3]) -> bool {
    // Corners compared by their bits (a cheap test; +0 and -0 count as different).
    let bits = |t: &[[f32; 3]; 3]| t.map(|v| v.map(f32::to_bits));
    let (ab, bb) = (bits(a), bits(b));
    let shared = bb.map(|v| ab.contains(&v));
    if shared.iter().filter(|&&s| s).count() < 2 {
        return false;
    }
    // The corners off `a` first (where a folded pair fails), then `a`'s own first corner,
    // which lies in its plane exactly when `a` has one.
    (0..3)
        .filter(|&i| !shared[i])
        .map(|i| b[i])
        .chain(std::iter::once(a[0]))
        .all(|v| in_plane_exactly(a, v))
}

/// Whether `v` lies in the plane of the triangle `a` in real arithmetic (and `a` has
/// one: its corners are not on a line). `false` where that cannot be decided with the
/// integers of [`on_grid`] (coordinates of too different magnitudes): never `true` for a
/// point off the plane.
pub(super) fn in_plane_exactly(a: &[[f32; 3]; 3], v: [f32; 3]) -> bool {
    if clearly_off(a, v) {
        // A filter only: the integers decide every other case.
        return false;
    }
    let Some([p, q, r, s]) = on_grid(&[a[0], a[1], a[2], v]) else {
        return false;
    };
    let sub = |x: [i64; 3], y: [i64; 3]| -> [i128; 3] {
        std::array::from_fn(|k| i128::from(x[k]) - i128::from(y[k]))
    };
    let (u, w, z) = (sub(q, p), sub(r, p), sub(s, p));
    // |u|, |w|, |z| < 2^41 per component: the cross product's are below 2^83 and the
    // triple product below 3 * 2^124, within i128.
    let n = [
        u[1] * w[2] - u[2] * w[1],
        u[2] * w[0] - u[0] * w[2],
        u[0] * w[1] - u[1] * w[0],
    ];
    n != [0; 3] && n[0] * z[0] + n[1] * z[1] + n[2] * z[2] == 0
}

/// Whether `v` is clearly off the plane of `a`: the orientation determinant in `f32`
/// larger than 2^-18 of the product of the three differences' 1-norms, eight times its
/// rounding error (each difference, product and sum rounded once: at most 8 units of
/// 2^-24 of the sum of the six terms' magnitudes, which that product bounds). A filter
/// only: `false` decides nothing (nor does a determinant that under- or overflows).
#[inline]
fn clearly_off(a: &[[f32; 3]; 3], v: [f32; 3]) -> bool {
    let p = Vec3A::from_array(a[0]);
    let (u, w, z) = (
        Vec3A::from_array(a[1]) - p,
        Vec3A::from_array(a[2]) - p,
        Vec3A::from_array(v) - p,
    );
    let det = u.cross(w).dot(z);
    let size = u.abs().element_sum() * w.abs().element_sum() * z.abs().element_sum();
    det.abs() > size * (1.0 / 262_144.0)
}

/// The coordinates of four points as integers on one grid: each `f32` is `m 2^e` (`m` an
/// odd integer or 0); with `e0` the least `e` among them, each becomes `m 2^(e - e0)`,
/// exactly. `None` if one is not finite or needs 40 bits or more (coordinates whose
/// magnitudes differ by more than about 2^16 beyond their 24 bits of precision).
pub(super) fn on_grid(p: &[[f32; 3]; 4]) -> Option<[[i64; 3]; 4]> {
    let parts = |v: f32| -> Option<(i64, i32)> {
        if !v.is_finite() {
            return None;
        }
        let bits = v.to_bits();
        let exp = ((bits >> 23) & 0xff) as i32;
        let frac = i64::from(bits & 0x7f_ffff);
        let (m, e) = if exp == 0 {
            (frac, -149)
        } else {
            (frac | 0x80_0000, exp - 150)
        };
        if m == 0 {
            return Some((0, i32::MAX));
        }
        let tz = m.trailing_zeros();
        let m = if bits >> 31 == 1 { -(m >> tz) } else { m >> tz };
        Some((m, e + tz as i32))
    };
    let mut split = [[(0i64, 0i32); 3]; 4];
    for (s, v) in split.iter_mut().zip(p) {
        for (x, &c) in s.iter_mut().zip(v) {
            *x = parts(c)?;
        }
    }
    let e0 = split.iter().flatten().map(|&(_, e)| e).min()?;
    let mut out = [[0i64; 3]; 4];
    for (o, s) in out.iter_mut().zip(&split) {
        for (x, &(m, e)) in o.iter_mut().zip(s) {
            if m == 0 {
                continue;
            }
            let shift = (e - e0) as u32;
            if shift >= 40 || m.unsigned_abs() >= 1u64 << (40 - shift) {
                return None;
            }
            *x = m << shift;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests;
