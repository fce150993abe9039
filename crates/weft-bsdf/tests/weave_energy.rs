//! Energy of the point model (weave spec section 9, check 11 of its section 11): the
//! point-albedo table recomputed on the spec's grid, and the filtered albedo between
//! its components'.

use weft_bsdf::weave::{Footprint, TwillDirection, WeaveMatrix, WeaveParams, WovenFace};
use weft_bsdf::{PRESET_KEYS, Rgb, Vec3};

/// The table of weave spec 9: per preset, the largest point albedo at polar angles up to
/// 30, 60, 80 and 89 degrees.
const TABLE: [(&str, [f64; 4]); 6] = [
    ("linen-plain", [0.68, 0.80, 1.13, 2.12]),
    ("silk-crepe-de-chine", [0.48, 0.57, 0.62, 0.78]),
    ("polyester-satin-charmeuse", [0.59, 0.73, 0.89, 1.08]),
    ("polyester-satin-charmeuse-back", [0.56, 0.59, 0.61, 1.06]),
    ("silk-shot", [1.23, 1.23, 1.23, 1.23]),
    ("velvet", [0.75, 1.16, 1.16, 1.16]),
];

fn dir(theta: f64, phi: f64) -> Vec3 {
    Vec3::new(
        (theta.sin() * phi.cos()) as f32,
        (theta.sin() * phi.sin()) as f32,
        theta.cos() as f32,
    )
}

/// The largest channel of the point albedo at (set, s, h) seen from `wo`, on a 60 x 120
/// midpoint grid of the hemisphere in (polar, azimuth).
fn point_albedo(
    face: &WovenFace,
    set: usize,
    s: f64,
    h: f64,
    wo: Vec3,
    grid: &[(Vec3, f64)],
) -> f64 {
    let q = f64::from(face.visible_area(wo));
    if q < 1e-6 {
        return 0.0;
    }
    let albedo = face.far().params().threads[set].albedo;
    let mut sum = [0.0f64; 3];
    for &(wi, dw) in grid {
        let n = face.thread_numerator(set, s, h, albedo, wi, wo).to_array();
        for (a, v) in sum.iter_mut().zip(n) {
            *a += f64::from(v) * dw;
        }
    }
    sum.iter().fold(0.0f64, |m, &v| m.max(v)) / q
}

fn grid() -> Vec<(Vec3, f64)> {
    let (nt, np) = (60, 120);
    let mut g = Vec::with_capacity(nt * np);
    let (dt, dp) = (
        std::f64::consts::FRAC_PI_2 / nt as f64,
        std::f64::consts::TAU / np as f64,
    );
    for i in 0..nt {
        let theta = (i as f64 + 0.5) * dt;
        for k in 0..np {
            let phi = (k as f64 + 0.5) * dp;
            g.push((dir(theta, phi), theta.sin() * dt * dp));
        }
    }
    g
}

/// The table's columns for one preset, from the polar angles of `wo` in `polar`.
fn columns(key: &str, grid: &[(Vec3, f64)], polar: &[f64]) -> [f64; 4] {
    let mut params = weft_bsdf::preset(key).unwrap();
    params.tangent_samples = Some(32);
    let weave = WeaveParams::new(WeaveMatrix::plain(), 1.0, 1.0);
    let face = WovenFace::new(&params, &weave, false, None).unwrap();
    let limits = [30.0, 60.0, 80.0, 89.0];
    let mut cols = [0.0f64; 4];
    for &theta in polar {
        let mut best = 0.0f64;
        for k in 0..12 {
            let wo = dir(theta.to_radians(), (30.0 * k as f64).to_radians());
            for set in 0..2 {
                if params.threads[set].coverage == 0.0 {
                    continue;
                }
                for s in [0.02, 0.18, 0.34, 0.50, 0.66, 0.82, 0.98] {
                    for h in [-0.9, -0.5, 0.0, 0.5, 0.9] {
                        best = best.max(point_albedo(&face, set, s, h, wo, grid));
                    }
                }
            }
        }
        for (c, &limit) in limits.iter().enumerate() {
            if theta <= limit {
                cols[c] = cols[c].max(best);
            }
        }
    }
    cols
}

/// The whole table: about three minutes in release on a loaded machine, so not run by
/// CI; `cargo test --release -p weft-bsdf --test weave_energy -- --ignored --nocapture`
/// prints it.
#[test]
#[ignore]
fn point_albedo_table() {
    let grid = grid();
    let polar = [0.0f64, 30.0, 45.0, 60.0, 70.0, 80.0, 89.0];
    let mut failures = Vec::new();
    println!("| preset | polar <= 30 | <= 60 | <= 80 | <= 89 |");
    for (key, want) in TABLE {
        let got = columns(key, &grid, &polar);
        println!(
            "| {key} | {:.2} | {:.2} | {:.2} | {:.2} |",
            got[0], got[1], got[2], got[3]
        );
        for c in 0..4 {
            if (got[c] - want[c]).abs() > 0.05 * want[c] {
                failures.push(format!(
                    "{key} column {c}: {:.3} vs the spec's {}",
                    got[c], want[c]
                ));
            }
        }
        if [
            "linen-plain",
            "silk-crepe-de-chine",
            "polyester-satin-charmeuse",
            "polyester-satin-charmeuse-back",
        ]
        .contains(&key)
        {
            assert!(
                got[1] <= 1.0,
                "{key}: a point albedo above 1 at polar <= 60: {}",
                got[1]
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(TABLE.len(), PRESET_KEYS.len());
}

/// The table's first column for linen-plain and silk-shot, from wo at polar 30 degrees
/// (the test checks the value there against the column, within 5%), in CI.
#[test]
fn point_albedo_near_normal_view() {
    let grid = grid();
    for (key, want) in [("linen-plain", 0.68), ("silk-shot", 1.23)] {
        let got = columns(key, &grid, &[30.0])[0];
        assert!(
            (got - want).abs() <= 0.05 * want,
            "{key}: {got} vs the spec's {want}"
        );
    }
}

/// The filtered albedo is a convex combination of its components' albedos.
#[test]
fn filtered_albedo_lies_between_its_components() {
    let grid = grid();
    let params = weft_bsdf::preset("polyester-satin-charmeuse").unwrap();
    let weave = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        1.0,
        1.0,
    );
    let face = WovenFace::new(&params, &weave, false, None).unwrap();
    let albedo = |f: &dyn Fn(Vec3) -> Rgb| -> f64 {
        let mut sum = 0.0;
        for &(wi, dw) in &grid {
            sum += f64::from(f(wi).element_sum()) / 3.0 * dw;
        }
        sum
    };
    for k in 0..20 {
        let (u, v) = (0.137 * k as f64, 0.291 * k as f64);
        let size = [0.3f32, 0.6, 2.0, 2.5][k % 4];
        let fp = Footprint {
            duv: Some([size, 0.0, 0.0, size]),
            ..Footprint::point(u, v)
        };
        let wo = dir(
            (5.0 + 3.0 * k as f64).to_radians(),
            (17.0 * k as f64).to_radians(),
        );
        let b = face.footprint_box(&fp).unwrap();
        let filtered = albedo(&|wi| face.eval(&fp, wi, wo));
        let mut parts = Vec::new();
        for l in 0..b.nodes[1] {
            for m in 0..b.nodes[0] {
                let p = b.node(m, l);
                parts.push(albedo(&|wi| face.eval_point(p, wi, wo)));
            }
        }
        if b.beta > 0.0 {
            parts.push(albedo(&|wi| face.far().eval(wi, wo)));
        }
        let (lo, hi) = parts
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(
            filtered >= lo * (1.0 - 1e-5) && filtered <= hi * (1.0 + 1e-5),
            "hit {k}: filtered {filtered} outside [{lo}, {hi}]"
        );
    }
}
