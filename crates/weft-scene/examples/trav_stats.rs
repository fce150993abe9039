//! Nodes visited and triangles tested per BVH query in a render of a scene file:
//! `cargo run --release -p weft-scene --features trav-stats --example trav_stats --
//! SCENE.xml [-D name=value ...]` (one thread, the file's resolution and samples unless
//! defined otherwise). For comparing trees: the counters exist only with the feature.

use std::path::Path;

use weft_render::{render, trav_stats};
use weft_scene::{LoadOptions, load_file, parse_define};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: trav_stats SCENE.xml [-D name=value ...]")?;
    let mut defines = Vec::new();
    while let Some(a) = args.next() {
        let d = if a == "-D" {
            args.next().ok_or("-D needs name=value")?
        } else {
            return Err(format!("unexpected argument {a}").into());
        };
        defines.push(parse_define(&d)?);
    }
    let loaded = load_file(Path::new(&path), &LoadOptions { defines })?;
    let mut settings = loaded.settings.clone();
    settings.threads = Some(1);
    let before = trav_stats();
    render(&loaded.scene, &settings, &|_, _| {})?;
    let s = trav_stats();
    let per = |n: u64, q: u64| n as f64 / q.max(1) as f64;
    let (closest, any) = (s.closest - before.closest, s.any - before.any);
    let (cn, an) = (
        s.closest_nodes - before.closest_nodes,
        s.any_nodes - before.any_nodes,
    );
    let (ct, at) = (
        s.closest_tris - before.closest_tris,
        s.any_tris - before.any_tris,
    );
    println!(
        "{} triangles, SAH cost {:.3}",
        loaded.scene.triangle_count(),
        loaded.scene.bvh.sah_cost()
    );
    println!(
        "closest: {closest} queries, {cn} nodes ({:.3}/query), {ct} triangles ({:.3}/query)",
        per(cn, closest),
        per(ct, closest)
    );
    println!(
        "any:     {any} queries, {an} nodes ({:.3}/query), {at} triangles ({:.3}/query)",
        per(an, any),
        per(at, any)
    );
    Ok(())
}
