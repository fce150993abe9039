//! `<ref>`s cost time linear in the size of the file: a bsdf referenced many times is
//! built once, however deep the chain of references below it.

use std::path::Path;
use std::time::{Duration, Instant};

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
fn many_references_to_a_deep_chain_load_in_linear_time() {
    // 250 links and 20,000 references to the last: 20,250 bsdfs. Rebuilding the chain for
    // each reference (the old behaviour) is 5 million builds, seconds; once each is
    // milliseconds. The bound leaves a wide margin for a loaded machine.
    let text = scene(250, 20_000);
    let start = Instant::now();
    let loaded = load_str(&text, "chain.xml", Path::new("."), &LoadOptions::default());
    let took = start.elapsed();
    if let Err(e) = loaded {
        panic!("{e}");
    }
    assert!(
        took < Duration::from_millis(1500),
        "loading 20,250 bsdfs took {took:?}"
    );
}
