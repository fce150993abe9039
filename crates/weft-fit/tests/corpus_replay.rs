//! Replays the committed fuzz corpus (`fuzz/corpus/csv`) through the checks of the fuzz
//! target (`fuzz/fuzz_targets/csv.rs`): each input gives a valid data set whose CSV reads
//! back, or an error with a short message, never a panic. The fuzzer itself needs
//! nightly; this runs in the normal test suite.

use std::path::{Path, PathBuf};
use weft_fit::{Dataset, Quantity};

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/csv");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no corpus in {}", dir.display());
    files
}

#[test]
fn csv_corpus_reads_or_fails_cleanly() {
    let mut accepted = 0;
    for f in corpus() {
        let bytes = std::fs::read(&f).unwrap();
        for quantity in [Quantity::Conventional, Quantity::Projected] {
            // The same bytes through the file path and through a stream: the same answer.
            let from_file = Dataset::load(&f, quantity);
            let from_stream = Dataset::read(bytes.as_slice(), &f, quantity);
            assert_eq!(
                from_file.as_ref().map_err(ToString::to_string),
                from_stream.as_ref().map_err(ToString::to_string),
                "{}",
                f.display()
            );
            match from_stream {
                Ok(set) => {
                    set.validate()
                        .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                    let back = Dataset::parse(&set.to_csv("replay"), &f, quantity)
                        .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                    assert_eq!(back.points.len(), set.points.len(), "{}", f.display());
                    accepted += 1;
                }
                Err(e) => {
                    let m = e.to_string();
                    assert!(
                        m.len() < 2000,
                        "{}: {} bytes of message",
                        f.display(),
                        m.len()
                    );
                    assert!(
                        m.starts_with(&f.display().to_string()),
                        "{}: {m}",
                        f.display()
                    );
                }
            }
        }
    }
    // The hand-written valid seeds (valid, weights in both quantities; the grazing row
    // in the projected one; BOM and CRLF) are accepted.
    assert!(accepted >= 6, "only {accepted} corpus inputs accepted");
}
