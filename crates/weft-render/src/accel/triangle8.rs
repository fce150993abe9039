//! The watertight test of [`triangle`](super::triangle) over the lanes of a [`TriBlock`]:
//! on CPUs with AVX2 all eight lanes in one 256-bit operation per step (inside
//! `pulp::x86::V3::vectorize`), elsewhere lane by lane with the scalar test.
//!
//! The AVX2 test does each lane's arithmetic exactly as the scalar test does it (the same
//! IEEE operations on the same operands in the same order, the edge functions in `f64`,
//! no fused multiply-add), so it accepts the same lanes with the same `t` and barycentrics.
//! The one difference is `maxps` for `f32::max` in the error bounds: they differ only on
//! NaN, and a NaN there (in a coordinate or an edge function) makes `det` and so `t` NaN,
//! which the comparison `t < t_max` rejects in both.
//!
//! A closest-hit query tests a node's triangles one after another from the highest mask bit
//! down, each against the range end left by the ones before (the nearest hit so far). The
//! block test uses the range end at the block's start for every lane; the comparisons that
//! read the range end (`t_scaled` against `t_max * det`, `t < t_max`) pass for a smaller
//! range end only if they pass for this one (both sides round monotonically), so the lanes
//! it rejects the sequence rejects too, and the accepted ones are re-compared lane by lane
//! in the sequence's order against the running range end: the same hits as the scalar
//! sequence, equal distances resolved as there (the first lane tested keeps its hit).

use super::blocks::{Lane, TriBlock};
use super::traverse::highest_bit;
use super::triangle::{RayShear, TriangleIntersection, intersect_sheared};

/// The nearest hit among the lanes `lanes` of `block` for range end `t_max`, tested from
/// the highest lane down (each against the nearest hit before it): the lane and the hit.
/// The scalar test lane by lane (the path of CPUs without AVX2).
#[inline(always)]
pub(super) fn closest_portable(
    r: &RayShear,
    t_max: f32,
    block: &TriBlock,
    mut lanes: u32,
) -> Option<(u32, TriangleIntersection)> {
    let mut best = None;
    let mut t_max = t_max;
    while lanes != 0 {
        let l = highest_bit(lanes);
        lanes &= !(1u32 << l);
        if let Some(h) = intersect_sheared(r, t_max, &Lane(block, l as usize)) {
            t_max = h.t;
            best = Some((l, h));
        }
    }
    best
}

/// Whether any of the lanes `lanes` of `block` is hit before `t_max`, lane by lane.
#[inline(always)]
pub(super) fn any_portable(r: &RayShear, t_max: f32, block: &TriBlock, mut lanes: u32) -> bool {
    while lanes != 0 {
        let l = highest_bit(lanes);
        lanes &= !(1u32 << l);
        if intersect_sheared(r, t_max, &Lane(block, l as usize)).is_some() {
            return true;
        }
    }
    false
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx2::{any_v3, closest_v3};

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{
        __m256, __m256d, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ,
    };
    use std::cmp::Ordering;

    use pulp::bytemuck::cast;
    use pulp::x86::V3;

    use super::super::blocks::{LANES, TriBlock};
    use super::super::traverse::highest_bit;
    use super::super::triangle::{RayShear, TriangleIntersection};
    use crate::math::gamma;

    /// The fewest lanes tested with the eight-lane test: fewer are tested one by one
    /// (the eight-lane test costs about as much as two or three scalar ones; both give
    /// the same hits).
    pub(in crate::accel) const SIMD_MIN_LANES: u32 = 3;

    /// The lanes that pass the test for the range end it was given, with the values of
    /// every lane that the comparisons against a range end and the hit read.
    struct Lanes {
        pass: u32,
        det: __m256,
        t_scaled: __m256,
        t: __m256,
        e: [__m256; 3],
        inv_det: __m256,
    }

    /// [`Lanes`] stored, lane by lane.
    struct Stored {
        det: [f32; LANES],
        t_scaled: [f32; LANES],
        t: [f32; LANES],
        e: [[f32; LANES]; 3],
        inv_det: [f32; LANES],
    }

    impl Stored {
        /// Lane `l`'s hit for a range end no larger than the block was tested with: the
        /// scalar test's comparisons against the range end, in its order.
        #[inline(always)]
        fn hit(&self, l: usize, t_max: f32) -> Option<TriangleIntersection> {
            let (det, t_scaled, t) = (self.det[l], self.t_scaled[l], self.t[l]);
            if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
                return None;
            }
            if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
                return None;
            }
            if t.partial_cmp(&t_max) != Some(Ordering::Less) {
                return None;
            }
            let inv_det = self.inv_det[l];
            Some(TriangleIntersection {
                t,
                b: [
                    self.e[0][l] * inv_det,
                    self.e[1][l] * inv_det,
                    self.e[2][l] * inv_det,
                ],
            })
        }
    }

    /// [`closest_portable`](super::closest_portable) with the eight lanes tested at once.
    /// To be called inside `simd.vectorize`.
    #[inline(always)]
    pub(in crate::accel) fn closest_v3(
        simd: V3,
        r: &RayShear,
        t_max: f32,
        block: &TriBlock,
        lanes: u32,
    ) -> Option<(u32, TriangleIntersection)> {
        if lanes.count_ones() < SIMD_MIN_LANES {
            return super::closest_portable(r, t_max, block, lanes);
        }
        let l = test(simd, r, t_max, block, lanes)?;
        let s = Stored {
            det: cast(l.det),
            t_scaled: cast(l.t_scaled),
            t: cast(l.t),
            e: l.e.map(cast),
            inv_det: cast(l.inv_det),
        };
        let mut best = None;
        let mut t_max = t_max;
        let mut pass = l.pass;
        while pass != 0 {
            let i = highest_bit(pass);
            pass &= !(1u32 << i);
            if let Some(h) = s.hit(i as usize, t_max) {
                t_max = h.t;
                best = Some((i, h));
            }
        }
        best
    }

    /// [`any_portable`](super::any_portable) with the eight lanes tested at once. To be
    /// called inside `simd.vectorize`.
    #[inline(always)]
    pub(in crate::accel) fn any_v3(
        simd: V3,
        r: &RayShear,
        t_max: f32,
        block: &TriBlock,
        lanes: u32,
    ) -> bool {
        if lanes.count_ones() < SIMD_MIN_LANES {
            return super::any_portable(r, t_max, block, lanes);
        }
        test(simd, r, t_max, block, lanes).is_some()
    }

    /// The test of the lanes `lanes` for range end `t_max`; `None` when none passes.
    #[inline(always)]
    fn test(simd: V3, r: &RayShear, t_max: f32, block: &TriBlock, lanes: u32) -> Option<Lanes> {
        // The permutation as in `intersect_sheared`: one branch, the same way for a ray.
        match r.k[2] {
            0 => sheared::<1, 2, 0>(simd, r, t_max, block, lanes),
            1 => sheared::<2, 0, 1>(simd, r, t_max, block, lanes),
            _ => sheared::<0, 1, 2>(simd, r, t_max, block, lanes),
        }
    }

    /// The AVX operations the test uses, as methods (a closure that the compiler does not
    /// inline is compiled without AVX, and each intrinsic in it becomes a call).
    #[derive(Clone, Copy)]
    struct Ops(V3);

    impl Ops {
        #[inline(always)]
        fn splat(self, x: f32) -> __m256 {
            self.0.avx._mm256_set1_ps(x)
        }
        #[inline(always)]
        fn add(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_add_ps(a, b)
        }
        #[inline(always)]
        fn sub(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_sub_ps(a, b)
        }
        #[inline(always)]
        fn mul(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_mul_ps(a, b)
        }
        #[inline(always)]
        fn or(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_or_ps(a, b)
        }
        #[inline(always)]
        fn and(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_and_ps(a, b)
        }
        /// The lanes whose mask is set, as bits.
        #[inline(always)]
        fn bits(self, m: __m256) -> u32 {
            self.0.avx._mm256_movemask_ps(m) as u32
        }
        #[inline(always)]
        fn lt(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_cmp_ps::<_CMP_LT_OQ>(a, b)
        }
        #[inline(always)]
        fn gt(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_cmp_ps::<_CMP_GT_OQ>(a, b)
        }
        #[inline(always)]
        fn le(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_cmp_ps::<_CMP_LE_OQ>(a, b)
        }
        #[inline(always)]
        fn ge(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_cmp_ps::<_CMP_GE_OQ>(a, b)
        }
        #[inline(always)]
        fn eq(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_cmp_ps::<_CMP_EQ_OQ>(a, b)
        }
        /// `f32::abs`: the sign bit cleared.
        #[inline(always)]
        fn abs(self, x: __m256) -> __m256 {
            self.0.avx._mm256_andnot_ps(self.splat(-0.0), x)
        }
        /// The largest of three absolute values.
        #[inline(always)]
        fn max_abs(self, a: __m256, b: __m256, c: __m256) -> __m256 {
            let avx = self.0.avx;
            avx._mm256_max_ps(avx._mm256_max_ps(self.abs(a), self.abs(b)), self.abs(c))
        }
        /// Both halves of `x` in f64.
        #[inline(always)]
        fn wide(self, x: __m256) -> [__m256d; 2] {
            let avx = self.0.avx;
            [
                avx._mm256_cvtps_pd(avx._mm256_castps256_ps128(x)),
                avx._mm256_cvtps_pd(avx._mm256_extractf128_ps::<1>(x)),
            ]
        }
        /// `(px * qy - py * qx) as f32` with the products and difference in f64.
        #[inline(always)]
        fn edge(
            self,
            px: [__m256d; 2],
            py: [__m256d; 2],
            qx: [__m256d; 2],
            qy: [__m256d; 2],
        ) -> __m256 {
            let avx = self.0.avx;
            let lo = avx._mm256_cvtpd_ps(avx._mm256_sub_pd(
                avx._mm256_mul_pd(px[0], qy[0]),
                avx._mm256_mul_pd(py[0], qx[0]),
            ));
            let hi = avx._mm256_cvtpd_ps(avx._mm256_sub_pd(
                avx._mm256_mul_pd(px[1], qy[1]),
                avx._mm256_mul_pd(py[1], qx[1]),
            ));
            avx._mm256_set_m128(hi, lo)
        }
        /// Vertex `v` of every lane permuted (the arrays the permutation names), moved to
        /// the ray origin and sheared: `(x, y, z)` with z not yet scaled.
        #[inline(always)]
        fn vertex<const KX: usize, const KY: usize, const KZ: usize>(
            self,
            block: &TriBlock,
            v: usize,
            o: [__m256; 3],
            sx: __m256,
            sy: __m256,
        ) -> (__m256, __m256, __m256) {
            let p = &block.p[v];
            let x = self.sub(cast(p[KX]), o[0]);
            let y = self.sub(cast(p[KY]), o[1]);
            let z = self.sub(cast(p[KZ]), o[2]);
            (
                self.add(x, self.mul(sx, z)),
                self.add(y, self.mul(sy, z)),
                z,
            )
        }
    }

    /// The scalar `sheared` of every lane at once, operation for operation.
    #[inline(always)]
    fn sheared<const KX: usize, const KY: usize, const KZ: usize>(
        simd: V3,
        r: &RayShear,
        t_max: f32,
        block: &TriBlock,
        lanes: u32,
    ) -> Option<Lanes> {
        let x = Ops(simd);
        let zero = x.splat(0.0);

        // Permute (the arrays this ray's permutation names), translate, shear.
        let o = [x.splat(r.o[0]), x.splat(r.o[1]), x.splat(r.o[2])];
        let (sx, sy, sz) = (x.splat(r.s.x), x.splat(r.s.y), x.splat(r.s.z));
        let (ax, ay, az) = x.vertex::<KX, KY, KZ>(block, 0, o, sx, sy);
        let (bx, by, bz) = x.vertex::<KX, KY, KZ>(block, 1, o, sx, sy);
        let (cx, cy, cz) = x.vertex::<KX, KY, KZ>(block, 2, o, sx, sy);

        // Edge functions in f64 (exact products, one rounding of the difference, then
        // to f32), four lanes per 256-bit half.
        let (ax2, ay2, bx2, by2) = (x.wide(ax), x.wide(ay), x.wide(bx), x.wide(by));
        let (cx2, cy2) = (x.wide(cx), x.wide(cy));
        let e0 = x.edge(bx2, by2, cx2, cy2);
        let e1 = x.edge(cx2, cy2, ax2, ay2);
        let e2 = x.edge(ax2, ay2, bx2, by2);
        let negative = x.or(x.or(x.lt(e0, zero), x.lt(e1, zero)), x.lt(e2, zero));
        let positive = x.or(x.or(x.gt(e0, zero), x.gt(e1, zero)), x.gt(e2, zero));
        let det = x.add(x.add(e0, e1), e2);
        let mut pass = lanes & !x.bits(x.or(x.and(negative, positive), x.eq(det, zero)));
        if pass == 0 {
            return None;
        }

        // Scaled distance against the range, then the distance.
        let (az, bz, cz) = (x.mul(az, sz), x.mul(bz, sz), x.mul(cz, sz));
        let t_scaled = x.add(x.add(x.mul(e0, az), x.mul(e1, bz)), x.mul(e2, cz));
        let t_max_v = x.splat(t_max);
        let t_max_det = x.mul(t_max_v, det);
        let below = x.and(
            x.lt(det, zero),
            x.or(x.ge(t_scaled, zero), x.lt(t_scaled, t_max_det)),
        );
        let above = x.and(
            x.gt(det, zero),
            x.or(x.le(t_scaled, zero), x.gt(t_scaled, t_max_det)),
        );
        let inv_det = simd.avx._mm256_div_ps(x.splat(1.0), det);
        let t = x.mul(t_scaled, inv_det);
        pass &= !x.bits(x.or(below, above)) & x.bits(x.lt(t, t_max_v));
        if pass == 0 {
            return None;
        }

        // The conservative bound on the error of t.
        let max_zt = x.max_abs(az, bz, cz);
        let delta_z = x.mul(x.splat(gamma(3)), max_zt);
        let max_xt = x.max_abs(ax, bx, cx);
        let max_yt = x.max_abs(ay, by, cy);
        let delta_x = x.mul(x.splat(gamma(5)), x.add(max_xt, max_zt));
        let delta_y = x.mul(x.splat(gamma(5)), x.add(max_yt, max_zt));
        let delta_e = x.mul(
            x.splat(2.0),
            x.add(
                x.add(
                    x.mul(x.mul(x.splat(gamma(2)), max_xt), max_yt),
                    x.mul(delta_y, max_xt),
                ),
                x.mul(delta_x, max_yt),
            ),
        );
        let max_e = x.max_abs(e0, e1, e2);
        let delta_t = x.mul(
            x.mul(
                x.splat(3.0),
                x.add(
                    x.add(
                        x.mul(x.mul(x.splat(gamma(3)), max_e), max_zt),
                        x.mul(delta_e, max_zt),
                    ),
                    x.mul(delta_z, max_e),
                ),
            ),
            x.abs(inv_det),
        );
        pass &= !x.bits(x.le(t, delta_t));
        (pass != 0).then_some(Lanes {
            pass,
            det,
            t_scaled,
            t,
            e: [e0, e1, e2],
            inv_det,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::blocks::LANES;
    use glam::Vec3A;

    /// xorshift64*: a fixed stream of test values.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
        }
        fn signed(&mut self) -> f32 {
            2.0 * self.next() - 1.0
        }
        fn vec(&mut self) -> Vec3A {
            Vec3A::new(self.signed(), self.signed(), self.signed())
        }
    }

    /// A block of triangles around the ray `o + t d`: random ones near it, two that
    /// share an edge the ray crosses, a copy of another lane (the same distance), a
    /// degenerate one, a far one; some lanes hit, some miss, some behind the origin.
    fn block_around(rng: &mut Rng, o: Vec3A, d: Vec3A) -> TriBlock {
        let mut tris = [[Vec3A::ZERO; 3]; LANES];
        for tri in tris.iter_mut() {
            let c = o + d * (4.0 * rng.signed() + 1.0) + rng.vec() * 0.2;
            let s = 0.05 + rng.next();
            *tri = [c + rng.vec() * s, c + rng.vec() * s, c + rng.vec() * s];
        }
        // Lanes 1 and 2 share the edge (p, q), which the ray crosses at t = 2.
        let mid = o + d * 2.0;
        let (u, w) = (rng.vec().cross(d.into()), rng.vec());
        let (p, q) = (mid + u * 0.3, mid - u * 0.3);
        tris[1] = [p, q, mid + w];
        tris[2] = [q, p, mid - w];
        // Lane 5 is lane 3 again; lane 6 is a point; lane 7 is far along the ray.
        tris[5] = tris[3];
        tris[6] = [mid; 3];
        let far = o + d * 1e4;
        tris[7] = [far + u, far - u, far + w * 3.0];
        let mut b = TriBlock {
            p: [[[0.0; LANES]; 3]; 3],
        };
        for (l, tri) in tris.iter().enumerate() {
            for (v, corner) in tri.iter().enumerate() {
                for axis in 0..3 {
                    b.p[v][axis][l] = corner[axis];
                }
            }
        }
        b
    }

    #[test]
    fn the_avx2_block_test_is_the_scalar_test_lane_for_lane() {
        #[cfg(target_arch = "x86_64")]
        {
            let Some(simd) = pulp::x86::V3::try_new() else {
                eprintln!("no AVX2 here: only the portable path exists");
                return;
            };
            let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
            let key = |h: Option<(u32, TriangleIntersection)>| {
                h.map(|(l, h)| (l, h.t.to_bits(), h.b.map(f32::to_bits)))
            };
            let (mut hits, mut misses, mut ties) = (0, 0, 0);
            for case in 0..6000 {
                let o = rng.vec() * 10.0;
                // Every permutation: the direction mostly along axis `case % 3`.
                let mut d = rng.vec() * 0.7;
                d[case % 3] = if rng.next() < 0.5 { -1.0 } else { 1.0 };
                let Some(r) = RayShear::new(o, d) else {
                    continue;
                };
                let block = block_around(&mut rng, o, d);
                let t_max = match case % 4 {
                    0 => f32::INFINITY,
                    1 => 2.0,
                    _ => 8.0 * rng.next(),
                };
                let lanes = match case % 5 {
                    0 => 0xff,
                    1 => 0b0010_1000,
                    2 => 0b0000_0110,
                    _ => (rng.next() * 256.0) as u32 | 1,
                };
                let want = closest_portable(&r, t_max, &block, lanes);
                let got = simd.vectorize(|| closest_v3(simd, &r, t_max, &block, lanes));
                assert_eq!(key(got), key(want), "case {case}");
                let any = simd.vectorize(|| any_v3(simd, &r, t_max, &block, lanes));
                assert_eq!(any, any_portable(&r, t_max, &block, lanes), "case {case}");
                // Each lane alone is the scalar test of its triangle.
                for l in 0..LANES as u32 {
                    let alone = simd.vectorize(|| closest_v3(simd, &r, t_max, &block, 1 << l));
                    let scalar = intersect_sheared(&r, t_max, &block.lane(l as usize));
                    assert_eq!(key(alone), key(scalar.map(|h| (l, h))), "case {case} {l}");
                }
                match want {
                    Some((5, _)) if lanes & 8 != 0 => ties += 1,
                    Some(_) => hits += 1,
                    None => misses += 1,
                }
            }
            // Hits, misses and the tie of lanes 3 and 5 all occur.
            assert!(
                hits > 1000 && misses > 500 && ties > 50,
                "{hits} {misses} {ties}"
            );
        }
    }

    #[test]
    fn equal_distances_keep_the_first_lane_tested() {
        // The same triangle in lanes 2 and 5, hit at t = 1: lanes are tested from the
        // highest down and a later hit must be strictly nearer, so lane 5 keeps it.
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut block = TriBlock {
            p: [[[0.0; LANES]; 3]; 3],
        };
        for l in [2, 5] {
            for (v, corner) in tri.iter().enumerate() {
                for axis in 0..3 {
                    block.p[v][axis][l] = corner[axis];
                }
            }
        }
        let r = RayShear::new(Vec3A::new(0.25, 0.25, 1.0), -Vec3A::Z).unwrap();
        let (l, h) = closest_portable(&r, f32::INFINITY, &block, 0b0010_0100).unwrap();
        assert_eq!((l, h.t), (5, 1.0));
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = pulp::x86::V3::try_new() {
            let got = simd.vectorize(|| closest_v3(simd, &r, f32::INFINITY, &block, 0b0010_0100));
            assert_eq!(got.map(|(l, h)| (l, h.t)), Some((5, 1.0)));
        }
        // Lane 2 alone still hits; beyond the range end neither does.
        assert_eq!(
            closest_portable(&r, f32::INFINITY, &block, 0b100)
                .unwrap()
                .0,
            2
        );
        assert!(!any_portable(&r, 1.0, &block, 0b0010_0100));
    }
}
