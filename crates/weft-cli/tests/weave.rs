//! `weft weave matrix|show`: the matrix of a fabric file's weave, of its back face, and of
//! a WIF draft.

mod common;

use common::{scratch, weft};

fn twill_fabric() -> String {
    let path = scratch("twill.toml");
    std::fs::write(
        &path,
        "preset = \"linen-plain\"\n[weave]\npattern = \"twill\"\nover = 2\nunder = 1\nwarp_density = 10.0\nweft_density = 10.0\n",
    )
    .unwrap();
    path.display().to_string()
}

#[test]
fn matrix_of_a_fabric_and_its_back() {
    let path = twill_fabric();
    let run = weft(&["weave", "matrix", "--fabric", &path], "");
    assert!(run.status.success(), "{}", run.stderr);
    assert_eq!(run.stdout, "N_1 = 3\nN_2 = 3\n101\n110\n011\n");
    // Check 18's last part: the back face prints 1 - W.
    let run = weft(
        &["weave", "matrix", "--fabric", &path, "--face", "back"],
        "",
    );
    assert!(run.status.success(), "{}", run.stderr);
    assert_eq!(run.stdout, "N_1 = 3\nN_2 = 3\n010\n001\n100\n");
}

#[test]
fn show_prints_the_layout() {
    let path = twill_fabric();
    let run = weft(&["weave", "show", "--fabric", &path], "");
    assert!(run.status.success(), "{}", run.stderr);
    // The widths of weave spec 3.1's example and the stretch lengths of 3.3's.
    assert!(run.stdout.contains("widths = 0.3874649"), "{}", run.stdout);
    assert!(run.stdout.contains("warp stretches: 3"), "{}", run.stdout);
    assert!(run.stdout.contains("length 2.555070"), "{}", run.stdout);
    assert!(run.stdout.contains("weft stretches: 6"), "{}", run.stdout);
}

#[test]
fn matrix_of_a_wif_draft_with_its_warnings() {
    let path = scratch("plain.wif");
    std::fs::write(
        &path,
        "[WIF]\nVersion=1.2\n[WEAVING]\nShafts=2\nTreadles=2\n[WARP]\nThreads=2\n[WEFT]\nThreads=2\n[THREADING]\n1=1\n2=2\n[TIEUP]\n1=1\n2=2\n[TREADLING]\n1=1\n2=2\n",
    )
    .unwrap();
    let path = path.display().to_string();
    let run = weft(&["weave", "matrix", "--wif", &path], "");
    assert!(run.status.success(), "{}", run.stderr);
    assert_eq!(run.stdout, "N_1 = 2\nN_2 = 2\n10\n01\n");
    assert!(
        run.stderr.contains(":2: warning: WIF version '1.2'"),
        "{}",
        run.stderr
    );
    assert!(run.stderr.contains("Rising Shed"), "{}", run.stderr);
    // A broken draft: the error names the file and line.
    std::fs::write(&path, "[WIF]\n[WEAVING]\nShafts=x\n").unwrap();
    let run = weft(&["weave", "matrix", "--wif", &path], "");
    assert!(!run.status.success());
    assert!(
        run.stderr
            .contains(&format!("{path}:3: [WEAVING] Shafts must be an integer")),
        "{}",
        run.stderr
    );
}

#[test]
fn a_fabric_without_a_weave_is_an_error() {
    let run = weft(&["weave", "matrix", "--fabric", "linen-plain"], "");
    assert!(!run.status.success());
    assert!(
        run.stderr.contains("presets have no weave"),
        "{}",
        run.stderr
    );
}
