//! Bad outputs never cost a user their files (issue 16, findings 1-4): devices are
//! written through, not replaced; an output that is an input is refused before any work;
//! an interrupt before the first pass ends leaves earlier images alone; a merge missing
//! an edge tile is refused like one missing a middle tile.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{assert_ok, assert_refused, dir, s, spawn_weft, weft};

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.xml");

#[cfg(unix)]
fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}

#[cfg(unix)]
#[test]
fn dev_null_as_the_image_or_the_checkpoint_stays_a_device() {
    let d = dir("devnull");
    let small = ["render", CORNELL, "--resolution", "8x6", "--spp", "1"];
    let run = weft(&[&small[..], &["--no-exr", "-o", "/dev/null"]].concat(), "");
    assert_ok(&run, "render -o /dev/null");
    assert!(
        is_char_device(Path::new("/dev/null")),
        "-o /dev/null replaced the device"
    );
    // A completed render removes its checkpoint: never a device.
    let out = d.join("a.png");
    let args = ["--checkpoint", "/dev/null", "-o", s(&out)];
    let run = weft(&[&small[..], &args].concat(), "");
    assert_ok(&run, "render --checkpoint /dev/null");
    assert!(
        is_char_device(Path::new("/dev/null")),
        "--checkpoint /dev/null removed the device"
    );
    let run = weft(&[&small[..], &["--keep-checkpoint"], &args].concat(), "");
    assert_ok(&run, "render --checkpoint /dev/null --keep-checkpoint");
    assert!(
        is_char_device(Path::new("/dev/null")),
        "a kept checkpoint replaced /dev/null"
    );
}

/// A device or a FIFO as `-o` takes the PNG, and nothing is written beside it: no EXR and
/// no checkpoint in its folder (`-o /dev/null` wrote a regular `/dev/null.exr`).
#[cfg(unix)]
#[test]
fn a_device_output_gets_nothing_beside_it() {
    let d = dir("fifo-out");
    let fifo = d.join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success(), "mkfifo failed");
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let small = ["render", CORNELL, "--resolution", "8x6", "--spp", "1"];
    let run = weft(&[&small[..], &["-o", s(&fifo)]].concat(), "");
    assert_ok(&run, "render -o FIFO");
    let bytes = reader.join().unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG"),
        "the FIFO did not get the PNG"
    );
    let beside: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "pipe")
        .collect();
    assert!(
        beside.is_empty(),
        "files written beside the FIFO: {beside:?}"
    );

    let run = weft(&[&small[..], &["-o", "/dev/null"]].concat(), "");
    assert_ok(&run, "render -o /dev/null");
    for name in ["/dev/null.exr", "/dev/null.ckpt", "/dev/null.png"] {
        assert!(!Path::new(name).exists(), "{name} was written");
    }
}

/// A part of the Cornell box: tile `i` of `n` at 16x12, 1 spp.
fn tile(d: &Path, i: u32, n: u32) -> PathBuf {
    let out = d.join(format!("t{i}.exr"));
    let spec = format!("{i}/{n}");
    let run = weft(
        &[
            "render",
            CORNELL,
            "--resolution",
            "16x12",
            "--spp",
            "1",
            "--tile",
            &spec,
            "-o",
            s(&out),
        ],
        "",
    );
    assert_ok(&run, "rendering a tile");
    out
}

#[test]
fn an_output_that_is_an_input_is_refused_naming_both() {
    let d = dir("clash");
    let scene = d.join("s.xml");
    std::fs::copy(CORNELL, &scene).unwrap();
    let text = std::fs::read(&scene).unwrap();
    let small = ["render", s(&scene), "--resolution", "8x6", "--spp", "1"];
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    let dotted = format!("{}/./s.xml", d.display());
    let cases: [(&[&str], &[&str]); 4] = [
        // Refused for its extension now (finding 18); it overwrote the scene before.
        (&["-o", s(&scene)], &["s.xml"]),
        (&["-o", &dotted], &["s.xml"]),
        (
            &["-o", s(&a), "--checkpoint", s(&scene)],
            &["the checkpoint", "the scene"],
        ),
        (
            &["-o", s(&b), "--checkpoint", s(&b)],
            &["the checkpoint", "the PNG"],
        ),
    ];
    for (extra, words) in cases {
        let run = weft(&[&small[..], extra].concat(), "");
        assert_refused(&run, &format!("render {extra:?}"), words);
        assert_eq!(
            std::fs::read(&scene).unwrap(),
            text,
            "render {extra:?} changed the scene"
        );
        assert!(!d.join("b.png").exists() && !d.join("a.png").exists());
    }
    // A scene named like the PNG, under another spelling.
    let png_scene = d.join("v.png");
    std::fs::copy(CORNELL, &png_scene).unwrap();
    let dotted_png = format!("{}/./v.png", d.display());
    let run = weft(
        &[
            "render",
            s(&png_scene),
            "--resolution",
            "8x6",
            "--spp",
            "1",
            "-o",
            &dotted_png,
        ],
        "",
    );
    assert_refused(
        &run,
        "a scene v.png with -o ./v.png",
        &["the PNG", "the scene"],
    );
    assert_eq!(std::fs::read(&png_scene).unwrap(), text);

    // A scene named like the EXR of the output.
    let exr_scene = d.join("a.exr");
    std::fs::copy(CORNELL, &exr_scene).unwrap();
    let run = weft(
        &[
            "render",
            s(&exr_scene),
            "--resolution",
            "8x6",
            "--spp",
            "1",
            "-o",
            s(&d.join("a.png")),
        ],
        "",
    );
    assert_refused(
        &run,
        "a scene a.exr with -o a.png",
        &["the EXR", "the scene"],
    );
    assert_eq!(std::fs::read(&exr_scene).unwrap(), text);

    // merge: onto a part, the PNG onto a part, the PNG onto its own EXR.
    let (t0, t1) = (tile(&d, 0, 2), tile(&d, 1, 2));
    let t0_bytes = std::fs::read(&t0).unwrap();
    let merged = d.join("m.exr");
    let merges: [(&[&str], &[&str]); 3] = [
        (&["-o", s(&t0)], &["the merged image", "a part"]),
        // Refused for the extension now (finding 18); both overwrote a file before.
        (&["-o", s(&merged), "--png", s(&t0)], &["t0.exr"]),
        (&["-o", s(&merged), "--png", s(&merged)], &["m.exr"]),
    ];
    for (extra, words) in merges {
        let run = weft(&[&["merge", s(&t0), s(&t1)][..], extra].concat(), "");
        assert_refused(&run, &format!("merge {extra:?}"), words);
        assert_eq!(
            std::fs::read(&t0).unwrap(),
            t0_bytes,
            "merge {extra:?} changed a part"
        );
        assert!(
            !merged.exists(),
            "merge {extra:?} wrote {}",
            merged.display()
        );
    }
}

#[test]
fn an_existing_file_that_is_not_a_checkpoint_is_not_called_one() {
    let d = dir("not-a-checkpoint");
    let notes = d.join("notes.txt");
    std::fs::write(&notes, "notes").unwrap();
    let out = d.join("a.png");
    let run = weft(
        &[
            "render",
            CORNELL,
            "--resolution",
            "8x6",
            "--spp",
            "1",
            "--checkpoint",
            s(&notes),
            "-o",
            s(&out),
        ],
        "",
    );
    assert_ok(&run, "render --checkpoint notes.txt");
    assert!(
        !run.stderr
            .contains("is the checkpoint of an earlier render"),
        "notes.txt was called a checkpoint:\n{}",
        run.stderr
    );
}

#[test]
fn an_interrupt_in_the_first_pass_keeps_the_earlier_images() {
    let d = dir("first-pass");
    let out = d.join("out.png");
    let exr = d.join("out.exr");
    std::fs::write(&out, "the earlier png").unwrap();
    std::fs::write(&exr, "the earlier exr").unwrap();
    // One pass of a megapixel on one thread takes seconds: two interrupts land in it.
    let mut running = spawn_weft(
        &[
            "render",
            CORNELL,
            "--resolution",
            "1024x1024",
            "--spp",
            "4",
            "--threads",
            "1",
            "-o",
            s(&out),
        ],
        "first-pass",
    );
    let start = Instant::now();
    while !running.stderr_so_far().contains("target 4 spp") {
        assert!(running.try_status().is_none(), "the render ended early");
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the render did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    running.signal("INT");
    std::thread::sleep(Duration::from_millis(50));
    running.signal("INT");
    let run = running.wait_timeout(Duration::from_secs(120));
    assert_ok(&run, "the interrupted render");
    for (path, earlier) in [(&out, "the earlier png"), (&exr, "the earlier exr")] {
        assert!(
            std::fs::read(path).unwrap() == earlier.as_bytes(),
            "{} was replaced; stderr:\n{}",
            path.display(),
            run.stderr
        );
    }
    assert!(
        run.stderr.contains("no image was written"),
        "{}",
        run.stderr
    );
    assert!(d.join("out.ckpt").exists(), "no checkpoint to resume from");
}

#[test]
fn a_merge_missing_an_edge_tile_is_refused() {
    let d = dir("edge-tile");
    let t: Vec<PathBuf> = (0..3).map(|i| tile(&d, i, 3)).collect();
    let out = d.join("m.exr");
    for parts in [[&t[0], &t[1]], [&t[1], &t[2]]] {
        let run = weft(&["merge", s(parts[0]), s(parts[1]), "-o", s(&out)], "");
        assert_refused(&run, "merging without an edge tile", &["not covered"]);
        assert!(!out.exists());
    }
    let run = weft(
        &["merge", s(&t[0]), s(&t[1]), "--allow-gaps", "-o", s(&out)],
        "",
    );
    assert_ok(&run, "--allow-gaps");
}

#[test]
fn an_output_name_weft_cannot_write_is_refused_naming_the_formats() {
    let d = dir("extensions");
    for name in ["out.jpg", "out.tga", "out"] {
        let out = d.join(name);
        let run = weft(
            &[
                "render",
                CORNELL,
                "--resolution",
                "8x6",
                "--spp",
                "1",
                "-o",
                s(&out),
            ],
            "",
        );
        assert_refused(&run, &format!("-o {name}"), &[name, ".png", ".exr"]);
        assert!(!out.exists(), "-o {name} was written");
    }
    let (t0, t1) = (tile(&d, 0, 2), tile(&d, 1, 2));
    let (m, jpg) = (d.join("m.exr"), d.join("m.jpg"));
    let run = weft(
        &["merge", s(&t0), s(&t1), "-o", s(&m), "--png", s(&jpg)],
        "",
    );
    assert_refused(&run, "merge --png m.jpg", &["m.jpg", ".png"]);
    assert!(
        !jpg.exists() && !m.exists(),
        "merge --png m.jpg wrote a file"
    );
}

#[test]
fn a_checkpoint_path_that_cannot_be_written_is_refused_before_the_render() {
    let d = dir("bad-checkpoint");
    let out = d.join("a.png");
    let cases = [
        (d.join("no/such/dir/a.ckpt"), "does not exist"),
        (d.clone(), "is a directory"),
    ];
    for (ckpt, words) in cases {
        let run = weft(
            &[
                "render",
                CORNELL,
                "--resolution",
                "8x6",
                "--spp",
                "1000000",
                "--time",
                "50ms",
                "--checkpoint",
                s(&ckpt),
                "-o",
                s(&out),
            ],
            "",
        );
        assert_refused(&run, &format!("--checkpoint {}", ckpt.display()), &[words]);
        assert!(
            !out.exists(),
            "the render ran before the checkpoint path was checked"
        );
    }
}

#[cfg(unix)]
#[test]
fn a_directory_or_a_device_given_as_an_input_is_called_what_it_is() {
    let d = dir("input-kinds");
    let out = d.join("m.exr");
    for (input, what) in [
        (s(&d), "is a directory"),
        ("/dev/null", "is a character device"),
    ] {
        let run = weft(&["merge", input, "-o", s(&out)], "");
        assert_refused(&run, &format!("merge {input}"), &[input, what]);
        let run = weft(
            &["render", "--resume", input, "-o", s(&d.join("a.png"))],
            "",
        );
        assert_refused(&run, &format!("--resume {input}"), &[input, what]);
    }
}

/// Resuming a finished render (kept with `--keep-checkpoint`) takes no sample: the
/// checkpoint is still the only record of the render and stays.
#[test]
fn a_resume_that_adds_no_samples_keeps_the_checkpoint() {
    let d = dir("resume-nothing");
    let (out, ckpt) = (d.join("a.png"), d.join("a.ckpt"));
    let small = ["render", CORNELL, "--resolution", "8x6", "--spp", "2"];
    let args = ["--keep-checkpoint", "--checkpoint", s(&ckpt), "-o", s(&out)];
    let run = weft(&[&small[..], &args].concat(), "");
    assert_ok(&run, "render --keep-checkpoint");
    assert!(ckpt.is_file());
    let run = weft(&["render", "--resume", s(&ckpt)], "");
    assert_ok(&run, "render --resume of a finished render");
    assert!(
        ckpt.is_file(),
        "a resume that added no samples deleted the checkpoint; stderr:\n{}",
        run.stderr
    );
    assert!(run.stderr.contains("added no samples"), "{}", run.stderr);
    // One that adds samples completes the render and removes it, as a fresh render does.
    let run = weft(&["render", "--resume", s(&ckpt), "--spp", "3"], "");
    assert_ok(&run, "render --resume --spp 3");
    assert!(!ckpt.exists(), "{}", run.stderr);
}

/// The PNG and the EXR are written as one: when the EXR cannot be written (here it is a
/// link to /dev/full, a disk that is always full), the earlier PNG stays, so the pair
/// still belongs together.
#[cfg(unix)]
#[test]
fn a_failed_exr_leaves_the_earlier_png_beside_it() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let d = dir("full-disk");
    let (png, exr) = (d.join("a.png"), d.join("a.exr"));
    let small = ["render", CORNELL, "--resolution", "8x6", "-o", s(&png)];
    let run = weft(&[&small[..], &["--spp", "1"]].concat(), "");
    assert_ok(&run, "the first render");
    let before = std::fs::read(&png).unwrap();
    std::fs::remove_file(&exr).unwrap();
    std::os::unix::fs::symlink("/dev/full", &exr).unwrap();
    let run = weft(&[&small[..], &["--spp", "4"]].concat(), "");
    assert_refused(&run, "the EXR on a full disk", &["a.exr", "No space left"]);
    assert_eq!(
        std::fs::read(&png).unwrap(),
        before,
        "a new PNG was left beside an EXR that was not written"
    );
}

/// Each interrupt weft receives counts: the first asks to finish the pass, the second to
/// stop at once, the third exits at once with 130, writing nothing. The render is held in
/// its scene load (the scene is a FIFO that gets no bytes), and each signal is sent once
/// the message of the one before is out, so the test does not depend on timing. (Signals
/// sent faster than the process is scheduled can merge in the kernel, which keeps one
/// pending SIGINT, not a count: then fewer arrive, and weft does the milder thing.)
#[cfg(unix)]
#[test]
fn three_interrupts_received_exit_at_once_without_writing() {
    use std::os::unix::fs::OpenOptionsExt;
    let d = dir("three-interrupts");
    let scene = d.join("scene.xml");
    let made = std::process::Command::new("mkfifo")
        .arg(&scene)
        .status()
        .unwrap();
    assert!(made.success(), "mkfifo failed");
    let out = d.join("out.png");
    let mut running = spawn_weft(
        &["render", s(&scene), "--spp", "1", "-o", s(&out)],
        "three-interrupts",
    );
    let start = Instant::now();
    let deadline = |what: &str| {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "waited two minutes for {what}"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    // A non-blocking open for writing succeeds once weft has the FIFO open for reading:
    // its handler is installed by then (before the scene loads).
    const O_NONBLOCK: i32 = 0o4000; // Linux
    let _writer = loop {
        let opened = std::fs::OpenOptions::new()
            .write(true)
            .custom_flags(O_NONBLOCK)
            .open(&scene);
        if let Ok(f) = opened {
            break f;
        }
        assert!(running.try_status().is_none(), "weft ended before reading");
        deadline("weft to open its scene");
    };
    for message in [
        "weft: interrupted: finishing the pass in flight",
        "weft: interrupted again: stopping now",
    ] {
        running.signal("INT");
        while !running.stderr_so_far().contains(message) {
            assert!(running.try_status().is_none(), "weft ended early");
            deadline(message);
        }
    }
    running.signal("INT");
    let run = running.wait_timeout(Duration::from_secs(120));
    assert_eq!(run.status.code(), Some(130), "stderr:\n{}", run.stderr);
    assert!(
        run.stderr
            .contains("weft: interrupted three times: exiting without writing"),
        "{}",
        run.stderr
    );
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["scene.xml"], "weft wrote files");
}

/// A killed render leaves the temporary of the checkpoint it was writing; the next render
/// of the same output finishes without writing a checkpoint, and must remove it all the
/// same (pid 99999999 is above Linux's largest, so no process of it runs).
#[test]
fn a_finished_render_removes_the_checkpoint_temporary_a_killed_one_left() {
    let d = dir("stale-checkpoint-temporary");
    let stale = d.join(".k.ckpt.99999999.a1B2c3.tmp");
    std::fs::write(&stale, "half a checkpoint").unwrap();
    let out = d.join("k.png");
    let run = weft(
        &[
            "render",
            CORNELL,
            "--resolution",
            "8x6",
            "--spp",
            "1",
            "-o",
            s(&out),
        ],
        "",
    );
    assert_ok(&run, "the render");
    assert!(
        !stale.exists(),
        "the killed render's temporary is still there"
    );
    assert!(!d.join("k.ckpt").exists());
}
