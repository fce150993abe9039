//! The scattering of quadrature nodes (spec sections 2, 2.1-2.3), written once for any
//! [`Lane`] type: `Lanes<W>` evaluates `W` nodes at once (the far field, at the width of
//! the level `simd` dispatches to; the lanes of one vector may belong to either thread
//! set), `f32` one node (the weave's point model), with the same bits per node when both
//! fuse their multiply-adds alike (`FUSE`).
//!
//! Per node the kernel takes two square roots for the normal-plane projection lengths and
//! one reciprocal for their product; one polynomial in `cos(phi_d)` for the blend of M
//! ([`BLEND_COS`]: no `acos`, no `exp`), one `atan2` for `theta_h` (without its sign, which
//! the even lobes ignore) and two `exp` for the lobes. What does not change from node to
//! node is taken once per pair and set ([`PairLanes`]): a node's frame is its set's turned
//! about the binormal, so the lengths of the `(t, n_t)`-plane projections, the angle
//! `psi_d` between them and with it P's blend are the same at every node of a set. The
//! Fresnel terms are written in `1 / eta^2` with one division each (see
//! [`fresnel_exact_ratio`]), so the exit's Bravais index needs neither a square root nor a
//! division of its own, and one division serves both `1 / cos^2(theta_d)` and the volume
//! term's `1 / (cos(theta_i) + cos(theta_o))`: five divisions and six square roots in all.
//! The polynomials are evaluated in Estrin's form, the constants `1/2` and `log2(e)` of the
//! exponentials are folded into their callers' constants, and the terms' reciprocal is
//! taken while the weight's chain runs: the kernel's time is the latency of its longest
//! chain of dependent operations (see `docs/performance.md`). The multiply-adds
//! (`lanes::mad`) are fused where the lane type says so (`FUSE`, from `Lane::FUSED`: the
//! AVX levels), else rounded twice.

use crate::fastmath::{atan2_abs_mad, exp2_neg_nearest_mad};
use crate::lanes::{Lane, mad, msub, nmad};

/// Width of the shadowing/masking and reweighting blend `u(x)` (spec section 2.2): 20
/// degrees, the width [`BLEND_COS`] is fitted for (its test takes it from here).
#[cfg(test)]
const SIGMA_U: f32 = 20.0 * std::f32::consts::PI / 180.0;
/// Lower clamp of the volume term's denominator `cos(theta_i) + cos(theta_o)`.
const MIN_COS_SUM: f32 = 1e-4;
/// Lower clamp of `cos^2(theta_d)`; only guards f32 underflow at directions within about
/// 1e-15 rad of the thread tangent, where the node's weight `cos(theta_i)` vanishes too.
const MIN_COS2_THETA_D: f32 = 1e-30;
/// Lower clamp of each projection length before the products whose reciprocals the
/// kernel takes (the products stay at least 1e-36, far from f32 underflow). A numerator
/// divided by such a length is at most the length itself, so a zero length gives the
/// spec's convention cos = 0 (section 2); lengths below 1e-18, directions within 1e-18
/// rad of the thread tangent or binormal, are the only ones it changes.
const MIN_LENGTH: f32 = 1e-18;
/// Lower clamp of `1 / eta'^2` at the exit as `cos(theta_o) -> 0`, where `eta' -> inf`
/// and `F_r -> 1`: it caps `eta'` at 1e15, which changes `F_r` by less than
/// `2e-15 / cos(phi_o)`.
const MIN_INV_ETA2: f32 = 1e-30;

/// The constants of one thread set that the kernel needs, one value per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SetLanes<L> {
    /// `eta^2`, for the exit's Bravais index.
    pub eta2: L,
    /// `1 / eta^2`, for the entry's exact Fresnel term.
    pub inv_eta2: L,
    /// Schlick's `F0 = ((eta - 1) / (eta + 1))^2`.
    pub f0: L,
    /// `k_d` and `1 - k_d`.
    pub kd: L,
    pub one_minus_kd: L,
    /// The lobes `g(gamma, theta_h) = norm exp(-theta_h^2 / (2 gamma^2))` (surface,
    /// volume), as `norm 2^(a^2 exp2_scale)` of `a = 2 theta_h`: `exp2_scale = -log2(e) /
    /// (8 gamma^2)`, so that the kernel needs no multiplications by 1/2 and `log2(e)`.
    pub norm: [L; 2],
    pub exp2_scale: [L; 2],
}

/// A direction in a thread set's frame `(d, e, n)`, one per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DirLanes<L> {
    pub d: L,
    pub e: L,
    pub z: L,
}

/// What the kernel needs of a pair (wi, wo) that is the same at every node of a set, one
/// per lane (from [`PairLanes::of`] of the lane's set).
///
/// A node's frame `(t, n_t, b)` is its set's `(d, n, e)` turned about `e = b` by the
/// node's offset, so the projections of both directions on the `(t, n_t)` plane are
/// those on the `(d, n)` plane, turned by the same angle: their lengths `len_i`, `len_o`
/// and the angle `psi_d` between them (spec section 2.3) are the same at every node, and
/// so is the visible-length blend `u(psi_d)`. Only `P_i = cos(psi_i)` and `P_o` change
/// from node to node.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairLanes<L> {
    /// `1 / len_i` and `1 / len_o` (the lengths at least `MIN_LENGTH`).
    pub inv_len: [L; 2],
    /// `u(psi_d)`.
    pub blend_psi: L,
}

impl PairLanes<f32> {
    /// The pair's constants in one set's frame.
    #[inline(always)]
    pub fn of(wi: &DirLanes<f32>, wo: &DirLanes<f32>) -> PairLanes<f32> {
        let inv_len = |w: &DirLanes<f32>| 1.0 / (w.d * w.d + w.z * w.z).sqrt().max(MIN_LENGTH);
        let (inv_i, inv_o) = (inv_len(wi), inv_len(wo));
        // cos(psi_d) = (it ot + in on) / (len_i len_o), at the node of offset 0.
        let cos_psi_d = (wi.d * wo.d + wi.z * wo.z) * (inv_i * inv_o);
        PairLanes {
            inv_len: [inv_i, inv_o],
            blend_psi: blend_cos::<f32, false>(cos_psi_d),
        }
    }
}

/// The blend `u(acos(c)) = exp(-acos(c)^2 / (2 sigma^2))` of spec sections 2.2 and 2.3 as
/// `(1 + c)^2 q(c)` with `q` a polynomial of degree 15 in the cosine `c` on [-1, 1], lowest
/// coefficient first: `acos(c)^2` is smooth at `c = 1` (about `2 (1 - c)`), and towards
/// `c = -1`, where it is not, `u` is below 1e-7 (2.6e-18 at -1). The factor `(1 + c)^2`
/// makes the error vanish there too: `u` multiplies `min(a, b) - a b` in M and P, which
/// can be a thousand times `a b` (both directions grazing), so an error of 1e-8 at `phi_d
/// = pi` would move F by 1e-5 relative (the no-weave goldens hold such a pair). A weighted
/// least-squares fit at Chebyshev points (Lawson's iteration towards minimax of the
/// absolute error of `u`, f64), the coefficients rounded to f32: error 3.6e-9 in f64,
/// below [`BLEND_COS_ERROR`] evaluated in f32 (fused or not), and below 1e-9 on [-1, -0.9].
/// All coefficients are positive. It replaces an `acos` (a square root and a polynomial)
/// and an exponential (a polynomial and a scaling) in a row on the kernel's longest chain.
const BLEND_COS: [f32; 16] = [
    4.006_615_2e-5,
    0.000_436_371_5,
    0.002_251_909_3,
    0.007_332_866,
    0.016_924_73,
    0.029_473_325,
    0.040_301_57,
    0.044_550_41,
    0.040_454_365,
    0.030_297_512,
    0.019_311_825,
    0.011_022_588,
    0.004_969_177_3,
    0.001_488_204_9,
    0.000_744_836_2,
    0.000_400_242_05,
];

/// The largest absolute error of [`blend_cos`] against `exp(-acos(c)^2 / (2 sigma^2))`
/// in f64 over [-1, 1] (a test checks it at 2^20 + 1 points, fused and not).
#[cfg(test)]
const BLEND_COS_ERROR: f64 = 6e-7;

/// `u(acos(c))` of [`BLEND_COS`], `q` in Estrin's form (four levels of a multiply-add
/// deep), `c` clamped to [-1, 1] (rounding can leave it just outside); the multiply-adds
/// fused if `FUSE`.
#[inline(always)]
fn blend_cos<L: Lane, const FUSE: bool>(c: L) -> L {
    let m = mad::<L, FUSE>;
    let s = L::splat;
    let x = c.min(s(1.0)).fast_max(s(-1.0));
    let k = |j: usize| s(BLEND_COS[j]);
    // Written out: `array::from_fn` here was not inlined (three times the kernel's time).
    let (x2, one_plus) = (x * x, s(1.0) + x);
    let (p0, p1, p2, p3) = (
        m(k(1), x, k(0)),
        m(k(3), x, k(2)),
        m(k(5), x, k(4)),
        m(k(7), x, k(6)),
    );
    let (p4, p5, p6, p7) = (
        m(k(9), x, k(8)),
        m(k(11), x, k(10)),
        m(k(13), x, k(12)),
        m(k(15), x, k(14)),
    );
    let (x4, factor) = (x2 * x2, one_plus * one_plus);
    let (q0, q1, q2, q3) = (m(p1, x2, p0), m(p3, x2, p2), m(p5, x2, p4), m(p7, x2, p6));
    let (r0, r1) = (m(q1, x4, q0), m(q3, x4, q2));
    factor * m(r1, x4 * x4, r0)
}

/// `c ((1 - u) a b + u min(a, b))`, the shape shared by M and P (times a factor `c`), as
/// `c a b + u c (min(a, b) - a b)`: both products are ready before the blend `u`, which
/// is the end of a long chain (the blend's polynomial).
#[inline(always)]
fn mix<L: Lane, const FUSE: bool>(u: L, a: L, b: L, c: L) -> L {
    let ab = a * b;
    let (cab, cd) = (c * ab, c * (a.fast_min(b) - ab));
    mad::<L, FUSE>(u, cd, cab)
}

/// The exact unpolarised Fresnel reflectance `F_r(eta, c)` of spec section 2.1, from
/// `nu = 1 / eta^2` (at least [`MIN_INV_ETA2`]) and the incidence cosine `c` in [0, 1].
///
/// With `g = eta cos(theta_t) = sqrt(eta^2 - 1 + c^2)` the textbook amplitudes are
/// `r_s = (c - g) / (c + g)` and `r_p = (eta^2 c - g) / (eta^2 c + g)`; dividing both
/// fractions by `eta^2` gives them in `h = g / eta^2 = sqrt(nu (1 - nu (1 - c^2)))`:
/// `r_s = (c nu - h) / (c nu + h)`, `r_p = (c - h) / (c + h)`, which stay finite as
/// `eta -> inf` (`nu -> 0`), over the one denominator `(c nu + h) (c + h) >= h^2 >= nu
/// (1 - nu)`. `c = 0` gives `r_s = r_p = -1`, so `F_r = 1`.
#[cfg(test)]
fn fresnel_exact(nu: f32, c: f32) -> f32 {
    fresnel_exact_ratio::<f32, false>(nu, 1.0, c, c * c)
}

/// The exact Fresnel reflectance of [`fresnel_exact`] for `nu = n / d` (`n >= MIN_INV_ETA2
/// d`, `d > 0`) without the division: both amplitudes' fractions multiplied by `d`, in `H
/// = h d = sqrt(n (d - n (1 - c^2)))`, are `r_s = (c n - H) / (c n + H)` and `r_p = (c d -
/// H) / (c d + H)`. `H^2` is taken as `n (d - n) + n^2 c^2`, whose two products do not
/// wait for `c2`: one multiply-add between `c2` and the square root. `c2` is `c^2`, which
/// a caller may have before `c` (the square root it is taken from then runs beside this
/// one). The multiply-adds fused if `FUSE`.
#[inline(always)]
fn fresnel_exact_ratio<L: Lane, const FUSE: bool>(n: L, d: L, c: L, c2: L) -> L {
    let (m, ms) = (mad::<L, FUSE>, msub::<L, FUSE>);
    let one = L::splat(1.0);
    let h = m(n * n, c2, n * (d - n)).sqrt();
    let (s_plus, p_plus) = (m(c, n, h), m(c, d, h));
    let q = one / (s_plus * p_plus);
    let rs = ms(c, n, h) * p_plus * q;
    let rp = ms(c, d, h) * s_plus * q;
    L::splat(0.5) * m(rs, rs, rp * rp)
}

/// Schlick's `F0 + (1 - F0) (1 - c)^5`, `c` in [0, 1].
#[inline(always)]
fn fresnel_schlick<L: Lane>(f0: L, c: L) -> L {
    let one = L::splat(1.0);
    let m = one - c;
    let m2 = m * m;
    f0 + (one - f0) * m2 * m2 * m
}

/// The scattering of the nodes of offsets `a` (given as `cos(a)` and `sin(a)`, one node
/// per lane) with their sets' constants `set`, for the pair (wi, wo) in each lane's set
/// frame: `(P M cos(theta_i) f_surface / cos^2(theta_d), P M cos(theta_i) f_volume /
/// (A cos^2(theta_d)), P_o)` per lane (spec sections 2-4).
///
/// Branch-free: it evaluates every term and keeps `f_s` only where `P M cos(theta_i) > 0`,
/// which is the spec's rule that such a node contributes 0.
#[inline(always)]
pub(crate) fn node_lanes<L: Lane, const SCHLICK: bool, const FUSE: bool>(
    set: &SetLanes<L>,
    cos_a: L,
    sin_a: L,
    wi: DirLanes<L>,
    wo: DirLanes<L>,
    pair: &PairLanes<L>,
) -> [L; 3] {
    let s = L::splat;
    let (m, nm) = (mad::<L, FUSE>, nmad::<L, FUSE>);
    let (zero, one, half) = (s(0.0), s(1.0), s(0.5));
    // Both directions in the node's frame (t, n_t, b), as `NodeFrame::to_node`. (`c z -
    // s d` is `-s d + c z` bit for bit, and needs no negation, which `wide` computes as
    // `0 - x`: +0 for +0, where IEEE negation gives -0.) Not fused, nor the sums of
    // `theta_h` and `theta_d` below: near the thread's tangent (`wi` and `wo` both within
    // about 1e-3 of it, on opposite sides) `cos^2(theta_d)` is a difference of numbers
    // near 1 whose result is about 1e-6, and a change of one unit in the last place of
    // `it` moves it, and F, by percents. Those are the operations of the recorded
    // no-weave goldens of `weft bsdf eval` (`crates/weft-cli/tests/data/no-weave`), kept.
    let it = cos_a * wi.d + sin_a * wi.z;
    let in_ = cos_a * wi.z - sin_a * wi.d;
    let ib = wi.e;
    let ot = cos_a * wo.d + sin_a * wo.z;
    let on = cos_a * wo.z - sin_a * wo.d;
    let ob = wo.e;

    // The normal-plane projections have lengths cos(theta). Longitudinal half and
    // difference angles from sin(theta) = w.t and cos(theta): one atan2 for
    // |theta_i + theta_o| (the lobes are even in theta_h), and the half-angle identity for
    // theta_d (theta_d lies in [-pi/2, pi/2], where the cosine is the non-negative root).
    // Computed first, so that the node-frame components die early.
    let cos2_theta_o = m(on, on, ob * ob);
    let (cos_theta_i, cos_theta_o) = (m(in_, in_, ib * ib).sqrt(), cos2_theta_o.sqrt());
    let (cc, it_ot) = (cos_theta_i * cos_theta_o, it * ot);
    // 2 theta_h (the lobes' constants take the factor 1/2, see `SetLanes::exp2_scale`).
    let two_theta_h =
        atan2_abs_mad::<L, FUSE>((it * cos_theta_o + cos_theta_i * ot).abs(), cc - it_ot);
    let cos2_theta_d = (half * (one + cc + it_ot)).fast_max(zero);
    // The exit's Bravais index eta'(theta_o): 1 / eta'^2 = cos^2(theta_o) / (eta^2 -
    // sin^2(theta_o)), where eta^2 - sin^2 >= eta^2 - 1 > 0, kept as numerator and
    // denominator (the ratio at least MIN_INV_ETA2).
    let exit_den = nm(ot, ot, set.eta2);
    let exit_num = cos2_theta_o.fast_max(exit_den * s(MIN_INV_ETA2));
    let a2 = two_theta_h * two_theta_h;
    let surface_lobe = set.norm[0] * exp2_neg_nearest_mad::<L, FUSE>(a2 * set.exp2_scale[0]);
    let volume_lobe = set.norm[1] * exp2_neg_nearest_mad::<L, FUSE>(a2 * set.exp2_scale[1]);

    // Reweighting by visible length (2.3) from the (t, n_t)-plane projections, whose
    // lengths and blend are the pair's (`PairLanes`): P_i = in / len_i, P_o = on / len_o.
    let p_i = (in_ * pair.inv_len[0]).fast_max(zero);
    let p_o = (on * pair.inv_len[1]).fast_max(zero);
    let visible = mix::<L, FUSE>(pair.blend_psi, p_i, p_o, one);

    // Shadowing and masking (2.2) from the normal-plane projections, the same way.
    let (cos_i, cos_o) = (
        cos_theta_i.fast_max(s(MIN_LENGTH)),
        cos_theta_o.fast_max(s(MIN_LENGTH)),
    );
    let inv_cos = one / (cos_i * cos_o);
    let m_i = (in_ * cos_o * inv_cos).fast_max(zero);
    let m_o = (on * cos_i * inv_cos).fast_max(zero);
    // In [-1, 1] up to rounding: the blend clamps, and the half-angle cosine below is clamped.
    let cos_phi_d = m(in_, on, ib * ob) * inv_cos;
    let weight = visible * mix::<L, FUSE>(blend_cos::<L, FUSE>(cos_phi_d), m_i, m_o, cos_theta_i);
    let cos2_half_phi_d = m(half, cos_phi_d, half).fast_max(zero);
    let cos_half_phi_d = cos2_half_phi_d.sqrt();
    let cos_g = cos2_theta_d.sqrt() * cos_half_phi_d;

    // Entry at the surface term's incidence, exit at incidence phi_o.
    let (fr_in, fr_out) = if SCHLICK {
        // eta' = 1 / r with r = sqrt(1 / eta'^2): (eta' - 1) / (eta' + 1) = (1 - r) / (1 + r).
        let r = (exit_num / exit_den).sqrt();
        let f0_exit = (one - r) / (one + r);
        (
            fresnel_schlick(set.f0, cos_g.fast_min(one)),
            fresnel_schlick(f0_exit * f0_exit, m_o.fast_min(one)),
        )
    } else {
        (
            // cos_g^2 from the squares: the Fresnel term's square root need not wait for
            // the two that give cos_g.
            fresnel_exact_ratio::<L, FUSE>(
                set.inv_eta2,
                one,
                cos_g,
                cos2_theta_d * cos2_half_phi_d,
            ),
            fresnel_exact_ratio::<L, FUSE>(exit_num, exit_den, m_o, m_o * m_o),
        )
    };

    // Surface reflection, white, and volume scattering (2.1).
    let f_surface = fr_in * cos_half_phi_d * surface_lobe;
    let f_volume = (one - fr_in) * (one - fr_out) * m(set.one_minus_kd, volume_lobe, set.kd);

    // k = weight / (cos^2(theta_d) (cos(theta_i) + cos(theta_o))), both clamped: the
    // product of the clamps is at least 1e-34, far from f32 underflow. The reciprocal is
    // taken while the weight's chain runs, and multiplied into the terms before it.
    let cos_sum = (cos_theta_i + cos_theta_o).fast_max(s(MIN_COS_SUM));
    let inv_den = one / (cos2_theta_d.fast_max(s(MIN_COS2_THETA_D)) * cos_sum);
    let (surface, volume) = (inv_den * cos_sum * f_surface, inv_den * f_volume);
    let positive = weight.gt(zero);
    [
        L::select(positive, weight * surface, zero),
        L::select(positive, weight * volume, zero),
        p_o,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use crate::curve::Node;
    use crate::frame::SetDir;
    use crate::params::Quadrature;
    use crate::simd::{Dispatch, LaneOp, SimdLevel};
    use crate::thread::ThreadSet;

    fn fr_reference(eta: f64, c: f64) -> f64 {
        // The textbook form, in f64.
        let sin2_t = (1.0 - c * c) / (eta * eta);
        let cos_t = (1.0 - sin2_t).sqrt();
        let rs = (c - eta * cos_t) / (c + eta * cos_t);
        let rp = (eta * c - cos_t) / (eta * c + cos_t);
        0.5 * (rs * rs + rp * rp)
    }

    #[test]
    fn fresnel_in_inverse_square_index_is_the_textbook_reflectance() {
        // (Towards eta = 1 both this form and the textbook one lose digits in f32 at
        // grazing incidence, 1 - nu (1 - c^2) and 1 - sin^2(theta_t) alike.)
        for eta in [1.05f64, 1.345, 1.5, 2.4, 10.0, 1e4] {
            let nu = (1.0 / (eta * eta)) as f32;
            // The index that nu stands for once rounded to f32.
            let eta = 1.0 / f64::from(nu).sqrt();
            for k in 0..=100 {
                let c = f64::from(k) / 100.0;
                let got = f64::from(fresnel_exact(nu, c as f32));
                let want = fr_reference(eta, c);
                assert!(
                    (got - want).abs() < 2e-6,
                    "eta {eta} c {c}: {got} vs {want}"
                );
            }
        }
        // eta -> infinity reflects everything, at grazing incidence exactly.
        assert_eq!(fresnel_exact(MIN_INV_ETA2, 0.0), 1.0);
        for c in [1e-6, 0.5, 1.0] {
            assert!(fresnel_exact(MIN_INV_ETA2, c) >= 1.0 - 1e-7, "{c}");
        }
    }

    #[test]
    fn fresnel_of_a_ratio_is_the_textbook_reflectance() {
        // nu = n / d with d far from 1, as at the exit (d = eta^2 - sin^2(theta_o)).
        for (n, d) in [(0.25f32, 1.8f32), (0.9, 2.0), (1e-3, 0.1), (0.5, 0.6)] {
            let eta = (f64::from(d) / f64::from(n)).sqrt();
            for k in 0..=100 {
                let c = k as f32 / 100.0;
                let got = f64::from(fresnel_exact_ratio::<f32, false>(n, d, c, c * c));
                let want = fr_reference(eta, f64::from(c));
                assert!(
                    (got - want).abs() < 2e-6,
                    "n {n} d {d} c {c}: {got} vs {want}"
                );
            }
        }
        // The exit's clamp n = MIN_INV_ETA2 d at grazing incidence: no 0 / 0, and F = 1
        // up to rounding.
        let f = fresnel_exact_ratio::<f32, false>(MIN_INV_ETA2 * 0.1, 0.1, 0.0, 0.0);
        assert!((f - 1.0).abs() < 1e-6, "{f}");
    }

    /// The pair's constants (`PairLanes::of`, taken in the set frame) are the ones of
    /// spec section 2.3 at every node: the lengths of both projections on the node's
    /// `(t, n_t)` plane and the angle `psi_d` between them, computed in f64 in each node's
    /// own frame.
    #[test]
    fn the_pair_constants_hold_at_every_node() {
        let dirs = directions();
        for &wi in &dirs {
            for &wo in &dirs {
                let (i, o) = (SetDir::new(0, wi), SetDir::new(0, wo));
                let p = PairLanes::of(&dir(i), &dir(o));
                for k in 0..=36 {
                    let a = (-90.0 + 5.0 * f64::from(k)).to_radians();
                    let (s, c) = a.sin_cos();
                    let node = |w: SetDir| {
                        let (d, z) = (f64::from(w.d), f64::from(w.z));
                        (c * d + s * z, c * z - s * d)
                    };
                    let ((it, in_), (ot, on)) = (node(i), node(o));
                    let (li, lo) = (it.hypot(in_), ot.hypot(on));
                    if li < 1e-3 || lo < 1e-3 {
                        continue;
                    }
                    let psi = ((it * ot + in_ * on) / (li * lo)).clamp(-1.0, 1.0).acos();
                    let sigma = f64::from(SIGMA_U);
                    let u = (-psi * psi / (2.0 * sigma * sigma)).exp();
                    let rel = |got: f32, want: f64| (f64::from(got) - want).abs() / want;
                    assert!(rel(p.inv_len[0], 1.0 / li) < 1e-6, "{wi} {wo} at {a}");
                    assert!(rel(p.inv_len[1], 1.0 / lo) < 1e-6, "{wi} {wo} at {a}");
                    assert!(
                        (f64::from(p.blend_psi) - u).abs() < 2e-6,
                        "{wi} {wo} at {a}: u {} vs {u}",
                        p.blend_psi
                    );
                }
            }
        }
    }

    /// The blend's polynomial holds its stated error at 2^20 + 1 points of [-1, 1] against
    /// `exp(-acos(c)^2 / (2 sigma^2))` of the f64 library, evaluated fused and not; it is
    /// 1 at `c = 1` and about 0 at `c = -1` (the spec's u(0) and u(pi)).
    #[test]
    fn the_blend_polynomial_holds_its_stated_error() {
        let sigma = f64::from(SIGMA_U);
        let u = |c: f64| (-c.acos().powi(2) / (2.0 * sigma * sigma)).exp();
        let mut worst = [0.0f64; 2];
        const STEPS: u32 = 1 << 20;
        for k in 0..=STEPS {
            let c = (-1.0 + 2.0 * f64::from(k) / f64::from(STEPS)) as f32;
            let want = u(f64::from(c));
            let got = [blend_cos::<f32, false>(c), blend_cos::<f32, true>(c)];
            for (w, g) in worst.iter_mut().zip(got) {
                *w = w.max((f64::from(g) - want).abs());
            }
        }
        assert!(
            worst.iter().all(|&w| w < BLEND_COS_ERROR),
            "worst errors {worst:?}"
        );
        // Near -1, where u is below 1e-13, the error is below 1e-9.
        for k in 0..=1000 {
            let c = -1.0 + 1e-4 * k as f32;
            let got = f64::from(blend_cos::<f32, false>(c));
            assert!((got - u(f64::from(c))).abs() < 1e-9, "{c}: {got}");
        }
        // Outside [-1, 1] by rounding: clamped.
        assert_eq!(
            blend_cos::<f32, false>(1.0 + 1e-6),
            blend_cos::<f32, false>(1.0)
        );
        assert!((f64::from(blend_cos::<f32, false>(1.0)) - 1.0).abs() < BLEND_COS_ERROR);
        assert!(f64::from(blend_cos::<f32, false>(-1.0)).abs() < BLEND_COS_ERROR);
        println!("blend polynomial: worst errors {worst:?}");
    }

    /// Pseudo-random unit vectors on the upper hemisphere, and some on its boundary.
    fn directions() -> Vec<Vec3> {
        crate::test_directions::unit_vectors(
            0x2545_f491_4f6c_dd1d,
            40,
            false,
            &[
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                -Vec3::X,
                Vec3::new(0.6, 0.8, 0.0),
            ],
        )
    }

    fn dir<L: Lane>(w: SetDir) -> DirLanes<L> {
        DirLanes {
            d: L::splat(w.d),
            e: L::splat(w.e),
            z: L::splat(w.z),
        }
    }

    fn pair<L: Lane>(i: SetDir, o: SetDir) -> PairLanes<L> {
        let p = PairLanes::of(&dir(i), &dir(o));
        PairLanes {
            inv_len: p.inv_len.map(L::splat),
            blend_psi: L::splat(p.blend_psi),
        }
    }

    /// The kernel's three terms for each of `cos_a.len()` nodes (a multiple of 16) of one
    /// set, for one pair, at the lane type of the level it is run on.
    struct Nodes<'a> {
        set: &'a SetLanes<f32>,
        cos_a: &'a [f32],
        sin_a: &'a [f32],
        pair: (SetDir, SetDir),
        schlick: bool,
    }

    impl LaneOp for Nodes<'_> {
        type Output = [Vec<f32>; 3];
        fn run<L: Lane, H: Lane>(self) -> [Vec<f32>; 3] {
            let c = self.set;
            let set = SetLanes {
                eta2: L::splat(c.eta2),
                inv_eta2: L::splat(c.inv_eta2),
                f0: L::splat(c.f0),
                kd: L::splat(c.kd),
                one_minus_kd: L::splat(c.one_minus_kd),
                norm: c.norm.map(L::splat),
                exp2_scale: c.exp2_scale.map(L::splat),
            };
            let n = self.cos_a.len();
            let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
            let (i, o) = (dir(self.pair.0), dir(self.pair.1));
            let p = pair::<L>(self.pair.0, self.pair.1);
            for k in (0..n).step_by(L::WIDTH) {
                let (cos_a, sin_a) = (L::load(&self.cos_a[k..]), L::load(&self.sin_a[k..]));
                let terms = kernel(&set, cos_a, sin_a, i, o, &p, self.schlick, L::FUSED);
                for (v, t) in out.iter_mut().zip(terms) {
                    t.store(&mut v[k..]);
                }
            }
            out
        }
    }

    /// [`node_lanes`] with its options as arguments.
    #[allow(clippy::too_many_arguments)]
    fn kernel<L: Lane>(
        set: &SetLanes<L>,
        cos_a: L,
        sin_a: L,
        i: DirLanes<L>,
        o: DirLanes<L>,
        p: &PairLanes<L>,
        schlick: bool,
        fuse: bool,
    ) -> [L; 3] {
        match (schlick, fuse) {
            (true, true) => node_lanes::<L, true, true>(set, cos_a, sin_a, i, o, p),
            (true, false) => node_lanes::<L, true, false>(set, cos_a, sin_a, i, o, p),
            (false, true) => node_lanes::<L, false, true>(set, cos_a, sin_a, i, o, p),
            (false, false) => node_lanes::<L, false, false>(set, cos_a, sin_a, i, o, p),
        }
    }

    /// Each level against the one-lane kernel of its kind: fused multiply-adds on the AVX
    /// levels (`SimdLevel::fuses`; the reference fuses with `f32::mul_add`, exact on every
    /// processor), none on `wide8` and the scalar level.
    #[test]
    fn every_level_gives_each_node_the_bits_of_one_lane() {
        let levels: Vec<Dispatch> = SimdLevel::ALL
            .into_iter()
            .filter_map(Dispatch::at)
            .collect();
        for key in crate::PRESET_KEYS {
            let p = crate::presets::preset(key).unwrap();
            for j in 0..2 {
                // 32 nodes from -90 to 90 degrees with this set's parameters.
                let nodes: Vec<Node> = crate::curve::nodes(
                    &crate::ThreadParams {
                        offsets: vec![-90.0, 90.0],
                        lengths: None,
                        ..p.threads[j].clone()
                    },
                    Quadrature::Midpoint,
                    Some(32),
                );
                let set = ThreadSet::new(&p.threads[j], Vec::new());
                let cos_a: Vec<f32> = nodes.iter().map(|n| n.cos_a).collect();
                let sin_a: Vec<f32> = nodes.iter().map(|n| n.sin_a).collect();
                for &wi in &directions() {
                    for &wo in &directions() {
                        let (i, o) = (SetDir::new(j, wi), SetDir::new(j, wo));
                        for schlick in [false, true] {
                            let op = || Nodes {
                                set: &set.consts,
                                cos_a: &cos_a,
                                sin_a: &sin_a,
                                pair: (i, o),
                                schlick,
                            };
                            let lanes: Vec<[Vec<f32>; 3]> =
                                levels.iter().map(|d| d.run(op())).collect();
                            for (k, n) in nodes.iter().enumerate() {
                                let (c, s) = (n.cos_a, n.sin_a);
                                let p = pair::<f32>(i, o);
                                let (di, d_o) = (dir(i), dir(o));
                                let one = [false, true].map(|fuse| {
                                    kernel(&set.consts, c, s, di, d_o, &p, schlick, fuse)
                                });
                                for t in 0..3 {
                                    for one in &one {
                                        assert!(
                                            one[t].is_finite() && one[t] >= 0.0,
                                            "{key} {j}: {wi} {wo}"
                                        );
                                    }
                                    for (d, l) in levels.iter().zip(&lanes) {
                                        let one = &one[usize::from(d.level().fuses())];
                                        assert_eq!(
                                            l[t][k].to_bits(),
                                            one[t].to_bits(),
                                            "{key} set {j} node {k} term {t} at {:?}: {wi} {wo}",
                                            d.level()
                                        );
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}
