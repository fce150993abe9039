//! Checkpoints that are corrupted, of other flags or of an edited scene are refused.

use super::*;

/// Renders a small image with a time budget far below its spp target, leaving a checkpoint.
fn checkpoint_of(scene: &str, out: &Path) -> PathBuf {
    let ckpt = out.with_extension("ckpt");
    clean(&[out, &ckpt]);
    let run = render(&[
        scene,
        "--resolution",
        "16x12",
        "--spp",
        "1000000",
        "--time",
        "200ms",
        "--threads",
        "2",
        "-o",
        s(out),
    ]);
    assert_ok(&run, "the render leaving a checkpoint");
    assert!(
        ckpt.exists(),
        "no checkpoint {} after the time budget ended; stderr:\n{}",
        ckpt.display(),
        run.stderr
    );
    ckpt
}

#[test]
fn corrupted_checkpoints_and_recorded_flags_are_refused() {
    let dir = scratch_dir("refusals");
    let ckpt = checkpoint_of(CORNELL, &dir.join("good.exr"));
    let bytes = std::fs::read(&ckpt).unwrap();
    let len = bytes.len();
    assert!(len > 64, "a checkpoint of {len} bytes is implausibly small");

    // Each bad copy is resumed into its own output, which must not appear.
    let refuse = |name: &str, contents: &[u8], keyword: &str| {
        let bad = dir.join(format!("{name}.ckpt"));
        std::fs::write(&bad, contents).unwrap();
        let out = dir.join(format!("{name}-out.exr"));
        let run = render(&["--resume", s(&bad), "-o", s(&out)]);
        assert_refused(&run, &format!("resuming {name}"), keyword, &[&bad]);
        assert_absent(&[&out, &out.with_extension("png")], name);
    };

    // Truncated: header-sized, a third, half, all but one byte.
    for cut in [24, len / 3, len / 2, len - 1] {
        refuse(&format!("truncated-{cut}"), &bytes[..cut], "truncated");
    }
    // Wrong magic.
    let mut magic = bytes.clone();
    for b in &mut magic[..4] {
        *b ^= 0x5a;
    }
    refuse("magic", &magic, "not a weft checkpoint");
    // One byte flipped in the middle (pixel data): only the checksum can tell.
    let mut flipped = bytes.clone();
    flipped[len / 2] ^= 0x01;
    refuse("flipped", &flipped, "checksum");

    // A flag that changes pixels is recorded in the checkpoint and refused with --resume
    // (any failure will do: no exit code is promised for this one).
    let out = dir.join("seed-out.exr");
    let run = render(&["--resume", s(&ckpt), "--seed", "7", "-o", s(&out)]);
    assert!(
        !run.status.success()
            && run.stderr.contains("--seed")
            && run.stderr.contains("recorded in the checkpoint"),
        "--seed with --resume should fail naming --seed as recorded in the checkpoint; \
         it ended {} with stderr:\n{}",
        run.status,
        run.stderr
    );
    assert_absent(&[&out], "--seed with --resume");

    // The intact checkpoint still resumes: the refusals above were about the corruption.
    let out = dir.join("good-resumed.exr");
    let run = render(&["--resume", s(&ckpt), "--time", "100ms", "-o", s(&out)]);
    assert_ok(&run, "resuming the intact checkpoint");
    assert!(
        out.exists(),
        "the intact checkpoint's resume wrote no image"
    );
}

#[test]
fn a_checkpoint_of_a_scene_since_edited_is_refused() {
    let dir = scratch_dir("scene-changed");
    let scene = cornell_copy(&dir, "17, 12, 4");
    let ckpt = checkpoint_of(s(&scene), &dir.join("render.exr"));

    // One number of the scene file changes: the light's blue radiance.
    cornell_copy(&dir, "17, 12, 5");
    let out = dir.join("edited-out.exr");
    let run = render(&["--resume", s(&ckpt), "-o", s(&out)]);
    assert_refused(
        &run,
        "resuming after editing the scene",
        "scene has changed",
        &[&ckpt],
    );
    assert_absent(&[&out, &out.with_extension("png")], "edited scene");

    // Restored, the same checkpoint resumes.
    cornell_copy(&dir, "17, 12, 4");
    let out = dir.join("restored-out.exr");
    let run = render(&["--resume", s(&ckpt), "--time", "100ms", "-o", s(&out)]);
    assert_ok(&run, "resuming after restoring the scene");
    assert!(out.exists(), "the restored scene's resume wrote no image");
}

// ---------------------------------------------------------------------------------------------
