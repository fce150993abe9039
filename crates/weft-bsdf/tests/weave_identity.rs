//! The averaging identity of weave spec 4.4 (checks 6 and 7 of its section 11): the
//! point model's uniform average over one repeat is the far field's F.
//!
//! Check 6 evaluates the average with the matched quadrature: along each stretch, the far
//! field's own nodes (their curve parameter s mapped back to a position by this test,
//! from the rules of weave spec 3.4), across it a 128-node Gauss-Legendre rule, every
//! point through the whole pipeline from (X, Y). Check 7 uses a plain midpoint grid
//! with the band edges on grid lines.

mod common;

use weft_bsdf::weave::{
    PatternPoint, SatinFace, StretchKind, ThreadColors, TwillDirection, WeaveMatrix, WeaveParams,
    WovenFace,
};
use weft_bsdf::{Fabric, FabricParams, Quadrature, Rgb, Vec3};
use weft_core::Pcg32;

/// Gauss-Legendre nodes and weights on [-1, 1] by Newton's iteration on P_n.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / dp;
            x -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// A direction uniform on the upper hemisphere.
fn hemisphere(rng: &mut Pcg32) -> Vec3 {
    let z = rng.next_f64();
    let phi = std::f64::consts::TAU * rng.next_f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
}

/// The position of curve parameter `s`, across offset `h`, on stretch `k` of set `set`
/// (the inverse of weave spec 3.4 and 3.5 for sigma = +1).
fn position(face: &WovenFace, set: usize, k: usize, s: f64, h: f64) -> PatternPoint {
    let layout = face.layout();
    let st = layout.stretches[set][k];
    let rising = face.far().params().threads[set].offsets.last().unwrap()
        > face.far().params().threads[set].offsets.first().unwrap();
    let l = match (st.kind, rising) {
        (StretchKind::Under, true) | (StretchKind::Over | StretchKind::Closed, false) => s,
        _ => 1.0 - s,
    };
    let along = st.start + l * st.length;
    let across = st.thread as f64 + 0.5 + 0.5 * h * layout.lambda[set];
    let (x, y) = if set == 0 {
        (along, across)
    } else {
        (across, along)
    };
    PatternPoint {
        x,
        y,
        sigma: [1.0, 1.0],
    }
}

/// The matched quadrature of the repeat average of N, in f64, divided by Q.
fn matched_average(face: &WovenFace, gl: &[(f64, f64)], wi: Vec3, wo: Vec3) -> [f64; 3] {
    let layout = face.layout();
    let cells = (layout.n[0] * layout.n[1]) as f64;
    let mut sum = [0.0f64; 3];
    let mut add = |value: Rgb, weight: f64| {
        for (s, v) in sum.iter_mut().zip(value.to_array()) {
            *s += weight * f64::from(v);
        }
    };
    for set in 0..2 {
        for (k, st) in layout.stretches[set].iter().enumerate() {
            let area = st.length * layout.lambda[set] / cells;
            for &(s, w) in face.along_nodes(set) {
                for &(h, wh) in gl {
                    let p = position(face, set, k, s, h);
                    add(face.numerator(p, wi, wo), area * w * 0.5 * wh);
                }
            }
        }
    }
    let gap = (1.0 - layout.lambda[0]) * (1.0 - layout.lambda[1]);
    if gap > 0.0 {
        // The cell corner is in a gap whenever both widths are below 1.
        let p = PatternPoint {
            x: 0.0,
            y: 0.0,
            sigma: [1.0, 1.0],
        };
        add(face.numerator(p, wi, wo), gap);
    }
    let q = f64::from(face.visible_area(wo));
    sum.map(|s| if q < 1e-6 { 0.0 } else { s / q })
}

fn patterns() -> Vec<(&'static str, WeaveMatrix)> {
    vec![
        ("plain", WeaveMatrix::plain()),
        (
            "twill 2/1 z",
            WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        ),
        (
            "twill 2/2 s",
            WeaveMatrix::twill(2, 2, TwillDirection::S).unwrap(),
        ),
        (
            "satin 5/2",
            WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap(),
        ),
        ("basket 2", WeaveMatrix::basket(2).unwrap()),
    ]
}

fn check_pairs(label: &str, face: &WovenFace, pairs: usize, seed: u64, gl: &[(f64, f64)]) {
    let mut rng = Pcg32::new(seed);
    for _ in 0..pairs {
        let (wi, wo) = (hemisphere(&mut rng), hemisphere(&mut rng));
        let got = matched_average(face, gl, wi, wo);
        let want = face.far().eval(wi, wo).to_array();
        for c in 0..3 {
            let (g, w) = (got[c], f64::from(want[c]));
            let ok = if w > 1e-4 {
                (g - w).abs() <= 1e-5 * w
            } else {
                (g - w).abs() <= 1e-9
            };
            assert!(
                ok,
                "{label}: wi {wi:?} wo {wo:?} channel {c}: matched average {g}, F {w}"
            );
        }
    }
}

/// Check 6: every preset, five patterns, both faces, three quadratures, highlight
/// widths 20 and 5 degrees and off, gap colour on: one random pair per combination
/// (540 in all, each from its own seed), to keep the test to a few seconds.
#[test]
fn matched_quadrature_average_equals_far_field() {
    let gl = gauss_legendre(128);
    let mut seed = 1;
    for key in weft_bsdf::PRESET_KEYS {
        for (pname, matrix) in patterns() {
            for (qname, quadrature, samples) in [
                ("midpoint", Quadrature::Midpoint, None),
                ("midpoint 6", Quadrature::Midpoint, Some(6)),
                ("control-points", Quadrature::ControlPoints, None),
            ] {
                let mut params = weft_bsdf::preset(key).unwrap();
                params.gap = Rgb::new(0.1, 0.2, 0.3);
                params.quadrature = quadrature;
                params.tangent_samples = samples;
                for highlight in [Some(20.0), Some(5.0), None] {
                    let mut weave = WeaveParams::new(matrix.clone(), 10.0, 10.0);
                    weave.highlight = highlight.is_some();
                    weave.highlight_width = highlight.unwrap_or(20.0);
                    for back in [false, true] {
                        let face = WovenFace::new(&params, &weave, back, None).unwrap();
                        let label =
                            format!("{key} {pname} {qname} highlight {highlight:?} back {back}");
                        seed += 1;
                        check_pairs(&label, &face, 1, seed, &gl);
                    }
                }
            }
        }
    }
}

/// Check 6 with more pairs (60 per fabric; the spec's 200 take too long for CI) for the default options, and with thread colours
/// (the far field then uses the visible-area average albedo of weave spec 3.6).
#[test]
fn matched_quadrature_with_colours_and_many_pairs() {
    let gl = gauss_legendre(128);
    let basket = WeaveMatrix::basket(2).unwrap();
    let white = Some(Rgb::ONE);
    let red = Some(Rgb::new(0.2158605, 0.0, 0.0));
    let blue = Some(Rgb::new(0.0, 0.0, 1.0));
    let colors = ThreadColors {
        warp: vec![white, white, red, white],
        weft: vec![red, white, blue, blue],
    };
    for key in ["linen-plain", "polyester-satin-charmeuse"] {
        let mut params = weft_bsdf::preset(key).unwrap();
        params.gap = Rgb::new(0.1, 0.2, 0.3);
        let mut weave = WeaveParams::new(basket.clone(), 10.0, 10.0);
        weave.colors = Some(colors.clone());
        let face = WovenFace::new(&params, &weave, false, None).unwrap();
        assert_ne!(
            face.far().params().threads[0].albedo,
            params.threads[0].albedo
        );
        check_pairs(&format!("{key} basket 2 coloured"), &face, 60, 77, &gl);
        let plain = WeaveParams::new(
            WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
            3.0,
            5.0,
        );
        let face = WovenFace::new(&params, &plain, false, None).unwrap();
        check_pairs(&format!("{key} twill 2/1"), &face, 60, 78, &gl);
    }
}

/// The coverages that put the widths on grid lines: a_1 = l1 (1 - (1 - c) l2),
/// a_2 = l2 (1 - c l1).
fn gridded(key: &str, matrix: &WeaveMatrix, widths: [f64; 2]) -> FabricParams {
    let mut params = weft_bsdf::preset(key).unwrap();
    let c = matrix.warp_share();
    let [l1, l2] = widths;
    params.threads[0].coverage = (l1 * (1.0 - (1.0 - c) * l2)) as f32;
    params.threads[1].coverage = (l2 * (1.0 - c * l1)) as f32;
    params
}

/// Check 7: a 64 x 64 midpoint grid per cell against F with 1024 tangent samples.
#[test]
fn brute_force_grid_average_equals_far_field() {
    let twill = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
    let satin = WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap();
    let cases = [
        ("linen-plain", WeaveMatrix::plain(), [0.5, 0.5]),
        ("linen-plain", twill.clone(), [0.5, 0.75]),
        ("silk-shot", twill, [1.0, 0.25]),
        ("velvet", satin.clone(), [0.75, 0.5]),
        ("polyester-satin-charmeuse", satin, [1.0, 0.5]),
    ];
    let m = 64usize;
    for (key, matrix, widths) in cases {
        let params = gridded(key, &matrix, widths);
        let weave = WeaveParams::new(matrix.clone(), 10.0, 10.0);
        let face = WovenFace::new(&params, &weave, false, Some(widths)).unwrap();
        let mut reference = params.clone();
        reference.tangent_samples = Some(1024);
        let reference = Fabric::new(reference).unwrap();
        let (n1, n2) = (matrix.rows(), matrix.cols());
        let mut rng = Pcg32::new(7);
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for _ in 0..24 {
            let (wi, wo) = (hemisphere(&mut rng), hemisphere(&mut rng));
            let mut sum = [0.0f64; 3];
            for gy in 0..n1 * m {
                for gx in 0..n2 * m {
                    let p = PatternPoint {
                        x: (gx as f64 + 0.5) / m as f64,
                        y: (gy as f64 + 0.5) / m as f64,
                        sigma: [1.0, 1.0],
                    };
                    let n = face.numerator(p, wi, wo).to_array();
                    for (s, v) in sum.iter_mut().zip(n) {
                        *s += f64::from(v);
                    }
                }
            }
            let q = f64::from(face.visible_area(wo));
            let count = (n1 * n2 * m * m) as f64;
            let want = reference.eval(wi, wo).to_array();
            for c in 0..3 {
                let got = if q < 1e-6 { 0.0 } else { sum[c] / count / q };
                num += (got - f64::from(want[c])).abs();
                den += f64::from(want[c]).abs();
            }
        }
        let l1 = num / den;
        println!("{key} on {}: relative L1 {l1:.2e}", matrix.to_spec_string());
        assert!(l1 < 1e-3, "{key}: relative L1 {l1}");
    }
}
