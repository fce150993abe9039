//! What a mesh file may leave out: vertex normals and texture coordinates.

use glam::{Vec2, Vec3};
use weft_render::Mesh;

/// Area-weighted vertex normals from the winding (a vertex of no triangle gets +z).
pub fn vertex_normals(m: &Mesh) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; m.positions.len()];
    for t in &m.indices {
        let [a, b, c] = t.map(|i| i as usize);
        // The cross product's length is twice the area: the weighting comes for free.
        let f = (m.positions[b] - m.positions[a]).cross(m.positions[c] - m.positions[a]);
        if f.is_finite() {
            n[a] += f;
            n[b] += f;
            n[c] += f;
        }
    }
    n.iter_mut().for_each(|v| *v = v.normalize_or(Vec3::Z));
    n
}

/// Planar texture coordinates: the mesh's bounding box is projected along its shortest
/// side; u runs along the longest side, v along the middle one, both scaled by the
/// longest side so threads stay square, with (0, 0) at the box's minimum corner.
/// Returns the uvs and the plane's name (e.g. "xy").
pub fn planar_uvs(m: &Mesh) -> (Vec<Vec2>, &'static str) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in &m.positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let ext = (hi - lo).max(Vec3::ZERO);
    let mut axes = [0usize, 1, 2];
    // Longest first; ties keep x before y before z.
    axes.sort_by(|&i, &j| {
        ext[j]
            .partial_cmp(&ext[i])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let (u, v) = (axes[0], axes[1]);
    let scale = if ext[u] > 0.0 { 1.0 / ext[u] } else { 1.0 };
    let plane = match (u.min(v), u.max(v)) {
        (0, 1) => "xy",
        (0, 2) => "xz",
        _ => "yz",
    };
    let uvs = m
        .positions
        .iter()
        .map(|p| Vec2::new((p[u] - lo[u]) * scale, (p[v] - lo[v]) * scale))
        .collect();
    (uvs, plane)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_follow_the_winding() {
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            indices: vec![[0, 1, 2]],
            ..Default::default()
        };
        assert_eq!(vertex_normals(&m), vec![Vec3::Z; 3]);
    }

    #[test]
    fn planar_uvs_use_the_longest_side_for_u() {
        // A 4 x 2 rectangle in the xz plane: u along x, v along z, scaled by 1/4.
        let m = Mesh {
            positions: vec![
                Vec3::ZERO,
                Vec3::new(4.0, 0.0, 0.0),
                Vec3::new(4.0, 0.0, 2.0),
            ],
            indices: vec![[0, 1, 2]],
            ..Default::default()
        };
        let (uv, plane) = planar_uvs(&m);
        assert_eq!(plane, "xz");
        assert_eq!(
            uv,
            vec![Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(1.0, 0.5)]
        );
    }
}
