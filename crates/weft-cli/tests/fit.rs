//! `weft fit`: synthesise, fit, write the fabric and the plot; bad input fails clearly.

mod common;

use common::{scratch, weft};

fn path_str(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn synthesise_fit_and_write_the_fabric_and_plot() {
    let data = scratch("fit-linen.csv");
    let run = weft(
        &[
            "fit",
            "--synthesize",
            "linen-plain",
            "--noise",
            "0.02",
            "--seed",
            "3",
            "--step",
            "10",
            "-o",
            path_str(&data),
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    let text = std::fs::read_to_string(&data).unwrap();
    assert!(text.starts_with("# synthetic"), "{text}");
    assert!(
        text.contains("\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n"),
        "{text}"
    );

    // Start from a fabric file whose lobe widths are 25% off.
    let mut start = weft_bsdf::preset("linen-plain").unwrap();
    for t in &mut start.threads {
        t.gamma_s *= 1.25;
        t.gamma_v *= 0.75;
    }
    let init = scratch("fit-start.toml");
    std::fs::write(&init, weft_fabric::to_toml(&start)).unwrap();
    let fitted = scratch("fit-fitted.toml");
    let plot = scratch("fit-plot.png");
    let run = weft(
        &[
            "fit",
            path_str(&data),
            "--init",
            path_str(&init),
            "--free",
            "gamma_s,gamma_v",
            "--starts",
            "2",
            "-o",
            path_str(&fitted),
            "--plot",
            path_str(&plot),
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    assert!(run.stdout.contains("relative RMS"), "{}", run.stdout);
    assert!(
        run.stdout.contains("warp.gamma_s") && run.stdout.contains("+- 1 sigma"),
        "{}",
        run.stdout
    );
    let back = weft_fabric::load(&fitted).unwrap();
    for t in &back.threads {
        assert!((t.gamma_s - 12.0).abs() < 0.5, "{}", run.stdout);
        assert!((t.gamma_v - 24.0).abs() < 2.4, "{}", run.stdout);
    }
    // Everything not free is the start's.
    assert_eq!(back.threads[0].albedo, start.threads[0].albedo);
    assert_eq!(back.threads[1].offsets, start.threads[1].offsets);
    let png = std::fs::read(&plot).unwrap();
    assert!(
        png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000,
        "{} bytes",
        png.len()
    );
}

#[test]
fn bad_rows_and_names_fail_with_the_place() {
    let data = scratch("fit-bad.csv");
    std::fs::write(
        &data,
        "# c\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n30,0,30,180,1,1,1\n30,0,30,180,1,NaN,1\n",
    )
    .unwrap();
    let run = weft(&["fit", path_str(&data), "--init", "velvet"], "");
    assert!(!run.status.success());
    assert!(
        run.stderr.contains(&format!(
            "{}:4: g: expected a finite number",
            data.display()
        )),
        "{}",
        run.stderr
    );

    std::fs::write(
        &data,
        "theta_i,phi_i,theta_o,phi_o,r,g,b\n30,0,30,180,1,1,1\n",
    )
    .unwrap();
    let run = weft(
        &[
            "fit",
            path_str(&data),
            "--init",
            "velvet",
            "--free",
            "warp.gamma",
        ],
        "",
    );
    assert!(!run.status.success());
    assert!(
        run.stderr.contains("--free") && run.stderr.contains("unknown parameter 'warp.gamma'"),
        "{}",
        run.stderr
    );
    assert!(
        run.stderr.contains("warp.gamma_s, warp.gamma_v"),
        "{}",
        run.stderr
    );

    let run = weft(
        &[
            "fit",
            path_str(&data),
            "--init",
            "velvet",
            "--free",
            "warp.albedo,warp.kd",
        ],
        "",
    );
    assert!(!run.status.success());
    assert!(
        run.stderr.contains("3 residuals"),
        "one row cannot fit four parameters: {}",
        run.stderr
    );

    let run = weft(&["fit", path_str(&data)], "");
    assert!(
        !run.status.success() && run.stderr.contains("--init"),
        "{}",
        run.stderr
    );

    let run = weft(&["fit", "--synthesize", "velvet"], "");
    assert!(
        !run.status.success() && run.stderr.contains("-o"),
        "{}",
        run.stderr
    );
}

#[test]
fn a_woven_start_keeps_its_weave_and_transmission() {
    let data = scratch("fit-woven.csv");
    let run = weft(
        &[
            "fit",
            "--synthesize",
            "linen-plain",
            "--step",
            "15",
            "-o",
            path_str(&data),
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    // linen-plain with lobes 20% too wide, woven as a 2/1 s twill that lets light through.
    let init = scratch("fit-woven-start.toml");
    std::fs::write(
        &init,
        "preset = \"linen-plain\"\ntransmission = [0.6, 0.5, 0.4]\n[warp]\ngamma_s = 14.4\n\
         [weft]\ngamma_s = 14.4\n[weave]\npattern = \"twill\"\nover = 2\nunder = 1\n\
         direction = \"s\"\nwarp_density = 80.0\nweft_density = 60.0\nshadows = \"resolved\"\n",
    )
    .unwrap();
    let fitted = scratch("fit-woven-fitted.toml");
    let run = weft(
        &[
            "fit",
            path_str(&data),
            "--init",
            path_str(&init),
            "--free",
            "gamma_s",
            "--starts",
            "1",
            "-o",
            path_str(&fitted),
        ],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    let start = weft_fabric::load_file(&init).unwrap();
    let back = weft_fabric::load_file(&fitted).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.weave, start.weave);
    assert_eq!(back.pattern, start.pattern);
    assert_eq!(back.transmission, start.transmission);
    // The far field was fitted: linen's own 12 degrees, from 14.4.
    for t in &back.params.threads {
        assert!((t.gamma_s - 12.0).abs() < 0.3, "{}", t.gamma_s);
    }
}
