//! The search behind the default node rule: for candidate midpoint rules of a segment's
//! span and the lobe widths, the 99th percentile per preset of the pointwise error of F
//! against 1024 nodes per segment (as `node_rule` measures it, floor 1e-3). A rule is
//! emulated through the public API by cutting every sloped segment into its n equal
//! parts, each a segment with `tangent_samples = 1` (its one node at its midpoint, with
//! weight its share of the length): exactly the nodes the rule would give.
//!
//! Forms (first argument), densities in nodes per degree of span, A and B swept:
//! 0: `A / width + B`, 1: `sqrt((A / width)^2 + B^2)`, 2: `max(A / width, B)` (the default
//! rule's form, `A = 1 / 1.15`, `B = 1 / 3.13`), 3: `A / sqrt(width) + B`.
//!
//! ```text
//! cargo run --release -p weft-bsdf --example node_rule_search -- FORM
//!     # rules with every preset within 0.95%, fewest nodes first
//! cargo run --release -p weft-bsdf --example node_rule_search -- FORM minimax 172
//!     # rules of at most 172 nodes in all, smallest worst preset first
//! cargo run --release -p weft-bsdf --example node_rule_search -- FORM eval A B
//!     # one rule, per preset
//! cargo run --release -p weft-bsdf --example node_rule_search -- 0 sweep
//!     # the same n on every sloped segment, n = 2..40
//! ```

use std::collections::HashMap;
use weft_bsdf::{Fabric, FabricParams, PRESET_KEYS, Rgb, ThreadParams};

mod pointwise;

use pointwise::{direction_grid, p99};

fn eval_all(f: &Fabric) -> Vec<Rgb> {
    let dirs = direction_grid();
    let mut out = Vec::new();
    for &wi in &dirs {
        for &wo in &dirs {
            out.push(f.eval(wi, wo));
        }
    }
    out
}

/// Sloped segments of a set: (index, span).
fn sloped(set: &ThreadParams) -> Vec<(usize, f64)> {
    let mut v = Vec::new();
    for k in 0..set.offsets.len().saturating_sub(1) {
        let l = set.lengths.as_ref().map_or(1.0, |l| l[k]);
        let span = f64::from(set.offsets[k + 1] - set.offsets[k]).abs();
        if l != 0.0 && span != 0.0 {
            v.push((k, span));
        }
    }
    v
}

fn subdivide(set: &ThreadParams, counts: &[u32]) -> ThreadParams {
    let lengths: Vec<f32> = set
        .lengths
        .clone()
        .unwrap_or(vec![1.0; set.offsets.len().saturating_sub(1)]);
    if set.offsets.len() == 1 {
        return set.clone();
    }
    let mut offsets = vec![set.offsets[0]];
    let mut lens = Vec::new();
    let mut c = 0;
    for k in 0..lengths.len() {
        let (a0, a1) = (f64::from(set.offsets[k]), f64::from(set.offsets[k + 1]));
        if lengths[k] != 0.0 && a0 != a1 {
            let n = counts[c];
            c += 1;
            for i in 1..=n {
                offsets.push((a0 + (a1 - a0) * f64::from(i) / f64::from(n)) as f32);
                lens.push(lengths[k] / n as f32);
            }
        } else {
            offsets.push(set.offsets[k + 1]);
            lens.push(lengths[k]);
        }
    }
    ThreadParams {
        offsets,
        lengths: Some(lens),
        ..set.clone()
    }
}

struct Preset {
    params: FabricParams,
    reference: Vec<Rgb>,
    cache: HashMap<Vec<u32>, (f64, usize)>,
}

impl Preset {
    fn error(&mut self, counts: Vec<u32>) -> (f64, usize) {
        if let Some(&r) = self.cache.get(&counts) {
            return r;
        }
        let mut p = self.params.clone();
        let n0 = sloped(&p.threads[0]).len();
        p.threads[0] = subdivide(&self.params.threads[0], &counts[..n0]);
        p.threads[1] = subdivide(&self.params.threads[1], &counts[n0..]);
        p.tangent_samples = Some(1);
        let f = Fabric::new(p).unwrap();
        let nodes = f.nodes(0).len() + f.nodes(1).len();
        let e = p99(&eval_all(&f), &self.reference, 1e-3);
        self.cache.insert(counts, (e, nodes));
        (e, nodes)
    }
}

fn rule(span: f64, gs: f64, gv: f64, a: f64, b: f64, form: u32) -> u32 {
    let w = gs.min(gv);
    let n = match form {
        0 => span * (a / w + b),
        1 => span * ((a / w).powi(2) + b * b).sqrt(),
        2 => span * (a / w).max(b),
        _ => span * (a / w.sqrt() + b),
    };
    (n.ceil() as u32).max(2)
}

/// The node count `rule` gives each sloped segment of both thread sets, in order.
fn rule_counts(params: &FabricParams, a: f64, b: f64, form: u32) -> Vec<u32> {
    let mut counts = Vec::new();
    for set in &params.threads {
        for (_, span) in sloped(set) {
            let (gs, gv) = (f64::from(set.gamma_s), f64::from(set.gamma_v));
            counts.push(rule(span, gs, gv, a, b, form));
        }
    }
    counts
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let form: u32 = args.get(1).map_or(0, |s| s.parse().unwrap());
    let mut presets: Vec<(String, Preset)> = PRESET_KEYS
        .iter()
        .map(|k| {
            let mut p = weft_bsdf::preset(k).unwrap();
            p.tangent_samples = Some(1024);
            let reference = eval_all(&Fabric::new(p.clone()).unwrap());
            p.tangent_samples = None;
            (
                k.to_string(),
                Preset {
                    params: p,
                    reference,
                    cache: HashMap::new(),
                },
            )
        })
        .collect();
    if args.len() > 2 && args[2] == "sweep" {
        // Per preset, uniform factor: error vs scaling of today's counts.
        for (k, p) in presets.iter_mut() {
            let mut line = format!("{k:<32}");
            for n in [2u32, 3, 4, 5, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32, 40] {
                let segs = sloped(&p.params.threads[0]).len() + sloped(&p.params.threads[1]).len();
                let (e, nodes) = p.error(vec![n; segs]);
                line += &format!(" {n}:{nodes}/{:.2}%", e * 100.0);
            }
            println!("{line}");
        }
        return;
    }
    if args.len() > 2 && args[2] == "eval" {
        let (a, b): (f64, f64) = (args[3].parse().unwrap(), args[4].parse().unwrap());
        let mut total = 0;
        for (k, p) in presets.iter_mut() {
            let counts = rule_counts(&p.params, a, b, form);
            let (e, nodes) = p.error(counts.clone());
            total += nodes;
            println!("{k:<32} {counts:?} {nodes} nodes p99 {:.3}%", e * 100.0);
        }
        println!("total {total}");
        return;
    }
    let mut best: Vec<(usize, f64, f64, f64, String)> = Vec::new();
    let (amin, amax, astep) = (0.0, 3.0, 0.05);
    let (bmin, bmax, bstep) = (0.0, 0.6, 0.005);
    let mut a = amin;
    while a <= amax {
        let mut b = bmin;
        while b <= bmax {
            let mut total = 0;
            let mut worst: f64 = 0.0;
            let mut detail = String::new();
            for (k, p) in presets.iter_mut() {
                let (e, nodes) = p.error(rule_counts(&p.params, a, b, form));
                total += nodes;
                worst = worst.max(e);
                detail += &format!(" {}:{nodes}/{:.2}%", &k[..6], e * 100.0);
            }
            let budget: usize = args.get(3).map_or(0, |s| s.parse().unwrap());
            if budget > 0 {
                if total <= budget {
                    best.push((total, worst, a, b, detail));
                }
            } else if worst <= 0.0095 {
                best.push((total, worst, a, b, detail));
            }
            b += bstep;
        }
        a += astep;
    }
    if args.get(3).is_some() {
        best.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
    } else {
        best.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
    }
    for (total, worst, a, b, d) in best.iter().take(25) {
        println!(
            "total {total} worst {:.3}% a {a:.2} b {b:.3} |{d}",
            worst * 100.0
        );
    }
}
