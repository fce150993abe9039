//! Interrupt and resume (SIGINT, SIGKILL): the result is bit-identical.

use super::*;

/// Resolution and spp of the interrupted renders: about 4-6 s on two cores in release, long
/// enough that the signal surely lands mid-render, short enough for CI.
const KILL_RES: &str = "48x36";
const KILL_SPP: u32 = 1536;

/// The uninterrupted render of the interrupt tests' command, with one thread (the
/// interrupted ones use two): shared by both tests, rendered once.
fn uninterrupted_reference() -> &'static Part {
    static REFERENCE: OnceLock<Part> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let out = scratch("uninterrupted.exr");
        clean(&[&out]);
        let spp = KILL_SPP.to_string();
        let run = render(&[
            CORNELL,
            "--resolution",
            KILL_RES,
            "--spp",
            &spp,
            "--threads",
            "1",
            "-o",
            s(&out),
        ]);
        assert_ok(&run, "the uninterrupted reference render");
        let part = read_part(&out);
        assert_eq!(uniform_spp(&part), KILL_SPP, "the reference's spp");
        part
    })
}

/// Starts the interrupt tests' render writing `out` and a checkpoint every `every`, and
/// waits until the checkpoint exists.
fn start_checkpointed_render(out: &Path, ckpt: &Path, every: &str, name: &str) -> common::Running {
    clean(&[out, ckpt, &out.with_extension("png")]);
    let spp = KILL_SPP.to_string();
    let mut running = spawn_weft(
        &[
            "render",
            CORNELL,
            "--resolution",
            KILL_RES,
            "--spp",
            &spp,
            "--threads",
            "2",
            "--checkpoint-every",
            every,
            "-o",
            s(out),
        ],
        name,
    );
    running.wait_for_file(ckpt, PATIENCE);
    assert!(
        running.try_status().is_none(),
        "`{}` ended right after its first checkpoint: the render is too short to interrupt; \
         stderr:\n{}",
        running.command(),
        running.stderr_so_far()
    );
    running
}

#[test]
fn sigint_then_resume_is_bit_identical_to_an_uninterrupted_render() {
    let out = scratch("sigint.exr");
    let ckpt = scratch("sigint.ckpt");
    // Passes last up to the checkpoint interval. With `0s` every pass would be one sample
    // (a few ms) followed by a checkpoint write (longer), so the signal would mostly land
    // between passes and a first signal that wrongly stops the pass in flight would go
    // unseen; with 250ms passes it lands mid-pass almost always.
    let mut running = start_checkpointed_render(&out, &ckpt, "250ms", "sigint");
    // Interrupt hundreds of samples in, not right after the first pass: a checkpoint that
    // lost precision (say, sums stored as f32) is still exact after one or two samples.
    std::thread::sleep(Duration::from_millis(300));
    running.signal("INT");
    let run = running.wait_timeout(PATIENCE);
    assert_ok(&run, "the render after SIGINT");
    let hint = format!("weft render --resume {}", ckpt.display());
    assert!(
        run.stderr.contains(&hint),
        "no resume hint '{hint}' on stderr:\n{}",
        run.stderr
    );
    assert!(ckpt.exists(), "no checkpoint after SIGINT");

    // The image written at the interrupt: a complete pass count, below the target.
    let partial = read_part(&out);
    let n = uniform_spp(&partial);
    assert!(
        (1..KILL_SPP).contains(&n),
        "the image written at SIGINT has {n} spp, expected 1..{KILL_SPP}"
    );

    let resumed = render(&["--resume", s(&ckpt), "-o", s(&out)]);
    assert_ok(&resumed, "the resumed render");
    assert!(
        !ckpt.exists(),
        "the checkpoint {} is still there after the resumed render reached its target",
        ckpt.display()
    );
    let done = read_part(&out);
    assert_same_pixels(
        &done,
        uninterrupted_reference(),
        "SIGINT + resume vs uninterrupted",
    );
}

#[test]
fn sigkill_after_a_checkpoint_then_resume_is_bit_identical() {
    let out = scratch("sigkill.exr");
    let ckpt = scratch("sigkill.ckpt");
    // A checkpoint after every pass: the kill likely lands in a checkpoint write.
    let mut running = start_checkpointed_render(&out, &ckpt, "0s", "sigkill");
    // Let tens of passes and checkpoint writes happen, so the kill can land in one and the
    // checkpoint holds many samples (see the SIGINT test).
    std::thread::sleep(Duration::from_millis(1000));
    running.signal("KILL");
    let run = running.wait_timeout(PATIENCE);
    assert_eq!(
        run.status.signal(),
        Some(9),
        "the render should have died of SIGKILL (it ended {}); stderr:\n{}",
        run.status,
        run.stderr
    );

    let resumed = render(&["--resume", s(&ckpt), "-o", s(&out), "--threads", "2"]);
    assert_ok(&resumed, "resuming the checkpoint left by SIGKILL");
    assert!(
        !ckpt.exists(),
        "the checkpoint {} is still there after the resumed render reached its target",
        ckpt.display()
    );
    let done = read_part(&out);
    assert_same_pixels(
        &done,
        uninterrupted_reference(),
        "SIGKILL + resume vs uninterrupted",
    );
}
