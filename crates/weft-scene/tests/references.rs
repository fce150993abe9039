//! A bsdf referenced many times, at the end of a deep chain of references, loads: it is
//! built once and shared. How long that takes is measured, not asserted (timed unit tests
//! are flaky on a loaded machine): `cargo test --release -p weft-scene --test references --
//! --nocapture` prints it (0.15 s here, 15.8 s before bsdfs were built once).

use std::path::Path;
use std::time::Instant;

use weft_scene::{LoadOptions, load_str};

/// A chain of `depth` bsdfs (each a `twosided` wrapper of the one before) and `wrappers`
/// top-level `twosided` bsdfs that each refer to the end of the chain.
fn scene(depth: usize, wrappers: usize) -> String {
    let mut s = String::from("<scene version=\"3.0.0\">\n<bsdf type=\"diffuse\" id=\"b0\"/>\n");
    for i in 1..depth {
        s += &format!(
            "<bsdf type=\"twosided\" id=\"b{i}\"><ref id=\"b{}\"/></bsdf>\n",
            i - 1
        );
    }
    for i in 0..wrappers {
        s += &format!(
            "<bsdf type=\"twosided\" id=\"w{i}\"><ref id=\"b{}\"/></bsdf>\n",
            depth - 1
        );
    }
    s + "<shape type=\"sphere\"><ref id=\"w0\"/></shape>\n</scene>\n"
}

#[test]
fn many_references_to_a_deep_chain_load() {
    // 250 links and 20,000 references to the last: 20,250 bsdfs. Rebuilding the chain for
    // each reference (the old behaviour) is 5 million builds; once each is 20,250.
    let text = scene(250, 20_000);
    let start = Instant::now();
    let loaded = load_str(&text, "chain.xml", Path::new("."), &LoadOptions::default());
    let took = start.elapsed();
    if let Err(e) = loaded {
        panic!("{e}");
    }
    println!("loading 20,250 bsdfs took {took:?}");
}
