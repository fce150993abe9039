//! Bad input gives a clear error naming the file, the line and what was expected.

use std::path::Path;
use weft_fit::{Dataset, FitError, ParamSpace, Quantity, space};

fn parse(text: &str) -> Result<Dataset, FitError> {
    Dataset::parse(text, Path::new("meas.csv"), Quantity::Conventional)
}

fn message(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

const HEADER: &str = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";

#[test]
fn empty_file() {
    for text in ["", "\n\n", "# only a comment\n"] {
        let m = message(text);
        assert!(
            m.starts_with("meas.csv:0:") && m.contains("no header"),
            "{m}"
        );
    }
    let m = message(HEADER);
    assert!(
        m.starts_with("meas.csv:1:") && m.contains("no measurements"),
        "{m}"
    );
}

#[test]
fn wrong_header() {
    let m = message("# comment\ntheta_i,phi_i,theta_o,phi_o,red,green,blue\n30,0,30,180,1,1,1\n");
    assert!(m.starts_with("meas.csv:2:"), "{m}");
    assert!(m.contains("theta_i,phi_i,theta_o,phi_o,r,g,b"), "{m}");
    let m = message("theta_i,phi_i,theta_o,phi_o,r,g,b,w\n");
    assert!(m.starts_with("meas.csv:1:") && m.contains("weight"), "{m}");
}

#[test]
fn nan_and_non_numbers() {
    let m = message(&format!("{HEADER}30,0,30,180,1,1,1\n30,0,30,180,NaN,1,1\n"));
    assert!(
        m.starts_with("meas.csv:3:") && m.contains("r: expected a finite number"),
        "{m}"
    );
    let m = message(&format!("{HEADER}30,0,30,180,1,x,1\n"));
    assert!(
        m.starts_with("meas.csv:2:") && m.contains("g: expected a number, got 'x'"),
        "{m}"
    );
    let m = message(&format!("{HEADER}30,0,30,180,1,1\n"));
    assert!(
        m.starts_with("meas.csv:2:") && m.contains("expected 7 comma-separated values, got 6"),
        "{m}"
    );
}

#[test]
fn angles_out_of_range() {
    let m = message(&format!("{HEADER}-10,0,30,180,1,1,1\n"));
    assert!(
        m.starts_with("meas.csv:2:") && m.contains("theta_i: expected a polar angle in [0, 90]"),
        "{m}"
    );
    let m = message(&format!("{HEADER}10,0,95,180,1,1,1\n"));
    assert!(
        m.contains("theta_o: expected a polar angle in [0, 90] degrees, got 95"),
        "{m}"
    );
    let m = message(&format!("{HEADER}10,-400,30,180,1,1,1\n"));
    assert!(
        m.contains("phi_i: expected an azimuth in [-360, 360]"),
        "{m}"
    );
    // f = F / cos(theta_i) has no value at grazing light; F does.
    let m = message(&format!("{HEADER}90,0,30,180,1,1,1\n"));
    assert!(m.contains("--quantity projected"), "{m}");
    Dataset::parse(
        &format!("{HEADER}90,0,30,180,1,1,1\n"),
        Path::new("x"),
        Quantity::Projected,
    )
    .unwrap();
}

#[test]
fn byte_order_mark_and_crlf_are_accepted() {
    let d = parse("\u{feff}theta_i,phi_i,theta_o,phi_o,r,g,b\r\n30,0,30,180,1,2,3\r\n").unwrap();
    assert_eq!(d.points[0].value, [1.0, 2.0, 3.0]);
}

#[test]
fn weights() {
    let d = parse("theta_i,phi_i,theta_o,phi_o,r,g,b,weight\n30,0,30,180,1,2,3,0.5\n").unwrap();
    assert_eq!(d.points[0].weight, 0.5);
    assert_eq!(d.points[0].value, [1.0, 2.0, 3.0]);
    let m = message("theta_i,phi_i,theta_o,phi_o,r,g,b,weight\n30,0,30,180,1,2,3,-1\n");
    assert!(
        m.starts_with("meas.csv:2:") && m.contains("weight: expected a value >= 0"),
        "{m}"
    );
}

#[test]
fn directions_follow_the_frame() {
    // theta 90, phi 90 is along v; theta 0 is n.
    let d = parse(&format!("{HEADER}0,0,90,90,1,1,1\n")).unwrap();
    let p = &d.points[0];
    assert!((p.wi - weft_bsdf::Vec3::Z).length() < 1e-7, "{:?}", p.wi);
    assert!((p.wo - weft_bsdf::Vec3::Y).length() < 1e-7, "{:?}", p.wo);
}

#[test]
fn missing_file_names_it() {
    let m = Dataset::load(Path::new("/nonexistent/meas.csv"), Quantity::Conventional)
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("/nonexistent/meas.csv:"), "{m}");
}

#[test]
fn unknown_parameter_lists_valid_names() {
    let m = space::parse_list("warp.gamma_s,warp.gama_v")
        .unwrap_err()
        .to_string();
    assert!(m.contains("unknown parameter 'warp.gama_v'"), "{m}");
    for name in [
        "warp.gamma_v",
        "weft.albedo.g",
        "warp.offset_scale",
        "warp.albedo",
        "kd",
    ] {
        assert!(m.contains(name), "{name} missing from: {m}");
    }
    assert!(space::parse_list("wrap.kd").is_err());
}

#[test]
fn groups_expand() {
    let names = |l: &str| -> Vec<String> {
        space::parse_list(l)
            .unwrap()
            .iter()
            .map(|p| p.name())
            .collect()
    };
    assert_eq!(
        names("warp.albedo"),
        ["warp.albedo.r", "warp.albedo.g", "warp.albedo.b"]
    );
    assert_eq!(
        names("gamma_s,warp.gamma_s"),
        ["warp.gamma_s", "weft.gamma_s"]
    );
    assert_eq!(names("albedo").len(), 6);
    let weft = names("weft");
    assert_eq!(weft.len(), 9);
    assert!(weft.iter().all(|n| n.starts_with("weft.")), "{weft:?}");
}

#[test]
fn unfittable_parameters() {
    // Silk crepe's weft offsets are all 0: an offset scale does nothing there.
    let silk = weft_bsdf::preset("silk-crepe-de-chine").unwrap();
    let m = ParamSpace::new(silk, space::parse_list("weft.offset_scale").unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("weft.offset_scale") && m.contains("every tangent offset"),
        "{m}"
    );
    let m = ParamSpace::new(weft_bsdf::preset("velvet").unwrap(), Vec::new())
        .unwrap_err()
        .to_string();
    assert!(m.contains("no free parameters"), "{m}");
}

#[test]
fn invisible_characters_in_the_header_are_shown_escaped() {
    // A second byte order mark (a tool that adds one to a file that has one), or one
    // after a comment (files joined with cat): before, the header looked identical.
    for (text, shown) in [
        (
            "\u{feff}\u{feff}theta_i,phi_i,theta_o,phi_o,r,g,b\n",
            "\\u{feff}theta_i",
        ),
        (
            "# c\n\u{feff}theta_i,phi_i,theta_o,phi_o,r,g,b\n",
            "\\u{feff}theta_i",
        ),
        (
            "theta_i,phi_i,\u{200b}theta_o,phi_o,r,g,b\n",
            "\\u{200b}theta_o",
        ),
        ("theta_i,phi_i,theta_o,phi_o,r,g,b\u{0}\n", "b\\u{0}"),
    ] {
        let m = message(&format!("{text}30,0,30,180,1,1,1\n"));
        assert!(m.contains(shown), "{m}");
        assert!(m.contains("invisible"), "{m}");
    }
}

#[test]
fn huge_values_are_quoted_as_a_bounded_excerpt() {
    // Before: a 50 kB header or field was echoed in full (a longer line is refused
    // by the line-length limit).
    let long = "x".repeat(50_000);
    let m = message(&format!("{long}\n30,0,30,180,1,1,1\n"));
    assert!(m.len() < 400, "{} bytes of message", m.len());
    assert!(m.contains("xxx... (50000 bytes)"), "{m}");
    let m = message(&format!("{HEADER}30,0,30,180,{long},1,1\n"));
    assert!(m.len() < 400, "{} bytes of message", m.len());
    assert!(
        m.contains("r: expected a number") && m.contains("(50000 bytes)"),
        "{m}"
    );
    // Characters are not cut in half.
    let wide = "\u{e9}".repeat(1000);
    let m = message(&format!("{HEADER}30,0,30,180,1,{wide},1\n"));
    assert!(m.contains("(2000 bytes)"), "{m}");
}

#[test]
fn field_errors_name_the_field_and_column() {
    let m = message(&format!("{HEADER}30,0,30,180,1,NaN,1\n"));
    assert!(
        m.starts_with("meas.csv:2: g: expected a finite number, got 'NaN'"),
        "{m}"
    );
    assert!(m.contains("field 6, column 15"), "{m}");
    let m = message(&format!("{HEADER}30,0,30,180,1,,1\n"));
    assert!(
        m.contains("g: expected a number, got an empty field"),
        "{m}"
    );
    let m = message(&format!("{HEADER}30,0,30,180,1e999,1,1\n"));
    assert!(
        m.contains("r: expected a finite number, got '1e999'"),
        "{m}"
    );
}

#[test]
fn wrong_column_counts_quote_the_row_and_the_columns() {
    let m = message(&format!("{HEADER}30,0,30,180,1,1,1,1\n"));
    assert!(
        m.starts_with("meas.csv:2: expected 7 comma-separated values"),
        "{m}"
    );
    assert!(m.contains("got 8 in '30,0,30,180,1,1,1,1'"), "{m}");
    assert!(m.contains("theta_i,phi_i,theta_o,phi_o,r,g,b"), "{m}");
}

#[test]
fn other_separators_are_named() {
    let m = message("theta_i;phi_i;theta_o;phi_o;r;g;b\n30;0;30;180;1;1;1\n");
    assert!(m.starts_with("meas.csv:1:") && m.contains("';'"), "{m}");
    let m = message("theta_i\tphi_i\ttheta_o\tphi_o\tr\tg\tb\n30\t0\t30\t180\t1\t1\t1\n");
    assert!(m.contains("tab"), "{m}");
    let m = message("30,0,30,180,1,1,1\n");
    assert!(m.contains("no header line"), "{m}");
}

#[test]
fn values_and_weights_beyond_any_measurement_are_refused() {
    // So that no sum of squares over the file can overflow.
    let m = message(&format!("{HEADER}30,0,30,180,1e300,1,1\n"));
    assert!(
        m.starts_with("meas.csv:2: r: expected a value of magnitude at most 1e12"),
        "{m}"
    );
    let m = message(&format!("{HEADER}1e300,0,30,180,1,1,1\n"));
    assert!(m.contains("got 1e300") && m.len() < 200, "{m}");
    let m = message("theta_i,phi_i,theta_o,phi_o,r,g,b,weight\n30,0,30,180,1,1,1,inf\n");
    assert!(m.contains("weight: expected a finite number"), "{m}");
}
