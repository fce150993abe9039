//! Colours stored with a mesh (Mitsuba's `mesh_attribute` texture): one per vertex,
//! interpolated over each triangle with the hit's barycentric weights, or one per face,
//! constant over it. The values are held per triangle of the scene range the mesh
//! occupies, so a lookup needs only the triangle hit and its weights.

use super::{Texture, TextureContext};
use crate::Rgb;

/// A colour per vertex or per face of one mesh, laid out by triangle.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshAttribute {
    /// The scene index of the mesh's first triangle.
    pub first_prim: u32,
    /// Whether the values are per vertex (three a triangle, in corner order) or per face
    /// (one a triangle).
    pub per_vertex: bool,
    /// The values, by triangle of the mesh.
    pub values: Vec<Rgb>,
}

impl Texture<Rgb> for MeshAttribute {
    /// The value at the hit; black on a triangle of another mesh (the loader gives each
    /// mesh its own texture, so that does not happen in a loaded scene).
    #[inline]
    fn eval(&self, ctx: &TextureContext) -> Rgb {
        let i = ctx.prim.wrapping_sub(self.first_prim) as usize;
        if self.per_vertex {
            match self.values.get(3 * i..3 * i + 3) {
                Some(&[a, b, c]) => {
                    a * (1.0 - ctx.bary.x - ctx.bary.y) + b * ctx.bary.x + c * ctx.bary.y
                }
                _ => Rgb::ZERO,
            }
        } else {
            self.values.get(i).copied().unwrap_or(Rgb::ZERO)
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;

    fn at(prim: u32, bary: Vec2) -> TextureContext {
        TextureContext::new(Vec2::ZERO, Vec3::ZERO, Vec3::Z).on_triangle(prim, bary)
    }

    /// Corners red, green, blue of triangle 5 (the mesh's second): at weights (0.25, 0.5)
    /// the value is 0.25 red, 0.25 green, 0.5 blue; elsewhere black.
    #[test]
    fn vertex_values_interpolate_and_face_values_are_constant() {
        let (r, g, b) = (Rgb::X, Rgb::Y, Rgb::Z);
        let t = MeshAttribute {
            first_prim: 4,
            per_vertex: true,
            values: vec![Rgb::ONE, Rgb::ONE, Rgb::ONE, r, g, b],
        };
        let v = t.eval(&at(5, Vec2::new(0.25, 0.5)));
        assert!(
            (v - Rgb::new(0.25, 0.25, 0.5)).abs().max_element() < 1e-6,
            "{v}"
        );
        assert_eq!(t.eval(&at(4, Vec2::new(0.3, 0.3))), Rgb::ONE);
        for prim in [3, 6, crate::texture::NO_TRIANGLE] {
            assert_eq!(t.eval(&at(prim, Vec2::ZERO)), Rgb::ZERO);
        }
        let f = MeshAttribute {
            first_prim: 4,
            per_vertex: false,
            values: vec![r, g],
        };
        assert_eq!(f.eval(&at(5, Vec2::new(0.9, 0.05))), g);
        assert_eq!(f.eval(&at(6, Vec2::ZERO)), Rgb::ZERO);
    }
}
