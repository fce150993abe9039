//! `--exposure` takes a finite number of stops: NaN, infinities and 1e30 used to be
//! accepted by `weft render` and `weft merge` and gave a black PNG.

mod common;

use common::{scratch, weft};

#[test]
fn non_finite_or_huge_exposures_are_refused_before_any_work() {
    let out = scratch("exposure.png");
    let out = out.to_str().unwrap();
    for stops in ["nan", "inf", "-inf", "1e30", "-1e30"] {
        for command in [
            vec!["render", "--spp", "1", "--resolution", "8x8", "-o", out],
            vec!["merge", "nothing.exr", "-o", "merged.exr"],
        ] {
            let flag = format!("--exposure={stops}");
            let mut args = command.clone();
            args.push(&flag);
            let run = weft(&args, "");
            assert!(
                !run.status.success()
                    && run.stderr.contains("--exposure")
                    && run.stderr.contains("finite number of stops"),
                "{} --exposure {stops}: {}\n{}",
                command[0],
                run.status,
                run.stderr
            );
        }
    }
    let run = weft(
        &[
            "render",
            "--spp",
            "1",
            "--resolution",
            "8x8",
            "--exposure",
            "-1.5",
            "-o",
            out,
        ],
        "",
    );
    assert!(run.status.success(), "--exposure -1.5: {}", run.stderr);
}
