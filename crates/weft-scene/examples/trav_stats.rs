//! Nodes visited and triangles tested per BVH query in a render of a scene file:
//! `cargo run --release -p weft-scene --features trav-stats --example trav_stats --
//! SCENE.xml [-D name=value ...]` (one thread, the file's resolution and samples unless
//! defined otherwise, the tiles `weft render` uses, so the same queries as its render).
//! For comparing trees: the counters exist only with the feature.

use std::path::Path;

use weft_render::{Reconstruction, SPLAT_TILE_SIZE, render, trav_stats};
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
    // As `weft render` does: a splatting film's tiles recompute the samples of a margin
    // around them, so small tiles would make more queries than the command's render.
    if settings.filter.reconstruction() == Reconstruction::Splat {
        settings.tile_size = settings.tile_size.max(SPLAT_TILE_SIZE);
    }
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
    let sizes = loaded.scene.bvh.leaf_sizes();
    println!(
        "{} triangles, SAH cost {:.3}, {} nodes, leaves of 1/2/3 triangles: {}/{}/{}",
        loaded.scene.triangle_count(),
        loaded.scene.bvh.sah_cost(),
        sizes[0],
        sizes[1],
        sizes[2],
        sizes[3]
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
    // Outcomes of the triangle tests: missed (the line misses), behind (at or behind the
    // origin within the error bound, or edge-on), beyond (at or past the range end), hit.
    for (name, now, was, q) in [
        (
            "closest",
            s.closest_outcomes,
            before.closest_outcomes,
            closest,
        ),
        ("any", s.any_outcomes, before.any_outcomes, any),
    ] {
        let o: [u64; 4] = std::array::from_fn(|k| now[k] - was[k]);
        println!(
            "{name} triangle tests: missed {} ({:.3}/query), behind {} ({:.3}), beyond {} ({:.3}), hit {} ({:.3})",
            o[0],
            per(o[0], q),
            o[1],
            per(o[1], q),
            o[2],
            per(o[2], q),
            o[3],
            per(o[3], q)
        );
    }
    Ok(())
}
