//! Time budgets end the render with a consistent image and a checkpoint.

use super::*;

#[test]
fn a_time_budget_ends_the_render_with_a_consistent_image_and_a_checkpoint() {
    let out = scratch("time.exr");
    let ckpt = scratch("time.ckpt");
    clean(&[&out, &ckpt]);
    let target: u32 = 100_000_000;
    let start = Instant::now();
    let run = weft_within(
        &[
            "render",
            CORNELL,
            "--resolution",
            "24x18",
            "--spp",
            &target.to_string(),
            "--time",
            "1s",
            "--threads",
            "2",
            "-o",
            s(&out),
        ],
        Duration::from_secs(20),
    );
    let took = start.elapsed();
    assert_ok(&run, "--time 1s");
    assert!(took < Duration::from_secs(20), "--time 1s took {took:?}");
    assert!(
        took > Duration::from_millis(500),
        "--time 1s ended after {took:?}: the budget was not used"
    );
    let hint = format!("weft render --resume {}", ckpt.display());
    assert!(
        run.stderr.contains(&hint),
        "no resume hint '{hint}' on stderr:\n{}",
        run.stderr
    );
    assert!(
        ckpt.exists(),
        "no checkpoint {} after --time",
        ckpt.display()
    );
    let part = read_part(&out);
    let n = uniform_spp(&part);
    assert!(
        (1..target).contains(&n),
        "the image after --time 1s has {n} spp, expected 1..{target}"
    );
}
