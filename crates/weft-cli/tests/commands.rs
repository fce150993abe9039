//! `weft bsdf presets`, `show`, `albedo` and the help text.

mod common;

use common::{scratch, weft};
use weft_bsdf::{DEFAULT_RESOLUTION, Fabric, PRESET_KEYS, Vec3, directional_albedo, preset};

#[test]
fn presets_lists_every_key_in_order_with_a_description() {
    let run = weft(&["bsdf", "presets"], "");
    assert!(run.status.success(), "{}", run.stderr);
    let keys: Vec<&str> = run
        .stdout
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(keys, PRESET_KEYS);
    for line in run.stdout.lines() {
        assert!(line.split_whitespace().count() > 3, "a description: {line}");
    }
}

#[test]
fn show_round_trips_through_a_file_for_every_preset() {
    for key in PRESET_KEYS {
        let run = weft(&["bsdf", "show", key], "");
        assert!(run.status.success(), "{}", run.stderr);
        assert!(
            !run.stdout.contains("preset ="),
            "explicit parameters: {}",
            run.stdout
        );
        let path = scratch(&format!("{key}.toml"));
        std::fs::write(&path, &run.stdout).unwrap();
        assert_eq!(
            weft_fabric::load(&path).unwrap(),
            preset(key).unwrap(),
            "{key}"
        );
        // Showing the file again gives the same parameters, without the preset comment.
        let again = weft(&["bsdf", "show", path.to_str().unwrap()], "");
        assert!(again.status.success(), "{}", again.stderr);
        assert_eq!(
            weft_fabric::parse(&again.stdout, "again").unwrap(),
            preset(key).unwrap()
        );
    }
    let run = weft(&["bsdf", "show", "satin"], "");
    assert!(!run.status.success());
    assert!(
        run.stderr.contains("unknown fabric 'satin'"),
        "{}",
        run.stderr
    );
    assert!(
        run.stderr.contains("polyester-satin-charmeuse"),
        "lists the keys: {}",
        run.stderr
    );
}

/// The grid of spec section 7 as the command documents it.
const POLAR: [f32; 7] = [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0];
const AZIMUTH: [f32; 3] = [0.0, 45.0, 90.0];

#[test]
fn albedo_csv_is_well_formed_and_matches_the_library() {
    let res = (16u32, 32u32);
    let run = weft(
        &[
            "bsdf",
            "albedo",
            "--fabric",
            "silk-shot",
            "--format",
            "csv",
            "--resolution",
            "16,32",
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    let mut lines = run.stdout.lines();
    assert_eq!(
        lines.next(),
        Some("fabric,theta_o,phi_o,rho_r,rho_g,rho_b,error_r,error_g,error_b,above_1")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), POLAR.len() * AZIMUTH.len());
    let fabric = Fabric::preset("silk-shot").unwrap();
    let mut k = 0;
    for theta in POLAR {
        for phi in AZIMUTH {
            let row = &rows[k];
            k += 1;
            assert_eq!(row.len(), 10);
            assert_eq!(row[0], "silk-shot");
            assert_eq!(row[1].parse::<f32>().unwrap(), theta);
            assert_eq!(row[2].parse::<f32>().unwrap(), phi);
            let x: Vec<f32> = row[3..9].iter().map(|c| c.parse().unwrap()).collect();
            // The test's own wo and the library's integral.
            let (st, ct) = theta.to_radians().sin_cos();
            let (sp, cp) = phi.to_radians().sin_cos();
            let a = directional_albedo(&fabric, Vec3::new(st * cp, st * sp, ct), res);
            let want = [a.value.to_array(), a.error.to_array()].concat();
            for (got, want) in x.iter().zip(&want) {
                assert!(
                    (got - want).abs() <= 1e-6 * want.abs() + 1e-12,
                    "{row:?} vs {want:?}"
                );
            }
            let above = a.value.max_element() > 1.0;
            assert_eq!(row[9], above.to_string());
        }
    }
}

#[test]
fn albedo_markdown_for_all_presets_flags_entries_above_one() {
    let run = weft(&["bsdf", "albedo", "--all", "--resolution", "4,8"], "");
    assert!(run.status.success(), "{}", run.stderr);
    for key in PRESET_KEYS {
        let section = run
            .stdout
            .split(&format!("## {key}\n"))
            .nth(1)
            .unwrap_or_else(|| panic!("section {key}"));
        let rows: Vec<&str> = section
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| theta_o"))
            .take_while(|_| true)
            .collect();
        let rows = &rows[..POLAR.len() * AZIMUTH.len()];
        for row in rows {
            // theta, phi, r, g, b, flag
            assert_eq!(row.matches('|').count(), 7, "{row}");
            assert_eq!(
                row.matches('±').count(),
                3,
                "an error estimate per channel: {row}"
            );
        }
        let flagged = rows.iter().filter(|r| r.contains("**yes**")).count();
        if flagged > 0 {
            assert!(section.contains("does not conserve energy"), "{key}");
        }
    }
    // The CSV of the same run says the same about which entries exceed 1, computed by
    // the library here.
    let fabric = Fabric::preset("velvet").unwrap();
    let a = directional_albedo(&fabric, Vec3::Z, (4, 8));
    let velvet = run.stdout.split("## velvet\n").nth(1).unwrap();
    let first = velvet.lines().find(|l| l.starts_with("| 0 | 0 |")).unwrap();
    assert_eq!(
        first.contains("**yes**"),
        a.value.max_element() > 1.0,
        "{first}"
    );
}

#[test]
fn albedo_needs_a_fabric_or_all() {
    let run = weft(&["bsdf", "albedo"], "");
    assert!(!run.status.success());
    let run = weft(&["bsdf", "albedo", "--all", "--fabric", "velvet"], "");
    assert!(!run.status.success());
    let run = weft(
        &[
            "bsdf",
            "albedo",
            "--fabric",
            "velvet",
            "--resolution",
            "1,8",
        ],
        "",
    );
    assert!(!run.status.success());
    assert!(run.stderr.contains("from 2 to 65536"), "{}", run.stderr);
    // The default resolution is the library's.
    let help = weft(&["bsdf", "albedo", "--help"], "");
    let default = format!(
        "[default: {},{}]",
        DEFAULT_RESOLUTION.0, DEFAULT_RESOLUTION.1
    );
    assert!(help.stdout.contains(&default), "{}", help.stdout);
}

#[test]
fn help_lists_every_command() {
    let run = weft(&["--help"], "");
    assert!(run.status.success());
    for command in [
        "weft bsdf presets",
        "weft bsdf show",
        "weft bsdf eval",
        "weft bsdf albedo",
    ] {
        assert!(
            run.stdout.contains(command),
            "{command} in:\n{}",
            run.stdout
        );
    }
    for sub in ["eval", "albedo"] {
        let help = weft(&["bsdf", sub, "--help"], "");
        for option in ["--fabric", "--tangent-samples", "--quadrature", "--fresnel"] {
            assert!(help.stdout.contains(option), "{sub}: {option}");
        }
    }
}

#[test]
fn albedo_flags_entries_above_one() {
    // No preset exceeds 1 on the grid, so make a fabric that must: albedo 40 in every
    // channel of both sets (albedos have no upper bound). The flag must agree with the
    // library's integral, entry by entry, and the note must be there.
    let path = scratch("bright.toml");
    std::fs::write(
        &path,
        "preset = \"linen-plain\"\n[warp]\nalbedo = [40, 40, 40]\n[weft]\nalbedo = [40, 40, 40]\n",
    )
    .unwrap();
    let file = path.to_str().unwrap();
    let run = weft(
        &["bsdf", "albedo", "--fabric", file, "--resolution", "8,16"],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    let fabric = Fabric::new(weft_fabric::load(&path).unwrap()).unwrap();
    let rows: Vec<&str> = run
        .stdout
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| theta_o"))
        .collect();
    assert_eq!(rows.len(), POLAR.len() * AZIMUTH.len());
    let mut flagged = 0;
    for (k, row) in rows.iter().enumerate() {
        let (theta, phi) = (POLAR[k / AZIMUTH.len()], AZIMUTH[k % AZIMUTH.len()]);
        let (st, ct) = theta.to_radians().sin_cos();
        let (sp, cp) = phi.to_radians().sin_cos();
        let a = directional_albedo(&fabric, Vec3::new(st * cp, st * sp, ct), (8, 16));
        let above = a.value.max_element() > 1.0;
        assert_eq!(row.contains("**yes**"), above, "{row} vs {:?}", a.value);
        flagged += usize::from(above);
    }
    assert!(flagged > 0, "albedo 40 must exceed 1 somewhere");
    let note = format!(
        "{flagged} of 21 entries exceed 1: the model is empirical and does not conserve energy"
    );
    assert!(run.stdout.contains(&note), "{}", run.stdout);
}
