//! `weft bsdf eval` against the library: the test normalises and evaluates with
//! `weft_bsdf` itself, the binary with its own CSV reading, and the two must agree.

mod common;

use common::{scratch, weft};
use weft_bsdf::{Fabric, FabricParams, FresnelMode, Quadrature, Vec3, preset};
use weft_stats::Pcg32;

const HEADER: &str = "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z";

/// Random direction pairs, unnormalised (lengths 0.5 to 3), mostly in the upper
/// hemisphere, a few below it (F = 0 there) and a few exact axis directions.
fn rows(seed: u64, n: usize) -> Vec<[f64; 6]> {
    let mut rng = Pcg32::new(seed);
    let mut out = vec![
        [0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 2.0, 1.0, 0.0, 0.0],
        [1.0, 0.0, 1.0, -1.0, 0.0, 1.0],
        [0.0, 1.0, 1.0, 0.0, -1.0, 1.0],
    ];
    while out.len() < n {
        let mut v = [0.0; 6];
        for x in &mut v {
            *x = 2.0 * rng.next_f64() - 1.0;
        }
        // Keep most z positive; leave one row in eight below the surface.
        if out.len() % 8 != 0 {
            v[2] = v[2].abs();
            v[5] = v[5].abs();
        }
        let s = 0.5 + 2.5 * rng.next_f64();
        out.push(v.map(|x| x * s));
    }
    out
}

fn csv_of(rows: &[[f64; 6]]) -> String {
    let mut s = format!("{HEADER}\n");
    for r in rows {
        let cells: Vec<String> = r.iter().map(|x| format!("{x}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

/// Runs eval and checks every output row against the library.
fn check(args: &[&str], params: FabricParams, rows: &[[f64; 6]]) {
    let fabric = Fabric::new(params).unwrap();
    let run = weft(args, &csv_of(rows));
    assert!(run.status.success(), "{}", run.stderr);
    let mut lines = run.stdout.lines();
    assert_eq!(lines.next(), Some("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b"));
    let mut count = 0;
    let mut nonzero = 0;
    for (line, input) in lines.zip(rows) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 9, "{line}");
        for c in &cells {
            // Nine significant digits: count the digits of the mantissa.
            let mantissa = c.split('e').next().unwrap();
            let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
            let significant = digits.trim_start_matches('0');
            let significant = if significant.is_empty() {
                "0".repeat(9)
            } else {
                significant.to_owned()
            };
            assert_eq!(significant.len(), 9, "{c} in {line}");
        }
        let x: Vec<f32> = cells.iter().map(|c| c.parse().unwrap()).collect();
        // The echoed vectors are the inputs normalised (computed here in f64).
        let wi_ref = unit([input[0], input[1], input[2]]);
        let wo_ref = unit([input[3], input[4], input[5]]);
        for k in 0..3 {
            assert!((f64::from(x[k]) - wi_ref[k]).abs() < 2e-7, "wi in {line}");
            assert!(
                (f64::from(x[3 + k]) - wo_ref[k]).abs() < 2e-7,
                "wo in {line}"
            );
        }
        // F of the echoed (exactly read back) vectors, from the library.
        let wi = Vec3::new(x[0], x[1], x[2]);
        let wo = Vec3::new(x[3], x[4], x[5]);
        let f = fabric.eval(wi, wo);
        assert_eq!([x[6], x[7], x[8]], f.to_array(), "F in {line}");
        // And F of the test's own normalisation, to a tolerance for one-ulp direction changes.
        let g = fabric.eval(
            Vec3::new(wi_ref[0] as f32, wi_ref[1] as f32, wi_ref[2] as f32),
            Vec3::new(wo_ref[0] as f32, wo_ref[1] as f32, wo_ref[2] as f32),
        );
        assert!(
            (g - f).abs().max_element() <= 1e-4 * g.abs().max_element() + 1e-12,
            "{line}"
        );
        if f.max_element() > 0.0 {
            nonzero += 1;
        }
        count += 1;
    }
    assert_eq!(count, rows.len(), "one output row per input row");
    assert!(nonzero > rows.len() / 2, "most rows have F > 0: {nonzero}");
}

#[test]
fn eval_matches_the_library_for_every_preset() {
    for (i, key) in weft_bsdf::PRESET_KEYS.iter().enumerate() {
        check(
            &["bsdf", "eval", "--fabric", key],
            preset(key).unwrap(),
            &rows(i as u64, 60),
        );
    }
}

#[test]
fn eval_overrides_reach_the_fabric() {
    let key = "polyester-satin-charmeuse";
    let mut params = preset(key).unwrap();
    params.tangent_samples = Some(3);
    params.quadrature = Quadrature::Midpoint;
    params.fresnel = FresnelMode::Schlick;
    let args = [
        "bsdf",
        "eval",
        "--fabric",
        key,
        "--tangent-samples",
        "3",
        "--fresnel",
        "schlick",
    ];
    check(&args, params, &rows(10, 40));

    let mut params = preset("silk-shot").unwrap();
    params.quadrature = Quadrature::ControlPoints;
    let args = [
        "bsdf",
        "eval",
        "--fabric",
        "silk-shot",
        "--quadrature",
        "control-points",
    ];
    check(&args, params, &rows(11, 40));
}

#[test]
fn eval_reads_a_fabric_file() {
    let path = scratch("eval-file.toml");
    std::fs::write(
        &path,
        "preset = \"velvet\"\n[warp]\ngamma_s = 9.5\nalbedo = [0.4, 0.2, 0.1]\n",
    )
    .unwrap();
    let mut params = preset("velvet").unwrap();
    params.threads[0].gamma_s = 9.5;
    params.threads[0].albedo = Vec3::new(0.4, 0.2, 0.1);
    check(
        &["bsdf", "eval", "--fabric", path.to_str().unwrap()],
        params,
        &rows(12, 40),
    );
}

#[test]
fn eval_streams_many_rows_in_order() {
    // More rows than one evaluation block (8192), so block boundaries are crossed.
    let rows = rows(13, 20_000);
    let run = weft(&["bsdf", "eval", "--fabric", "linen-plain"], &csv_of(&rows));
    assert!(run.status.success(), "{}", run.stderr);
    let fabric = Fabric::preset("linen-plain").unwrap();
    let lines: Vec<&str> = run.stdout.lines().skip(1).collect();
    assert_eq!(lines.len(), rows.len());
    for k in [0, 8191, 8192, 8193, 16_384, 19_999] {
        let x: Vec<f32> = lines[k].split(',').map(|c| c.parse().unwrap()).collect();
        let wi_ref = unit([rows[k][0], rows[k][1], rows[k][2]]);
        assert!(
            (f64::from(x[0]) - wi_ref[0]).abs() < 2e-7,
            "row {k} out of order"
        );
        let f = fabric.eval(Vec3::new(x[0], x[1], x[2]), Vec3::new(x[3], x[4], x[5]));
        assert_eq!([x[6], x[7], x[8]], f.to_array(), "row {k}");
    }
}

/// A malformed row: error naming its line, non-zero exit, exactly the rows before it
/// written.
fn assert_bad_row(body: &str, line: usize, rows_before: usize, says: &str) {
    let input = format!("{HEADER}\n{body}");
    let run = weft(&["bsdf", "eval", "--fabric", "linen-plain"], &input);
    assert!(!run.status.success(), "must fail:\n{input}");
    assert!(
        run.stderr.contains(&format!("stdin line {line}:")),
        "line {line} in: {}",
        run.stderr
    );
    assert!(run.stderr.contains(says), "'{says}' in: {}", run.stderr);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    let written = run.stdout.lines().count();
    assert_eq!(
        written,
        1 + rows_before,
        "header and the good rows only:\n{}",
        run.stdout
    );
}

#[test]
fn malformed_rows_name_their_line() {
    let good = "0,0,1,0.5,0,1\n";
    assert_bad_row(
        &format!("{good}0,0,1,0,0\n{good}"),
        3,
        1,
        "expected 6 columns",
    );
    assert_bad_row(&format!("{good}{good}0,0,1,0,0,1,1\n"), 4, 2, "got 7");
    assert_bad_row(
        "0,0,one,0,0,1\n",
        2,
        0,
        "column 3 (wi_z): 'one' is not a number",
    );
    assert_bad_row(
        &format!("{good}0,0,1,0,,1\n"),
        3,
        1,
        "column 5 (wo_y): '' is not a number",
    );
    assert_bad_row(
        &format!("{good}NaN,0,1,0,0,1\n"),
        3,
        1,
        "column 1 (wi_x): 'NaN' is not finite",
    );
    assert_bad_row(
        &format!("{good}0,0,1,0,0,inf\n"),
        3,
        1,
        "column 6 (wo_z): 'inf' is not finite",
    );
    assert_bad_row(
        &format!("{good}{good}0,0,0,0,0,1\n"),
        4,
        2,
        "wi is the zero vector",
    );
    assert_bad_row(
        &format!("{good}0,0,1,0,-0.0,0\n"),
        3,
        1,
        "wo is the zero vector",
    );
    // Blank lines are skipped but still counted.
    assert_bad_row(&format!("{good}\n\n0,0,x,0,0,1\n"), 5, 1, "not a number");
}

#[test]
fn a_missing_or_wrong_header_is_an_error() {
    let run = weft(&["bsdf", "eval", "--fabric", "linen-plain"], "");
    assert!(!run.status.success());
    assert!(run.stderr.contains("stdin is empty"), "{}", run.stderr);
    assert!(run.stdout.is_empty());

    let run = weft(
        &["bsdf", "eval", "--fabric", "linen-plain"],
        "0,0,1,0,0,1\n",
    );
    assert!(!run.status.success());
    assert!(
        run.stderr.contains(
            "stdin line 1: expected the header wi_x,wi_y,wi_z,wo_x,wo_y,wo_z (optionally followed by u,v and then dudx,dvdx,dudy,dvdy), got '0,0,1,0,0,1'"
        ),
        "{}",
        run.stderr
    );
    assert!(run.stdout.is_empty());

    // Spaces around names are allowed.
    let run = weft(
        &["bsdf", "eval", "--fabric", "linen-plain"],
        " wi_x, wi_y ,wi_z,wo_x,wo_y,wo_z\r\n0,0,1,0,0,1\r\n",
    );
    assert!(run.status.success(), "{}", run.stderr);
    assert_eq!(run.stdout.lines().count(), 2);
}

#[test]
fn a_bad_fabric_is_reported_before_reading_input() {
    let path = scratch("bad.toml");
    std::fs::write(&path, "preset = \"velvet\"\n\n[weft]\ngama_v = 3\n").unwrap();
    let run = weft(
        &["bsdf", "eval", "--fabric", path.to_str().unwrap()],
        &format!("{HEADER}\n"),
    );
    assert!(!run.status.success());
    let at = format!("{}:4:1: unknown key 'gama_v' in [weft]", path.display());
    assert!(run.stderr.contains(&at), "{}", run.stderr);
    assert!(
        run.stderr.contains("did you mean 'gamma_v'?"),
        "{}",
        run.stderr
    );

    let run = weft(&["bsdf", "eval", "--fabric", "velvet.tom"], "");
    assert!(!run.status.success());
    assert!(
        run.stderr.contains("unknown fabric 'velvet.tom'"),
        "{}",
        run.stderr
    );

    let run = weft(&["bsdf", "eval", "--fabric", "no/such/file.toml"], "");
    assert!(!run.status.success());
    assert!(
        run.stderr
            .contains("no/such/file.toml: the fabric file does not exist"),
        "{}",
        run.stderr
    );

    let run = weft(
        &[
            "bsdf",
            "eval",
            "--fabric",
            "velvet",
            "--tangent-samples",
            "0",
        ],
        "",
    );
    assert!(!run.status.success());
    assert!(run.stderr.contains("--tangent-samples"), "{}", run.stderr);
}

#[test]
fn a_bad_row_deep_in_a_block_stops_exactly_there() {
    // Rows are parsed in parallel chunks of 512 inside blocks of 8192: a bad row in the
    // middle of the second block must still leave exactly the rows before it, in order,
    // even though later chunks of its block parse fine.
    let good = rows(14, 9000);
    let mut input = csv_of(&good[..8192 + 700]);
    input.push_str("0,0,1,0,0\n");
    input.push_str(&csv_of(&good[8192 + 700..]).replacen(&format!("{HEADER}\n"), "", 1));
    let run = weft(&["bsdf", "eval", "--fabric", "silk-shot"], &input);
    assert!(!run.status.success());
    // Header on line 1, the good rows on lines 2 ..= 8893, the bad one on 8894.
    assert!(
        run.stderr.contains("stdin line 8894: expected 6 columns"),
        "{}",
        run.stderr
    );
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines.len(), 1 + 8192 + 700);
    let last: Vec<f64> = lines[8892].split(',').map(|c| c.parse().unwrap()).collect();
    let want = unit([good[8891][0], good[8891][1], good[8891][2]]);
    assert!(
        (last[0] - want[0]).abs() < 2e-7,
        "the last row written is the one before the bad row"
    );
}

/// A stream without line ends (`/dev/zero`) on stdin is refused after one over-long line,
/// for every `bsdf` command that reads stdin, instead of growing one line until memory
/// runs out.
#[test]
fn stdin_without_line_ends_is_refused_after_one_long_line() {
    if !std::path::Path::new("/dev/zero").exists() {
        return;
    }
    for args in [
        &["bsdf", "eval", "--fabric", "velvet"][..],
        &["bsdf", "pdf", "--fabric", "velvet"],
        &["bsdf", "material", "--bsdf", "<bsdf type=\"diffuse\"/>"],
    ] {
        let output = std::process::Command::new(common::binary())
            .args(args)
            .stdin(std::fs::File::open("/dev/zero").unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("line 1 is longer than 65536 bytes"),
            "{args:?}: {stderr}"
        );
        assert!(
            stderr.len() < 1000,
            "{args:?}: {} bytes of stderr",
            stderr.len()
        );
    }
}
