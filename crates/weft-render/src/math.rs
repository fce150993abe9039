//! Small numeric helpers: floating-point error bounds and robust ray offsetting (pbrt-v4,
//! section 6.8), and luminance. Frames, warps and MIS weights are weft-core's.

use glam::{Vec3, Vec3A};

/// The pbrt-v4 error-bound factor `gamma(n) = n eps / (1 - n eps)`, with `eps` half an ulp of 1.
#[inline]
pub fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5 * n as f32;
    e / (1.0 - e)
}

/// Offset a ray origin `p` with absolute error bound `p_error` along the geometric normal
/// `n` to the side of `w`, far enough that the new ray cannot re-hit the surface it leaves
/// (pbrt-v4 `OffsetRayOrigin`): the offset scales with the error bound, not a fixed epsilon.
#[inline]
pub fn offset_ray_origin(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    offset_ray_origin_to(p, p_error, n, Vec3A::from(w).dot(n.into()) < 0.0)
}

/// [`offset_ray_origin`] for a direction `w` given by its side only: `back` is
/// `w.dot(n) < 0` (a direction on the surface, or NaN, counts as the front), which is all
/// of `w` the offset depends on.
#[inline]
pub fn offset_ray_origin_to(p: Vec3, p_error: Vec3, n: Vec3, back: bool) -> Vec3 {
    // In `Vec3A` lanes: the same IEEE operations per component as in `Vec3`, the dot
    // product summed x, y, then z, so the same bits in fewer instructions.
    let (p, p_error, n) = (Vec3A::from(p), Vec3A::from(p_error), Vec3A::from(n));
    let d = n.abs().dot(p_error);
    let mut offset = d * n;
    if back {
        offset = -offset;
    }
    let po = p + offset;
    // Round away from p so the offset is not lost to rounding (each component written
    // out: a loop over `po[i]` costs a bounds-checked index per access).
    Vec3::new(
        round_away(po.x, offset.x),
        round_away(po.y, offset.y),
        round_away(po.z, offset.z),
    )
}

/// `v` moved one ulp in the direction of the sign of `offset` (not at all for a zero or
/// NaN offset): pbrt-v4's `NextFloatUp` or `NextFloatDown`, value for value (infinities
/// and NaN too), their cases merged: a step away from zero when `v` lies on the side it
/// moves to, towards zero otherwise (fewer instructions than calling either).
#[inline(always)]
fn round_away(v: f32, offset: f32) -> f32 {
    let up = offset > 0.0;
    if !(up || offset < 0.0) {
        return v;
    }
    if v == 0.0 {
        // Either zero steps to the smallest subnormal of the offset's sign.
        return f32::from_bits(if up { 1 } else { 0x8000_0001 });
    }
    // NaN counts as negative moving up and as positive moving down, as in both.
    let outwards = (v > 0.0) == up;
    if outwards && v.is_infinite() {
        return v;
    }
    let bits = v.to_bits();
    f32::from_bits(if outwards { bits + 1 } else { bits - 1 })
}

/// Rec. 709 luminance of a linear RGB colour.
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

#[cfg(test)]
mod tests {
    use super::*;

    // The references for `round_away`: pbrt-v4's NextFloatUp and NextFloatDown.

    /// The next representable f32 above `v` (infinity stays infinity).
    fn next_float_up(v: f32) -> f32 {
        if v.is_infinite() && v > 0.0 {
            return v;
        }
        let v = if v == -0.0 { 0.0 } else { v };
        let bits = v.to_bits();
        let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
        f32::from_bits(bits)
    }

    /// The next representable f32 below `v`.
    fn next_float_down(v: f32) -> f32 {
        if v.is_infinite() && v < 0.0 {
            return v;
        }
        let v = if v == 0.0 { -0.0 } else { v };
        let bits = v.to_bits();
        let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
        f32::from_bits(bits)
    }

    #[test]
    fn next_float_moves_one_ulp() {
        assert!(next_float_up(1.0) > 1.0);
        assert!(next_float_down(1.0) < 1.0);
        assert!(next_float_up(0.0) > 0.0);
        assert!(next_float_down(0.0) < 0.0);
        assert!(next_float_up(-1.0) > -1.0);
    }

    /// `round_away` is `next_float_up` for a positive offset, `next_float_down` for a
    /// negative one and the identity otherwise, bit for bit, at the values where their
    /// cases split (zeros, subnormals, the largest finite, infinities, NaN) and at random
    /// floats of every exponent.
    #[test]
    fn round_away_is_next_float_by_the_sign_of_the_offset() {
        let mut vs = vec![
            0.0,
            -0.0,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MIN_POSITIVE,
            1.0,
            -1.0,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        let mut x = 0x9e37_79b9u32;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            vs.push(f32::from_bits(x));
        }
        let offsets = [1e-7, 2.0, -1e-7, -3.0, 0.0, -0.0, f32::NAN];
        for &v in &vs {
            for &o in &offsets {
                let want = if o > 0.0 {
                    next_float_up(v)
                } else if o < 0.0 {
                    next_float_down(v)
                } else {
                    v
                };
                assert_eq!(round_away(v, o).to_bits(), want.to_bits(), "{v:e} {o}");
            }
        }
    }

    /// The offset as it was written in `Vec3`: the reference for the one in lanes.
    fn offset_ray_origin_scalar(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
        let d = n.abs().dot(p_error);
        let mut offset = d * n;
        if w.dot(n) < 0.0 {
            offset = -offset;
        }
        let po = p + offset;
        Vec3::new(
            round_away(po.x, offset.x),
            round_away(po.y, offset.y),
            round_away(po.z, offset.z),
        )
    }

    /// The offset made in lanes has the bits of the one made component by component:
    /// random points, error bounds, normals (axis-aligned ones too, whose zero components
    /// leave the point where it is) and directions, and directions on the surface.
    #[test]
    fn the_offset_in_lanes_is_the_scalar_offset_bit_for_bit() {
        let mut rng = weft_core::Pcg32::new(5);
        let mut f = move || rng.next_f32() * 2.0 - 1.0;
        for i in 0..20_000 {
            let mut v = |s: f32| Vec3::new(f(), f(), f()) * s;
            let p = v(if i % 3 == 0 { 1e4 } else { 2.0 });
            let e = v(1e-4).abs();
            let n = match i % 4 {
                0 => Vec3::Y * v(1.0).x.signum(),
                1 => Vec3::new(0.0, 0.6, -0.8),
                _ => v(1.0).normalize_or(Vec3::Z),
            };
            let w = if i % 7 == 0 {
                n.any_orthonormal_vector()
            } else {
                v(1.0)
            };
            let (got, want) = (
                offset_ray_origin(p, e, n, w),
                offset_ray_origin_scalar(p, e, n, w),
            );
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            assert_eq!(bits(got), bits(want), "{p} {e} {n} {w}");
        }
    }

    #[test]
    fn offset_leaves_the_error_box() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        let e = Vec3::splat(1e-6);
        let po = offset_ray_origin(p, e, Vec3::Z, Vec3::Z);
        assert!(po.z - p.z >= 1e-6);
        let po = offset_ray_origin(p, e, Vec3::Z, -Vec3::Z);
        assert!(p.z - po.z >= 1e-6);
    }
}
