//! Phases of the BVH build for the benchmark's wavy sheet, and obvhs's presets compared
//! by build time and SAH cost: `bvh_build [GRID] [weft|medium|fast|very_fast|fastest...]`
//! (`weft`: `Bvh::build` itself, with the CPU time of each thread).

use std::time::Instant;

use glam::{Vec3, Vec3A};
use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::ploc::PlocBuilder;
use obvhs::{
    Boundable, BvhBuildParams, aabb::Aabb, bvh2::reinsertion::ReinsertionOptimizer,
    triangle::Triangle,
};

fn sheet(n: usize) -> Vec<[Vec3; 3]> {
    let m = weft_render::bench_scenes::wavy_sheet_mesh(n as u32);
    m.triangle_corners()
}

/// CPU seconds (user + system) of each thread of this process so far, from
/// `/proc/self/task/*/stat` (clock ticks of 10 ms).
fn thread_cpu_seconds() -> Vec<(u32, f64)> {
    let mut out = Vec::new();
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return out;
    };
    for e in dir.flatten() {
        let tid: u32 = e.file_name().to_string_lossy().parse().unwrap_or(0);
        if let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) {
            let rest = &stat[stat.rfind(')').map_or(0, |k| k + 2)..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            let ticks: f64 =
                f[11].parse::<f64>().unwrap_or(0.0) + f[12].parse::<f64>().unwrap_or(0.0);
            out.push((tid, ticks / 100.0));
        }
    }
    out.sort_unstable_by_key(|t| t.0);
    out
}

/// SAH cost of a CWBVH: node visits (1 each) weighted by the node's box area, triangle
/// tests (1 each) weighted by their leaf's box area, over the root area.
fn sah(c: &obvhs::cwbvh::CwBvh) -> f64 {
    let mut cost = 0.0f64;
    let mut root = 0.0f64;
    for (k, n) in c.nodes.iter().enumerate() {
        let e = n.compute_extent();
        let mut node_box = Aabb::empty();
        for i in 0..8 {
            let meta = n.child_meta[i];
            if meta == 0 {
                continue;
            }
            let lo = Vec3A::new(
                n.child_min_x[i] as f32,
                n.child_min_y[i] as f32,
                n.child_min_z[i] as f32,
            );
            let hi = Vec3A::new(
                n.child_max_x[i] as f32,
                n.child_max_y[i] as f32,
                n.child_max_z[i] as f32,
            );
            let b = Aabb::new(Vec3A::from(n.p) + lo * e, Vec3A::from(n.p) + hi * e);
            node_box = node_box.union(&b);
            let is_inner = (n.imask >> i) & 1 == 1;
            if !is_inner {
                let count = (meta >> 5).count_ones();
                cost += f64::from(count) * f64::from(b.half_area());
            }
        }
        if k == 0 {
            root = f64::from(node_box.half_area());
        }
        cost += f64::from(node_box.half_area());
    }
    cost / root
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(708, |s| s.parse().unwrap());
    let t0 = Instant::now();
    let tris = sheet(n);
    eprintln!(
        "{} triangles generated in {:.3} s",
        tris.len(),
        t0.elapsed().as_secs_f64()
    );
    let presets: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        vec!["medium".into()]
    };
    for name in presets {
        let params = match name.as_str() {
            "fastest" => BvhBuildParams::fastest_build(),
            "very_fast" => BvhBuildParams::very_fast_build(),
            "fast" => BvhBuildParams::fast_build(),
            "medium" => BvhBuildParams::medium_build(),
            "slow" => BvhBuildParams::slow_build(),
            "weft" => {
                let before = thread_cpu_seconds();
                let b = weft_render::Bvh::build(&tris);
                let after = thread_cpu_seconds();
                let cpu: Vec<String> = after
                    .iter()
                    .map(|(tid, s)| {
                        let s0 = before.iter().find(|b| b.0 == *tid).map_or(0.0, |b| b.1);
                        format!("{:.2}", s - s0)
                    })
                    .collect();
                println!("CPU seconds per thread during the build: {}", cpu.join(" "));
                println!(
                    "weft Bvh::build: {:.3} s, SAH {:.2}, {:.1} bytes per triangle",
                    b.build_time.as_secs_f64(),
                    b.sah_cost(),
                    b.memory_bytes() as f64 / tris.len() as f64
                );
                continue;
            }
            other => panic!("unknown preset {other}"),
        };
        let t = Instant::now();
        let ot: Vec<Triangle> = tris
            .iter()
            .map(|t| Triangle {
                v0: t[0].into(),
                v1: t[1].into(),
                v2: t[2].into(),
            })
            .collect();
        let t_conv = t.elapsed();
        let t = Instant::now();
        let boxes: Vec<Aabb> = ot.iter().map(Boundable::aabb).collect();
        let t_boxes = t.elapsed();
        let t = Instant::now();
        let mut bvh2 = PlocBuilder::with_capacity(ot.len()).build(
            params.ploc_search_distance,
            &ot,
            (0..ot.len() as u32).collect(),
            params.sort_precision,
            params.search_depth_threshold,
        );
        let t_ploc = t.elapsed();
        let t = Instant::now();
        ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
        let t_reins = t.elapsed();
        let t = Instant::now();
        let c = bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false);
        let t_cw = t.elapsed();
        println!(
            "{name}: convert {:.3} s, boxes {:.3} s, ploc {:.3} s, reinsertion {:.3} s, cwbvh {:.3} s; {} nodes, SAH {:.2}",
            t_conv.as_secs_f64(),
            t_boxes.as_secs_f64(),
            t_ploc.as_secs_f64(),
            t_reins.as_secs_f64(),
            t_cw.as_secs_f64(),
            c.nodes.len(),
            sah(&c),
        );
        drop(boxes);
    }
}
