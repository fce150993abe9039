//! The crate against a literal f64 transcription of the spec (sections 2-4): thread frame
//! vectors, every angle computed as the spec names it, nodes built from the curve
//! definition. The crate's f32 evaluation reorganises the arithmetic for speed; this test
//! catches any reorganisation that changes the function. The same transcription with 1024
//! nodes per segment is the converged reference of the default node rule's pointwise
//! accuracy, per preset.

mod common;
use common::*;
use weft_bsdf::{
    Fabric, FabricParams, FresnelMode, PRESET_KEYS, Quadrature, SimdLevel, Vec3, default_node_count,
};

type V = [f64; 3];
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn add(a: V, b: V, s: f64) -> V {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
fn norm(a: V) -> f64 {
    dot(a, a).sqrt()
}

/// Angle between two vectors, 0 when either has zero length (spec section 2).
fn angle(a: V, b: V) -> f64 {
    let (la, lb) = (norm(a), norm(b));
    if la == 0.0 || lb == 0.0 {
        0.0
    } else {
        (dot(a, b) / (la * lb)).clamp(-1.0, 1.0).acos()
    }
}

fn fr(mode: FresnelMode, eta: f64, c: f64) -> f64 {
    if eta.is_infinite() {
        return 1.0;
    }
    match mode {
        FresnelMode::Exact => fresnel(eta, c.clamp(0.0, 1.0)),
        FresnelMode::Schlick => {
            let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
            f0 + (1.0 - f0) * (1.0 - c).powi(5)
        }
    }
}

/// (offset radians, weight) per spec section 3.
fn reference_nodes(p: &FabricParams, j: usize) -> Vec<(f64, f64)> {
    let set = &p.threads[j];
    let a: Vec<f64> = set.offsets.iter().map(|&x| f64::from(x)).collect();
    if p.quadrature == Quadrature::ControlPoints || a.len() == 1 {
        return a
            .iter()
            .map(|x| (x.to_radians(), 1.0 / a.len() as f64))
            .collect();
    }
    let l: Vec<f64> = set.lengths.clone().map_or(vec![1.0; a.len() - 1], |l| {
        l.iter().map(|&x| f64::from(x)).collect()
    });
    let total: f64 = l.iter().sum();
    let mut out = Vec::new();
    for k in 0..l.len() {
        if l[k] == 0.0 {
            continue;
        }
        if a[k] == a[k + 1] {
            out.push((a[k].to_radians(), l[k] / total));
            continue;
        }
        let n = p.tangent_samples.unwrap_or_else(|| {
            default_node_count(
                a[k + 1] - a[k],
                f64::from(set.gamma_s),
                f64::from(set.gamma_v),
            )
        });
        for i in 0..n {
            let s = (f64::from(i) + 0.5) / f64::from(n);
            out.push((
                (a[k] + (a[k + 1] - a[k]) * s).to_radians(),
                l[k] / total / f64::from(n),
            ));
        }
    }
    out
}

/// F(wi, wo) straight from the spec.
fn reference_eval(p: &FabricParams, wi: V, wo: V) -> V {
    if wi[2] < 0.0 || wo[2] < 0.0 {
        return [0.0; 3];
    }
    let nrm = [0.0, 0.0, 1.0];
    let u = |x: f64| blend(x);
    let mut s_total = [0.0; 3];
    let mut q = 0.0;
    for j in 0..2 {
        let set = &p.threads[j];
        let (d, e) = if j == 0 {
            ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        } else {
            ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
        };
        let cov = f64::from(set.coverage);
        let eta = f64::from(set.eta);
        let kd = f64::from(set.kd);
        let (gs, gv) = (f64::from(set.gamma_s), f64::from(set.gamma_v));
        let mut s = [0.0; 3];
        let mut visible = 0.0;
        for (a, w) in reference_nodes(p, j) {
            let t = add([0.0; 3], d, a.cos());
            let t = add(t, nrm, a.sin());
            let nt = add(add([0.0; 3], d, -a.sin()), nrm, a.cos());
            let b = e;
            // Projections.
            let normal_plane = |w: V| add(w, t, -dot(w, t));
            let tn_plane = |w: V| add(w, b, -dot(w, b));
            let theta = |w: V| dot(w, t).atan2(norm(normal_plane(w)));
            let cos_of = |w: V, proj: V| {
                if norm(proj) == 0.0 {
                    0.0
                } else {
                    dot(w, nt) / norm(proj)
                }
            };
            let cos_phi = |w: V| cos_of(w, normal_plane(w));
            let cos_psi = |w: V| cos_of(w, tn_plane(w));
            let (th_i, th_o) = (theta(wi), theta(wo));
            let theta_h = 0.5 * (th_i + th_o);
            let theta_d = 0.5 * (th_i - th_o);
            let phi_d = angle(normal_plane(wi), normal_plane(wo));
            let psi_d = angle(tn_plane(wi), tn_plane(wo));
            let (mi, mo) = (cos_phi(wi).max(0.0), cos_phi(wo).max(0.0));
            let m = (1.0 - u(phi_d)) * mi * mo + u(phi_d) * mi.min(mo);
            let (pi, po) = (cos_psi(wi).max(0.0), cos_psi(wo).max(0.0));
            let pw = (1.0 - u(psi_d)) * pi * po + u(psi_d) * pi.min(po);
            visible += w * po;
            let weight = pw * m * th_i.cos();
            if weight == 0.0 {
                continue;
            }
            let cos_g = theta_d.cos() * (phi_d / 2.0).cos();
            let fr_in = fr(p.fresnel, eta, cos_g);
            let f_surface = fr_in * (phi_d / 2.0).cos() * gauss(gs, theta_h);
            let eta_exit = (eta * eta - th_o.sin().powi(2)).sqrt() / th_o.cos();
            let ft_out = 1.0 - fr(p.fresnel, eta_exit, mo);
            let f_volume = (1.0 - fr_in) * ft_out * ((1.0 - kd) * gauss(gv, theta_h) + kd)
                / (th_i.cos() + th_o.cos()).max(1e-4);
            for c in 0..3 {
                let fs = (f_surface + f_volume * f64::from(set.albedo[c])) / theta_d.cos().powi(2);
                s[c] += w * weight * fs;
            }
        }
        q += cov * visible;
        for c in 0..3 {
            s_total[c] += cov * s[c];
        }
    }
    let gap = (1.0 - f64::from(p.threads[0].coverage) - f64::from(p.threads[1].coverage)).max(0.0);
    q += gap * wo[2].max(0.0);
    if q < 1e-6 {
        return [0.0; 3];
    }
    [0, 1, 2].map(|c| {
        (s_total[c]
            + gap * f64::from(p.gap[c]) / std::f64::consts::PI * wi[2].max(0.0) * wo[2].max(0.0))
            / q
    })
}

fn to_v(w: Vec3) -> V {
    [f64::from(w.x), f64::from(w.y), f64::from(w.z)]
}

fn compare(p: FabricParams, label: &str) {
    compare_at(p, label, SimdLevel::best());
}

/// [`compare`] with the kernel on `level`.
fn compare_at(p: FabricParams, label: &str, level: SimdLevel) {
    let fabric = Fabric::new(p.clone())
        .unwrap()
        .with_simd_level(level)
        .unwrap();
    let dirs = direction_grid();
    let (mut num, mut den, mut worst) = (0.0f64, 0.0f64, (0.0f64, Vec3::ZERO, Vec3::ZERO));
    for &wi in &dirs {
        for &wo in &dirs {
            let got = fabric.eval(wi, wo);
            let want = reference_eval(&p, to_v(wi), to_v(wo));
            for c in 0..3 {
                let err = (f64::from(got[c]) - want[c]).abs();
                num += err;
                den += want[c].abs();
                let rel = err / (want[c].abs() + 1e-3);
                if rel > worst.0 {
                    worst = (rel, wi, wo);
                }
            }
        }
    }
    let l1 = num / den;
    assert!(
        l1 < 1e-5,
        "{label}: relative L1 {l1:.3e} against the spec reference"
    );
    assert!(worst.0 < 1e-3, "{label}: worst pair {worst:?}");
}

#[test]
fn every_preset_matches_the_spec_reference() {
    for key in PRESET_KEYS {
        compare(weft_bsdf::preset(key).unwrap(), key);
    }
}

/// The levels without fused multiply-adds (`wide8`, on every processor; the scalar level
/// gives its bits) round the kernel's products and sums apart, so their last bits differ
/// from the fused levels': they are held to the same reference.
#[test]
fn every_preset_matches_the_spec_reference_unfused() {
    assert!(!SimdLevel::Wide8.fuses());
    for key in PRESET_KEYS {
        let p = weft_bsdf::preset(key).unwrap();
        compare_at(p, &format!("{key} wide8"), SimdLevel::Wide8);
    }
}

#[test]
fn options_match_the_spec_reference() {
    for key in ["polyester-satin-charmeuse-back", "velvet"] {
        let mut p = weft_bsdf::preset(key).unwrap();
        p.fresnel = FresnelMode::Schlick;
        compare(p.clone(), &format!("{key} schlick"));
        p.quadrature = Quadrature::ControlPoints;
        compare(p.clone(), &format!("{key} control points"));
        p.quadrature = Quadrature::Midpoint;
        p.tangent_samples = Some(3);
        compare(p, &format!("{key} n=3"));
    }
    let mut p = weft_bsdf::preset("linen-plain").unwrap();
    p.gap = weft_bsdf::Rgb::new(0.5, 0.25, 0.125);
    compare(p, "linen with a gap colour");
}

/// The 99th percentile over the direction grid's pairs of the pointwise error of the
/// crate's F at the default node rule against the f64 transcription with 1024 midpoint
/// nodes per sloped segment: per pair the sum over the channels of |F - F_ref| over the
/// sum of F_ref, over the pairs whose reference sum is above 1e-3 of the largest. Prints
/// the figure with the node count.
fn pointwise_p99(key: &str) -> f64 {
    let p = weft_bsdf::preset(key).unwrap();
    let fabric = Fabric::new(p.clone()).unwrap();
    let mut converged = p.clone();
    converged.tangent_samples = Some(1024);
    let dirs = direction_grid();
    let mut pairs = Vec::new();
    for &wi in &dirs {
        for &wo in &dirs {
            let got = fabric.eval(wi, wo);
            let want = reference_eval(&converged, to_v(wi), to_v(wo));
            let err: f64 = (0..3).map(|c| (f64::from(got[c]) - want[c]).abs()).sum();
            pairs.push((err, want.iter().sum::<f64>()));
        }
    }
    let top = pairs.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut errors: Vec<f64> = pairs
        .iter()
        .filter(|p| p.1 > 1e-3 * top)
        .map(|p| p.0 / p.1)
        .collect();
    errors.sort_by(f64::total_cmp);
    let p99 = errors[(errors.len() as f64 * 0.99) as usize];
    let nodes = fabric.nodes(0).len() + fabric.nodes(1).len();
    println!("{key}: {nodes} nodes, pointwise p99 {p99:.3e}");
    p99
}

/// The default rule's pointwise 99th percentile is within 1% for every preset but velvet.
/// Velvet (pile from -90 degrees: directions near its tangents, where the integrand has
/// its steepest parts) needs about 75 midpoint nodes for 1%, twice its 37, and no rule of
/// span and lobe widths gives it that within the node budget (`default_rule_node_counts`):
/// its lobes are broader than crepe's, shot's and satin's. Its bound is what the rule
/// reaches (3.6e-2 measured; 5.1e-2 with the rule before).
macro_rules! pointwise_test {
    ($name:ident, $key:expr, $bound:expr) => {
        #[test]
        fn $name() {
            let p99 = pointwise_p99($key);
            assert!(
                p99 <= $bound,
                "{}: pointwise p99 {p99:.3e} > {}",
                $key,
                $bound
            );
        }
    };
}
pointwise_test!(pointwise_linen, "linen-plain", 1e-2);
pointwise_test!(pointwise_crepe, "silk-crepe-de-chine", 1e-2);
pointwise_test!(pointwise_satin, "polyester-satin-charmeuse", 1e-2);
pointwise_test!(pointwise_satin_back, "polyester-satin-charmeuse-back", 1e-2);
pointwise_test!(pointwise_shot, "silk-shot", 1e-2);
pointwise_test!(pointwise_velvet, "velvet", 4e-2);

/// The node counts of the default rule, by hand from `n = max(2, ceil(span / min(3.13,
/// 1.15 min(gamma_s, gamma_v))))` per sloped segment, one node per flat segment and per
/// constant offset: no more in all than the 172 of the rule before.
#[test]
fn default_rule_node_counts() {
    let expected = [
        // 50 / 3.13 = 15.97 on each set.
        ("linen-plain", 16 + 16),
        // flat, 70 / 3.13 = 22.4, flat; constant weft.
        ("silk-crepe-de-chine", 1 + 23 + 1 + 1),
        // Spacing 1.15 * 2.5 = 2.875: 14 -> 4.9, 18 -> 6.3; three flats; constant weft.
        ("polyester-satin-charmeuse", 3 + 5 + 7 + 7 + 5 + 1),
        // 60 / 2.875 = 20.9, 10 / 2.875 = 3.5; four flats; constant weft.
        ("polyester-satin-charmeuse-back", 4 + 21 + 4 + 1),
        // flat, 50 / 3.13 = 15.97, flat; constant weft.
        ("silk-shot", 1 + 16 + 1 + 1),
        // 40 / 3.13 = 12.8; 35 / 3.13 = 11.2 twice.
        ("velvet", 13 + 12 + 12),
    ];
    let mut total = 0;
    for (key, want) in expected {
        let f = Fabric::preset(key).unwrap();
        let got = f.nodes(0).len() + f.nodes(1).len();
        assert_eq!(got, want, "{key}");
        total += got;
    }
    assert!(total <= 172, "{total} nodes in all");
}
