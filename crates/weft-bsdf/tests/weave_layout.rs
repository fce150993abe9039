//! The layout of weave spec section 3 (check 5 of its section 11): stretch areas, region
//! shares, and the orientation of the tangent curve along every stretch.

use weft_bsdf::weave::{
    PatternPoint, Region, SatinFace, StretchKind, TwillDirection, WeaveMatrix, WeaveParams,
    WovenFace,
};
use weft_core::Pcg32;

fn built_ins() -> Vec<WeaveMatrix> {
    use TwillDirection::{S, Z};
    vec![
        WeaveMatrix::plain(),
        WeaveMatrix::twill(2, 1, Z).unwrap(),
        WeaveMatrix::twill(2, 1, S).unwrap(),
        WeaveMatrix::twill(2, 2, Z).unwrap(),
        WeaveMatrix::twill(2, 2, S).unwrap(),
        WeaveMatrix::twill(3, 1, Z).unwrap(),
        WeaveMatrix::twill(1, 3, Z).unwrap(),
        WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap(),
        WeaveMatrix::satin(5, Some(2), SatinFace::Weft).unwrap(),
        WeaveMatrix::satin(8, Some(3), SatinFace::Warp).unwrap(),
        WeaveMatrix::basket(2).unwrap(),
    ]
}

fn random_matrix(rng: &mut Pcg32) -> WeaveMatrix {
    let n1 = 1 + rng.next_below(40) as usize;
    let n2 = 1 + rng.next_below(40) as usize;
    let rows: Vec<Vec<bool>> = (0..n1)
        .map(|_| (0..n2).map(|_| rng.next_below(2) == 1).collect())
        .collect();
    WeaveMatrix::from_rows(&rows, "test").unwrap()
}

/// The matrices of check 5: the built-ins, 20 random ones, and one with an all-1 row and
/// an all-0 column (a closed stretch each way).
fn matrices() -> Vec<WeaveMatrix> {
    let mut all = built_ins();
    let mut rng = Pcg32::new(3);
    for _ in 0..20 {
        all.push(random_matrix(&mut rng));
    }
    all.push(WeaveMatrix::from_strings(&["0111", "0111", "0010", "0100"], "closed").unwrap());
    all
}

#[test]
fn stretch_areas_equal_the_coverages() {
    for m in matrices() {
        for key in weft_bsdf::PRESET_KEYS {
            let params = weft_bsdf::preset(key).unwrap();
            let weave = WeaveParams::new(m.clone(), 1.0, 1.0);
            for back in [false, true] {
                let face = WovenFace::new(&params, &weave, back, None).unwrap();
                let layout = face.layout();
                let cells = (layout.n[0] * layout.n[1]) as f64;
                for set in 0..2 {
                    let area: f64 = layout.stretches[set]
                        .iter()
                        .map(|s| s.length * layout.lambda[set])
                        .sum();
                    let want = f64::from(params.threads[set].coverage) * cells;
                    // 1e-9 relative, except where the f32 coverages sum to just above 1
                    // (0.67 + 0.33 is 1 + 3e-8 in f32): the widths are then clamped and
                    // snapped to 1, which moves the areas by a few 1e-6.
                    let sum = f64::from(params.threads[0].coverage)
                        + f64::from(params.threads[1].coverage);
                    let tol = if sum < 1.0 - 1e-6 { 1e-9 } else { 1e-5 };
                    assert!(
                        (area - want).abs() <= tol * want,
                        "{key} back {back} set {set} on {}: {area} vs {want}",
                        m.to_spec_string()
                    );
                }
            }
        }
    }
}

#[test]
fn region_shares_on_a_fine_grid() {
    let params = weft_bsdf::preset("linen-plain").unwrap();
    for m in built_ins().into_iter().take(8) {
        let weave = WeaveParams::new(m.clone(), 1.0, 1.0);
        let face = WovenFace::new(&params, &weave, false, None).unwrap();
        let (n1, n2) = (m.rows(), m.cols());
        let g = 400;
        let mut counts = [0usize; 3];
        for gy in 0..n1 * g {
            for gx in 0..n2 * g {
                let p = PatternPoint {
                    x: (gx as f64 + 0.5) / g as f64,
                    y: (gy as f64 + 0.5) / g as f64,
                    sigma: [1.0, 1.0],
                };
                counts[match face.region(p) {
                    Region::Thread { set, .. } => set,
                    Region::Gap => 2,
                }] += 1;
            }
        }
        let total = (n1 * n2 * g * g) as f64;
        let shares = counts.map(|c| c as f64 / total);
        let want = [0.33, 0.33, 0.34];
        for k in 0..3 {
            assert!(
                (shares[k] - want[k]).abs() < 0.005,
                "{}: shares {shares:?}",
                m.to_spec_string()
            );
        }
    }
}

/// linen-plain's curve rises from -25 to +25 degrees: a float starts (in +d) at +25 and
/// ends at -25; an under stretch goes from -25 to +25; mirrored uv maps reverse both.
#[test]
fn offsets_along_stretches() {
    let params = weft_bsdf::preset("linen-plain").unwrap();
    let twill = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
    let face = WovenFace::new(&params, &WeaveParams::new(twill, 1.0, 1.0), false, None).unwrap();
    let layout = face.layout();
    let eps = 1e-6;
    for set in 0..2 {
        for (k, st) in layout.stretches[set].iter().enumerate() {
            for sigma in [1.0f32, -1.0] {
                let at = |l_tex: f64| {
                    let along = st.start + l_tex * st.length;
                    let across = st.thread as f64 + 0.5;
                    let (x, y) = if set == 0 {
                        (along, across)
                    } else {
                        (across, along)
                    };
                    let p = PatternPoint {
                        x,
                        y,
                        sigma: [sigma, sigma],
                    };
                    match face.region(p) {
                        Region::Thread { set: s2, stretch } if s2 == set => {
                            assert_eq!(stretch as usize, k);
                            let (s, _) = face.thread_coordinates(p, set, stretch);
                            face.offset(set, s)
                        }
                        other => panic!("set {set} stretch {k} at {l_tex}: {other:?}"),
                    }
                };
                // Position along +d: with sigma = -1 the stretch's start in X is its end in d.
                let (first, last) = if sigma > 0.0 {
                    (eps, 1.0 - eps)
                } else {
                    (1.0 - eps, eps)
                };
                let (start_want, end_want) = match st.kind {
                    StretchKind::Over | StretchKind::Closed => (25.0, -25.0),
                    StretchKind::Under => (-25.0, 25.0),
                };
                let (a0, a1, mid) = (at(first), at(last), at(0.5));
                assert!(
                    (a0 - start_want).abs() < 1e-3
                        && (a1 - end_want).abs() < 1e-3
                        && mid.abs() < 1e-3,
                    "set {set} stretch {k} {:?} sigma {sigma}: {a0} {mid} {a1}",
                    st.kind
                );
            }
        }
    }
    // A closed stretch (an all-1 row) starts at X = 0 with +25.
    let closed = WeaveMatrix::from_strings(&["111", "010", "001"], "closed").unwrap();
    let face = WovenFace::new(&params, &WeaveParams::new(closed, 1.0, 1.0), false, None).unwrap();
    let p = PatternPoint {
        x: 1e-7,
        y: 0.5,
        sigma: [1.0, 1.0],
    };
    let Region::Thread { set: 0, stretch } = face.region(p) else {
        panic!("not on the warp")
    };
    let (s, _) = face.thread_coordinates(p, 0, stretch);
    assert!((face.offset(0, s) - 25.0).abs() < 1e-3);
}
