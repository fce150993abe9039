//! `weft bsdf eval|sample|pdf` with the weave's optional inputs (weave spec 8.4): `u,v`
//! (the point model), the four uv derivatives (the filtered model), `t_r,t_g,t_b` for a
//! see-through fabric; every value is the library's, the far field where the footprint
//! covers a repeat or the columns are absent; bad input names its line and column; and a
//! fabric without a weave gives the bytes it gave before (check 17's command-line part).

mod common;

use std::path::{Path, PathBuf};

use common::{scratch, weft};
use weft_bsdf::weave::{Footprint, TwillDirection, WeaveMatrix, WeaveParams, WovenCloth};
use weft_bsdf::{Fabric, Rgb, Vec3, preset};

/// Linen-plain as a 2/1 z twill of 10 threads per unit each way, its gaps passing 0.5.
const WOVEN: &str = "preset = \"linen-plain\"\ntransmission = [0.5, 0.5, 0.5]\n[weave]\n\
                     pattern = \"twill\"\nover = 2\nunder = 1\nwarp_density = 10.0\n\
                     weft_density = 10.0\n";

/// `WOVEN` as the library builds it.
fn woven_cloth() -> WovenCloth {
    let p = preset("linen-plain").unwrap();
    let w = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        10.0,
        10.0,
    );
    WovenCloth::new(&p, &p, Some(&w), Rgb::splat(0.5), 0.0).unwrap()
}

/// A fabric file of `text` in this test's scratch space.
fn fabric_file(name: &str, text: &str) -> String {
    let path = scratch(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// A small seeded generator (xorshift), so the inputs need no dependency.
struct Xorshift(u64);

impl Xorshift {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A direction in the upper hemisphere, or below it with probability `below`.
    fn direction(&mut self, below: f64) -> [f64; 3] {
        let z = self.next().max(0.02);
        let phi = std::f64::consts::TAU * self.next();
        let r = (1.0 - z * z).sqrt();
        let sign = if self.next() < below { -1.0 } else { 1.0 };
        [r * phi.cos(), r * phi.sin(), sign * z]
    }
}

/// `count` input rows: random pairs (some wo below the surface) with u,v over a few
/// repeats and, when `derivatives` is given, those derivative columns.
fn input(count: usize, derivatives: Option<&dyn Fn(usize) -> [f64; 4]>) -> String {
    let mut rng = Xorshift(0x9e37_79b9_7f4a_7c15);
    let mut text = String::from("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v");
    if derivatives.is_some() {
        text += ",dudx,dvdx,dudy,dvdy";
    }
    text.push('\n');
    for k in 0..count {
        let wi = rng.direction(0.0);
        let wo = rng.direction(0.1);
        let (u, v) = (rng.next() * 0.9 - 0.3, rng.next() * 0.9);
        text += &format!(
            "{},{},{},{},{},{},{u},{v}",
            wi[0], wi[1], wi[2], wo[0], wo[1], wo[2]
        );
        if let Some(d) = derivatives {
            let d = d(k);
            text += &format!(",{},{},{},{}", d[0], d[1], d[2], d[3]);
        }
        text.push('\n');
    }
    text
}

/// The input with only the six direction columns.
fn directions_only(text: &str) -> String {
    text.lines()
        .map(|l| l.split(',').take(6).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// An output row's fields, parsed as `f32` (9 significant digits read back to the f32
/// written) and as `f64` (u and v are echoed in the shortest form of the f64 read).
struct Fields {
    f32s: Vec<f32>,
    f64s: Vec<f64>,
}

fn numbers(line: &str) -> Fields {
    let parse = |f: &str| {
        f.parse::<f64>()
            .unwrap_or_else(|_| panic!("'{f}' in '{line}'"))
    };
    Fields {
        f32s: line
            .split(',')
            .map(|f| {
                f.parse::<f32>()
                    .unwrap_or_else(|_| panic!("'{f}' in '{line}'"))
            })
            .collect(),
        f64s: line.split(',').map(parse).collect(),
    }
}

fn vec3(x: &[f32]) -> Vec3 {
    Vec3::new(x[0], x[1], x[2])
}

fn rgb(x: &[f32]) -> [f32; 3] {
    [x[0], x[1], x[2]]
}

/// The footprint an output row of `columns` columns before r,g,b echoes.
fn footprint(x: &Fields, columns: usize) -> Option<Footprint> {
    let (u, v) = (x.f64s.get(6).copied(), x.f64s.get(7).copied());
    match columns {
        6 => None,
        8 => Some(Footprint::point(u?, v?)),
        _ => Some(Footprint {
            duv: Some([x.f32s[8], x.f32s[9], x.f32s[10], x.f32s[11]]),
            ..Footprint::point(u?, v?)
        }),
    }
}

fn far() -> Footprint {
    Footprint {
        duv: None,
        ..Footprint::point(0.0, 0.0)
    }
}

/// Runs `weft bsdf eval` on `stdin` and checks every row against the library: F of the
/// front face and tau T; returns the rows' (F, far field F) for the caller's checks.
fn eval_matches_the_library(
    fabric: &str,
    stdin: &str,
    columns: usize,
) -> Vec<([f32; 3], [f32; 3])> {
    let cloth = woven_cloth();
    let far_fabric = Fabric::new(preset("linen-plain").unwrap()).unwrap();
    let run = weft(&["bsdf", "eval", "--fabric", fabric], stdin);
    assert!(run.status.success(), "{}", run.stderr);
    let mut lines = run.stdout.lines();
    let header = stdin.lines().next().unwrap();
    assert_eq!(lines.next().unwrap(), format!("{header},r,g,b,t_r,t_g,t_b"));
    let mut rows = Vec::new();
    let far_fp = far();
    for line in lines {
        let x = numbers(line);
        assert_eq!(x.f32s.len(), columns + 6, "{line}");
        let (wi, wo) = (vec3(&x.f32s[0..3]), vec3(&x.f32s[3..6]));
        let fp = footprint(&x, columns);
        let fp = fp.as_ref().unwrap_or(&far_fp);
        let f = if wo.z < 0.0 {
            Rgb::ZERO
        } else {
            cloth.eval(fp, wi, wo)
        };
        assert_eq!(rgb(&x.f32s[columns..]), f.to_array(), "F at {line}");
        let t = cloth.transmission * cloth.transmittance(fp, wo);
        assert_eq!(rgb(&x.f32s[columns + 3..]), t.to_array(), "tau T at {line}");
        rows.push((f.to_array(), far_fabric.eval(wi, wo).to_array()));
    }
    assert_eq!(rows.len(), stdin.lines().count() - 1);
    rows
}

#[test]
fn eval_of_the_point_model_is_the_library_s() {
    let fabric = fabric_file("woven-point.toml", WOVEN);
    let rows = eval_matches_the_library(&fabric, &input(300, None), 8);
    // The point model shows single threads: many rows differ from the far field.
    let differ = rows
        .iter()
        .filter(|(f, far)| (f[2] - far[2]).abs() > 0.1 * far[2].abs() + 1e-6)
        .count();
    assert!(
        differ > 100,
        "only {differ} of 300 rows differ from the far field"
    );
}

#[test]
fn eval_of_the_filtered_model_is_the_library_s_and_the_far_field_beyond_a_repeat() {
    let fabric = fabric_file("woven-filtered.toml", WOVEN);
    // Footprints from 0 to 2 repeats (a repeat is 3 cells, 0.3 in u and v): a
    // quarter-cell, half a repeat, three quarters, and beyond.
    let sizes = [0.0, 0.025, 0.15, 0.225, 0.3, 0.6];
    let d = |k: usize| {
        let s = sizes[k % sizes.len()];
        [s, 0.0, 0.0, s]
    };
    let rows = eval_matches_the_library(&fabric, &input(240, Some(&d)), 12);
    for (k, (f, far)) in rows.iter().enumerate() {
        if sizes[k % sizes.len()] >= 0.3 {
            // mu = 1: the far field itself, bit for bit.
            assert_eq!(
                f, far,
                "row {k}: a footprint of a repeat gives the far field"
            );
        }
    }
}

#[test]
fn eval_without_u_v_is_the_far_field() {
    let fabric = fabric_file("woven-far.toml", WOVEN);
    let stdin = directions_only(&input(200, None));
    let rows = eval_matches_the_library(&fabric, &stdin, 6);
    for (k, (f, far)) in rows.iter().enumerate() {
        assert_eq!(f, far, "row {k}");
    }
}

#[test]
fn pdf_is_the_library_s() {
    let fabric = fabric_file("woven-pdf.toml", WOVEN);
    let cloth = woven_cloth();
    let sizes = [0.0, 0.05, 0.3];
    let d = |k: usize| {
        let s = sizes[k % sizes.len()];
        [s, 0.01, -0.02, s]
    };
    for (stdin, columns) in [
        (directions_only(&input(60, None)), 6),
        (input(60, None), 8),
        (input(60, Some(&d)), 12),
    ] {
        let run = weft(&["bsdf", "pdf", "--fabric", &fabric], &stdin);
        assert!(run.status.success(), "{}", run.stderr);
        let mut lines = run.stdout.lines();
        let header = stdin.lines().next().unwrap();
        assert_eq!(lines.next().unwrap(), format!("{header},pdf"));
        let mut positive = 0;
        for line in lines {
            let x = numbers(line);
            let (wi, wo) = (vec3(&x.f32s[0..3]), vec3(&x.f32s[3..6]));
            let fp = footprint(&x, columns);
            let want = if wo.z < 0.0 {
                0.0
            } else {
                cloth.sampler(fp.as_ref().unwrap_or(&far()), wo).pdf(wi)
            };
            assert_eq!(x.f32s[columns], want, "{line}");
            positive += usize::from(want > 0.0);
        }
        assert!(positive > 40, "{positive}");
    }
}

#[test]
fn sample_draws_the_library_s_samples() {
    let fabric = fabric_file("woven-sample.toml", WOVEN);
    let cloth = woven_cloth();
    let wo = weft_bsdf::normalize_f64([0.3, -0.2, 0.8]).unwrap();
    for (extra, fp) in [
        (vec![], far()),
        // In a gap (cell 4.05, 1.05), so that samples go through it.
        (vec!["--uv", "0.405,0.105"], Footprint::point(0.405, 0.105)),
        (
            vec!["--uv", "0.405,0.105", "--duv", "0.05,0,0,0.05"],
            Footprint {
                duv: Some([0.05, 0.0, 0.0, 0.05]),
                ..Footprint::point(0.405, 0.105)
            },
        ),
    ] {
        let mut args = vec![
            "bsdf",
            "sample",
            "--fabric",
            &fabric,
            "--wo",
            "0.3,-0.2,0.8",
            "--count",
            "400",
            "--seed",
            "5",
        ];
        args.extend(extra.iter().copied());
        let run = weft(&args, "");
        assert!(run.status.success(), "{}", run.stderr);
        let sampler = cloth.sampler(&fp, wo);
        let mut rng = weft_render::SampleStream::from_seed(5, 0);
        let mut lines = run.stdout.lines();
        assert_eq!(lines.next().unwrap(), "wi_x,wi_y,wi_z,pdf,r,g,b");
        let mut through = 0;
        for _ in 0..400 {
            let (u, v) = (rng.next_1d(), rng.next_2d());
            let Some(s) = sampler.sample(u, v) else {
                continue;
            };
            let x = numbers(lines.next().expect("a row per returned sample")).f32s;
            assert_eq!(vec3(&x[0..3]), s.wi, "{extra:?}");
            assert_eq!(x[3], s.pdf);
            assert_eq!(rgb(&x[4..]), s.weight.to_array());
            if s.specular {
                // Straight through a gap.
                assert_eq!(s.wi, -wo);
                through += 1;
            }
        }
        assert!(lines.next().is_none());
        assert!(through > 0, "{extra:?}: no sample went through a gap");
    }
}

#[test]
fn bad_input_names_the_line_and_column() {
    let fabric = fabric_file("woven-bad.toml", WOVEN);
    let head8 = "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v\n";
    for command in ["eval", "pdf"] {
        // (input, error, stdout lines: the header and the rows before the bad one; none
        // for a bad header)
        for (stdin, want, written) in [
            (
                "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,dudx,dvdx,dudy,dvdy\n0,0,1,0,0,1,0,0,0,0\n",
                "stdin line 1: the derivative columns dudx,dvdx,dudy,dvdy need the columns u,v before them",
                0,
            ),
            (
                &*format!("{head8}0,0,1,0,0,1,0.5,0.5\n0,0,1,0,0,1,0.5\n"),
                "stdin line 3: expected 8 columns (wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v), got 7",
                2,
            ),
            (
                &*format!("{head8}0,0,1,0,0,1,inf,0.5\n"),
                "stdin line 2: column 7 (u): 'inf' is not finite; expected a finite number",
                1,
            ),
            (
                &*format!("{head8}0,0,1,0,0,1,0.5,v\n"),
                "stdin line 2: column 8 (v): 'v' is not a number",
                1,
            ),
            (
                "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v,dudx,dvdx,dudy,dvdy\n0,0,1,0,0,1,0,0,0,NaN,0,0\n",
                "stdin line 2: column 10 (dvdx): 'NaN' is not finite",
                1,
            ),
            (
                "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v,dudx,dvdx,dudy,dvdy\n0,0,1,0,0,1,0,0,0,0,0,1e300\n",
                "stdin line 2: column 12 (dvdy): '1e300' is beyond the range of a 32-bit float",
                1,
            ),
            (
                "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u\n",
                "stdin line 1: expected the header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z (optionally followed by u,v",
                0,
            ),
        ] {
            let run = weft(&["bsdf", command, "--fabric", &fabric], stdin);
            assert!(!run.status.success(), "{command}: {stdin}");
            assert!(run.stderr.contains(want), "{command}: {}", run.stderr);
            assert_eq!(
                run.stdout.lines().count(),
                written,
                "{command}: {}",
                run.stdout
            );
        }
    }
    for (args, want) in [
        (vec!["--duv", "0,0,0,0"], "--uv"),
        (
            vec!["--uv", "0.5"],
            "--uv '0.5': expected 2 numbers u,v, got 1 field(s)",
        ),
        (
            vec!["--uv", "0.5,nan"],
            "--uv '0.5,nan': v: 'nan' is not finite",
        ),
        (
            vec!["--uv", "0,0", "--duv", "0,0,0,1e40"],
            "--duv '0,0,0,1e40': dvdy: beyond the range of a 32-bit float",
        ),
    ] {
        let mut a = vec![
            "bsdf", "sample", "--fabric", &fabric, "--wo", "0,0,1", "--count", "3",
        ];
        a.extend(args.iter().copied());
        let run = weft(&a, "");
        assert!(!run.status.success(), "{args:?}");
        assert!(run.stderr.contains(want), "{args:?}: {}", run.stderr);
        assert!(run.stdout.is_empty(), "{}", run.stdout);
    }
}

/// `tests/data/no-weave/NAME`: outputs of a binary built before the weave's columns existed
/// (branch b13 at 9cc09f8: main with the node rule of `cf4722e`, whose far field they
/// record; written with the commands of the test below).
fn before(name: &str) -> String {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/no-weave")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Whether `got` is `want` up to the far-field kernel's last bits: the same lines and
/// fields, each field the same text or a number close to the recorded one. The files were
/// written before the kernel's arithmetic last changed, so a tolerance keeps them the
/// record of a binary older than the code under test. What it guards against, a weave
/// column, a lost line or a changed lobe, moves values by 1e-2 and more:
/// - values (pdf, r, g, b) within `REL` relative: a quarter of the 2e-4 within which the
///   kernel matches the independent reference (`tests/spec_reference.rs` of weft-bsdf);
/// - the components of a direction (`wi_*`, `wo_*`, unit vectors) within `UNIT` absolute:
///   a direction's components carry rounding of their vector's length, 1, not of their
///   own size (one unit in the last place of 1 is 6e-8), so a component near 0 cannot be
///   held to a relative tolerance; `UNIT` allows some 16 such units.
fn same_far_field(got: &str, want: &str) -> bool {
    const REL: f64 = 5e-5;
    const UNIT: f64 = 1e-6;
    let (got, want): (Vec<&str>, Vec<&str>) = (got.lines().collect(), want.lines().collect());
    let Some((header, _)) = want.split_first() else {
        return got.is_empty();
    };
    let unit: Vec<bool> = header
        .split(',')
        .map(|c| c.starts_with("wi_") || c.starts_with("wo_"))
        .collect();
    got.len() == want.len()
        && got.iter().zip(&want).all(|(g, w)| {
            let (g, w): (Vec<&str>, Vec<&str>) = (g.split(',').collect(), w.split(',').collect());
            g.len() == w.len()
                && g.len() == unit.len()
                && g.iter().zip(&w).zip(&unit).all(|((a, b), &unit)| {
                    a == b
                        || match (a.parse::<f64>(), b.parse::<f64>()) {
                            (Ok(x), Ok(y)) if unit => (x - y).abs() <= UNIT,
                            (Ok(x), Ok(y)) => (x - y).abs() <= REL * x.abs().max(y.abs()),
                            _ => false,
                        }
                })
        })
}

/// The comparison's tolerances, by hand: a value 4e-5 relative off passes and 6e-5 fails;
/// a direction component 9e-7 off passes whatever its size, 1.1e-6 fails; a lost field or
/// line fails.
#[test]
fn the_far_field_comparison_holds_its_tolerances() {
    let want = "wi_x,pdf\n-0.000369504094,2.0\n";
    assert!(same_far_field(want, want));
    assert!(same_far_field("wi_x,pdf\n-0.000368604094,2.00008\n", want));
    assert!(!same_far_field("wi_x,pdf\n-0.000369504094,2.00012\n", want));
    assert!(!same_far_field("wi_x,pdf\n-0.000368404094,2.0\n", want));
    assert!(!same_far_field("wi_x,pdf\n-0.000369504094\n", want));
    assert!(!same_far_field("wi_x,pdf\n", want));
}

#[test]
fn without_a_weave_the_outputs_are_those_of_before() {
    let pairs = before("pairs.csv");
    for key in ["linen-plain", "polyester-satin-charmeuse", "velvet"] {
        for command in ["eval", "pdf"] {
            let run = weft(&["bsdf", command, "--fabric", key], &pairs);
            assert!(run.status.success(), "{}", run.stderr);
            assert!(
                same_far_field(&run.stdout, &before(&format!("{command}-{key}.csv"))),
                "{command} {key}: the output changed:\n{}",
                run.stdout
            );
        }
        let run = weft(
            &[
                "bsdf",
                "sample",
                "--fabric",
                key,
                "--wo",
                "0.3,-0.2,0.8",
                "--count",
                "40",
                "--seed",
                "3",
            ],
            "",
        );
        assert!(run.status.success(), "{}", run.stderr);
        assert!(
            same_far_field(&run.stdout, &before(&format!("sample-{key}.csv"))),
            "sample {key}"
        );
        // A fabric file without weave keys, too; and u,v columns change nothing there.
        let file = fabric_file(
            &format!("plain-{key}.toml"),
            &format!("preset = \"{key}\"\n"),
        );
        let run = weft(&["bsdf", "eval", "--fabric", &file], &pairs);
        assert!(
            same_far_field(&run.stdout, &before(&format!("eval-{key}.csv"))),
            "eval {key} from a file"
        );
        let with_uv: String = pairs
            .lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 0 {
                    format!("{l},u,v\n")
                } else {
                    format!("{l},0.37,{}\n", i as f64 * 0.1)
                }
            })
            .collect();
        let run = weft(&["bsdf", "eval", "--fabric", key], &with_uv);
        assert!(run.status.success(), "{}", run.stderr);
        let strip = |line: &str| {
            let x: Vec<&str> = line.split(',').collect();
            [&x[..6], &x[8..]].concat().join(",")
        };
        let got: Vec<String> = run.stdout.lines().map(strip).collect();
        assert!(
            same_far_field(&got.join("\n"), &before(&format!("eval-{key}.csv"))),
            "{key}: u,v change nothing without a weave"
        );
    }
}

#[test]
fn show_writes_the_weave_back_and_without_one_what_it_wrote_before() {
    for key in weft_bsdf::PRESET_KEYS {
        let run = weft(&["bsdf", "show", key], "");
        assert!(run.status.success(), "{}", run.stderr);
        let want = format!(
            "# Preset {key}: {}.\n{}",
            weft_fabric::preset_description(key).unwrap(),
            weft_fabric::to_toml(&preset(key).unwrap())
        );
        assert_eq!(run.stdout, want);
    }
    let fabric = fabric_file("woven-show.toml", WOVEN);
    let run = weft(&["bsdf", "show", &fabric], "");
    assert!(run.status.success(), "{}", run.stderr);
    assert!(
        run.stdout.contains("\ntransmission = [0.5, 0.5, 0.5]\n"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout
            .contains("\n[weave]\npattern = \"twill\"\nover = 2\nunder = 1\ndirection = \"z\"\n"),
        "{}",
        run.stdout
    );
    let shown = fabric_file("woven-shown.toml", &run.stdout);
    let again = weft(&["bsdf", "show", &shown], "");
    assert_eq!(again.stdout, run.stdout, "show of what show wrote");
    // And it evaluates alike.
    let stdin = input(50, None);
    let a = weft(&["bsdf", "eval", "--fabric", &fabric], &stdin);
    let b = weft(&["bsdf", "eval", "--fabric", &shown], &stdin);
    assert!(a.status.success() && a.stdout == b.stdout);
}
