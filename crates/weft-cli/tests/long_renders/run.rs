//! Running weft in the tests, and checking how it ended.

use super::*;

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().expect("scratch paths are UTF-8")
}

/// Runs `weft args...` to its end, failing the test (and killing the process) if that takes
/// longer than `timeout`: a render that ignores its budget or target must not hang CI.
pub(crate) fn weft_within(args: &[&str], timeout: Duration) -> Run {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let name = format!("run{}", RUNS.fetch_add(1, Ordering::Relaxed));
    spawn_weft(args, &name).wait_timeout(timeout)
}

/// `weft render args...`.
pub(crate) fn render(args: &[&str]) -> Run {
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    weft_within(&all, PATIENCE)
}

/// `weft merge args...`.
pub(crate) fn merge(args: &[&str]) -> Run {
    let mut all = vec!["merge"];
    all.extend_from_slice(args);
    weft_within(&all, PATIENCE)
}

#[track_caller]
pub(crate) fn assert_ok(run: &Run, what: &str) {
    assert!(
        run.status.success(),
        "{what}: expected success, got {}; stderr:\n{}",
        run.status,
        run.stderr
    );
}

/// Panics unless `run` exited 1 with an `error:` message containing `keyword` and naming one
/// of `names`.
#[track_caller]
pub(crate) fn assert_refused(run: &Run, what: &str, keyword: &str, names: &[&Path]) {
    assert_eq!(
        run.status.code(),
        Some(1),
        "{what}: expected exit 1; stderr:\n{}",
        run.stderr
    );
    assert!(
        run.stderr.contains("error:"),
        "{what}: no 'error:' on stderr:\n{}",
        run.stderr
    );
    assert!(
        run.stderr.contains(keyword),
        "{what}: the message should contain '{keyword}'; stderr:\n{}",
        run.stderr
    );
    if !names.is_empty() {
        assert!(
            names.iter().any(|n| run.stderr.contains(s(n))),
            "{what}: the message should name {names:?}; stderr:\n{}",
            run.stderr
        );
    }
}

#[track_caller]
pub(crate) fn assert_absent(paths: &[&Path], what: &str) {
    for p in paths {
        assert!(!p.exists(), "{what}: {} was written", p.display());
    }
}

/// Removes leftovers of an earlier run with the same names.
pub(crate) fn clean(paths: &[&Path]) {
    for p in paths {
        let _ = std::fs::remove_file(p);
    }
}

/// A fresh scratch directory.
pub(crate) fn scratch_dir(name: &str) -> PathBuf {
    let dir = scratch(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of the Cornell box in `dir` with the light's radiance changed from `17, 12, 4` to
/// `radiance`; with `radiance` = `17, 12, 4` an identical copy.
pub(crate) fn cornell_copy(dir: &Path, radiance: &str) -> PathBuf {
    let xml = std::fs::read_to_string(CORNELL).unwrap();
    let original = r#"value="17, 12, 4""#;
    assert!(xml.contains(original), "the Cornell box's light changed");
    let path = dir.join("cornell-box.xml");
    std::fs::write(
        &path,
        xml.replace(original, &format!(r#"value="{radiance}""#)),
    )
    .unwrap();
    path
}
