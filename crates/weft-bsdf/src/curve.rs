//! Tangent curves and their quadrature nodes (spec section 3).

use crate::params::{Quadrature, ThreadParams};

/// One quadrature node of a tangent curve: the offset angle, pre-split into its cosine and
/// sine, and the node's weight. The weights of a thread set sum to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Tangent offset angle `a` in radians.
    pub offset: f32,
    /// `cos(a)`.
    pub cos_a: f32,
    /// `sin(a)`.
    pub sin_a: f32,
    /// Quadrature weight.
    pub weight: f32,
}

impl Node {
    fn new(offset_deg: f64, weight: f64) -> Node {
        let a = offset_deg.to_radians();
        Node {
            offset: a as f32,
            cos_a: a.cos() as f32,
            sin_a: a.sin() as f32,
            weight: weight as f32,
        }
    }
}

/// The default rule's widest node spacing in degrees, whatever the lobe widths.
pub const DEFAULT_MAX_SPACING_DEG: f64 = 3.13;
/// The default rule's widest node spacing in widths of the narrower lobe.
pub const DEFAULT_SPACING_PER_WIDTH: f64 = 1.15;

/// The default node count of a sloped segment of angular span `span_deg` for lobe widths
/// `gamma_s_deg` and `gamma_v_deg`, in f64 (so that a count far beyond [`MAX_NODES`]
/// shows as such instead of wrapping).
fn default_count(span_deg: f64, gamma_s_deg: f64, gamma_v_deg: f64) -> f64 {
    let spacing =
        DEFAULT_MAX_SPACING_DEG.min(DEFAULT_SPACING_PER_WIDTH * gamma_s_deg.min(gamma_v_deg));
    (span_deg.abs() / spacing).ceil().max(2.0)
}

/// The default node count of a sloped segment: the documented rule of spec section 3.
///
/// `n = max(2, ceil(span / min(3.13, 1.15 min(gamma_s, gamma_v))))`, all in degrees: the
/// nodes are at most 3.13 degrees apart, for the factors that change with the offset
/// whatever the lobes (masking, visible length, Fresnel, and the near-tangent directions
/// of steep curves such as velvet's), and at most 1.15 widths of the sharper lobe apart,
/// for the surface Gaussian in `theta_h`, which moves by about one degree per degree of
/// offset. The constants are the ones that minimise, over the presets, the largest 99th
/// percentile of the pointwise error against 1024 nodes per segment without more nodes in
/// all than the rule before (172); `tests/spec_reference.rs` checks the figures.
pub fn default_node_count(span_deg: f64, gamma_s_deg: f64, gamma_v_deg: f64) -> u32 {
    default_count(span_deg, gamma_s_deg, gamma_v_deg) as u32
}

/// The most quadrature nodes of one thread set's tangent curve (see [`node_total`]):
/// 65,536, the most `tangent_samples` gives one segment. Lobe widths far below a degree
/// would otherwise ask for nodes without end (1e-6 degrees: about 10^8 of them, 1.3 GB).
pub const MAX_NODES: f64 = 65_536.0;

/// How many nodes [`nodes`] gives `set`, counted in f64 so that a count far beyond
/// [`MAX_NODES`] shows as such instead of wrapping.
pub fn node_total(set: &ThreadParams, quadrature: Quadrature, tangent_samples: Option<u32>) -> f64 {
    if quadrature == Quadrature::ControlPoints || set.offsets.len() == 1 {
        return set.offsets.len() as f64;
    }
    set.offsets
        .windows(2)
        .enumerate()
        .filter(|(k, _)| set.lengths.as_ref().is_none_or(|l| l[*k] != 0.0))
        .map(|(_, w)| {
            let span = f64::from(w[1] - w[0]);
            match tangent_samples {
                _ if span == 0.0 => 1.0,
                Some(n) => f64::from(n),
                None => default_count(span, f64::from(set.gamma_s), f64::from(set.gamma_v)),
            }
        })
        .sum()
}

/// The quadrature nodes of one thread set's tangent curve.
///
/// `tangent_samples` overrides the node count of every sloped segment.
pub fn nodes(
    set: &ThreadParams,
    quadrature: Quadrature,
    tangent_samples: Option<u32>,
) -> Vec<Node> {
    let offsets: Vec<f64> = set.offsets.iter().map(|&a| f64::from(a)).collect();
    if quadrature == Quadrature::ControlPoints || offsets.len() == 1 {
        let w = 1.0 / offsets.len() as f64;
        return offsets.iter().map(|&a| Node::new(a, w)).collect();
    }
    let lengths: Vec<f64> = match &set.lengths {
        Some(l) => l.iter().map(|&l| f64::from(l)).collect(),
        None => vec![1.0; offsets.len() - 1],
    };
    let total: f64 = lengths.iter().sum();
    let mut nodes = Vec::new();
    for (k, &length) in lengths.iter().enumerate() {
        if length == 0.0 {
            // A jump between two pieces of curve: no nodes.
            continue;
        }
        let share = length / total;
        let (a0, a1) = (offsets[k], offsets[k + 1]);
        if a0 == a1 {
            // A flat run: one node is exact.
            nodes.push(Node::new(a0, share));
            continue;
        }
        let n = tangent_samples.unwrap_or_else(|| {
            default_node_count(a1 - a0, f64::from(set.gamma_s), f64::from(set.gamma_v))
        });
        let w = share / f64::from(n);
        for i in 0..n {
            let s = (f64::from(i) + 0.5) / f64::from(n);
            nodes.push(Node::new(a0 + (a1 - a0) * s, w));
        }
    }
    nodes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;

    fn set(offsets: &[f32], lengths: Option<&[f32]>) -> ThreadParams {
        ThreadParams {
            eta: 1.5,
            albedo: Rgb::ONE,
            kd: 0.5,
            gamma_s: 10.0,
            gamma_v: 20.0,
            coverage: 0.5,
            offsets: offsets.to_vec(),
            lengths: lengths.map(<[f32]>::to_vec),
        }
    }

    fn degrees(nodes: &[Node]) -> Vec<f32> {
        nodes.iter().map(|n| n.offset.to_degrees()).collect()
    }

    #[test]
    fn constant_offset_is_one_node() {
        let n = nodes(&set(&[12.0], None), Quadrature::Midpoint, Some(7));
        assert_eq!(n.len(), 1);
        assert_eq!(n[0].weight, 1.0);
        assert!((n[0].offset.to_degrees() - 12.0).abs() < 1e-5);
    }

    #[test]
    fn sloped_segment_uses_midpoints() {
        let n = nodes(&set(&[-20.0, 20.0], None), Quadrature::Midpoint, Some(4));
        let a = degrees(&n);
        for (got, want) in a.iter().zip([-15.0, -5.0, 5.0, 15.0]) {
            assert!((got - want).abs() < 1e-4, "{a:?}");
        }
        assert!(n.iter().all(|n| (n.weight - 0.25).abs() < 1e-7));
    }

    #[test]
    fn flat_runs_get_one_node_and_jumps_none() {
        // flat (length 1), jump (length 0), sloped (length 2, 2 nodes).
        let n = nodes(
            &set(&[5.0, 5.0, -10.0, 10.0], Some(&[1.0, 0.0, 2.0])),
            Quadrature::Midpoint,
            Some(2),
        );
        let a = degrees(&n);
        assert_eq!(n.len(), 3, "{a:?}");
        assert!(
            (a[0] - 5.0).abs() < 1e-5 && (a[1] + 5.0).abs() < 1e-4 && (a[2] - 5.0).abs() < 1e-4,
            "{a:?}"
        );
        let w: Vec<f32> = n.iter().map(|n| n.weight).collect();
        assert!(
            (w[0] - 1.0 / 3.0).abs() < 1e-6 && (w[1] - 1.0 / 3.0).abs() < 1e-6,
            "{w:?}"
        );
    }

    #[test]
    fn control_points_ignore_lengths() {
        let n = nodes(
            &set(&[5.0, 5.0, -10.0, 10.0], Some(&[1.0, 0.0, 2.0])),
            Quadrature::ControlPoints,
            None,
        );
        assert_eq!(n.len(), 4);
        assert!(n.iter().all(|n| n.weight == 0.25));
    }

    #[test]
    fn weights_sum_to_one_for_every_preset() {
        for key in crate::PRESET_KEYS {
            let p = crate::presets::preset(key).unwrap();
            for t in &p.threads {
                let sum: f32 = nodes(t, Quadrature::Midpoint, None)
                    .iter()
                    .map(|n| n.weight)
                    .sum();
                assert!((sum - 1.0).abs() < 1e-5, "{key}: {sum}");
            }
        }
    }

    #[test]
    fn default_rule_spaces_nodes_by_degrees_or_lobe_widths() {
        // Broad lobes: 3.13 degrees apart, ceil(50 / 3.13) = ceil(15.97) = 16.
        assert_eq!(default_node_count(50.0, 12.0, 24.0), 16);
        assert_eq!(default_node_count(-35.0, 6.0, 12.0), 12);
        // A sharp lobe: 1.15 widths apart, ceil(14 / 2.875) = ceil(4.87) = 5, and the
        // narrower of the two widths counts.
        assert_eq!(default_node_count(-14.0, 2.5, 5.0), 5);
        assert_eq!(default_node_count(60.0, 5.0, 2.5), 21);
        // At least 2 on a sloped segment.
        assert_eq!(default_node_count(1.0, 30.0, 60.0), 2);
    }
}
