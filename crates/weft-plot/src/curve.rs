//! Tangent curves (spec section 3) with their quadrature nodes.

use crate::canvas::{font_px, text};
use crate::{Plot, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use weft_bsdf::{Fabric, FabricParams, Node, Quadrature, SET_NAMES, ThreadParams};

/// The segment lengths of a thread set: the given ones, or all 1 (spec section 3).
fn lengths(set: &ThreadParams) -> Vec<f64> {
    match &set.lengths {
        Some(l) => l.iter().map(|&l| f64::from(l)).collect(),
        None => vec![1.0; set.offsets.len().saturating_sub(1)],
    }
}

/// The normalised arc length `s` of each control point.
fn control_point_positions(set: &ThreadParams) -> Vec<f64> {
    let lengths = lengths(set);
    let total: f64 = lengths.iter().sum();
    if set.offsets.len() == 1 || total <= 0.0 {
        return vec![0.5; set.offsets.len()];
    }
    let mut s = vec![0.0];
    let mut acc = 0.0;
    for l in &lengths {
        acc += l;
        s.push(acc / total);
    }
    s
}

/// The tangent curve `a(s)` as connected pieces of `(s, offset in degrees)` points, split
/// at jumps (segments of length 0). A constant offset is one flat piece over [0, 1].
pub fn curve_pieces(set: &ThreadParams) -> Vec<Vec<(f64, f64)>> {
    let offsets: Vec<f64> = set.offsets.iter().map(|&a| f64::from(a)).collect();
    if offsets.len() == 1 {
        return vec![vec![(0.0, offsets[0]), (1.0, offsets[0])]];
    }
    let s = control_point_positions(set);
    let lengths = lengths(set);
    let mut pieces = vec![vec![(s[0], offsets[0])]];
    for (k, &l) in lengths.iter().enumerate() {
        if l == 0.0 {
            pieces.push(Vec::new());
        } else if pieces.last().is_some_and(Vec::is_empty) {
            pieces.last_mut().unwrap().push((s[k], offsets[k]));
        }
        if l > 0.0 {
            pieces.last_mut().unwrap().push((s[k + 1], offsets[k + 1]));
        }
    }
    pieces.retain(|p| p.len() >= 2);
    pieces
}

/// The normalised arc length of each of thread set `j`'s quadrature nodes.
///
/// The nodes come from the fabric (`Fabric::nodes(j)`); their positions along the curve
/// are not stored there, so they are rebuilt from the parameters: the midpoint rule puts
/// a sloped segment's `n` nodes at the midpoints of `n` equal sub-intervals, with
/// `n = share / weight`, and a flat segment's single node at its middle; control points
/// sit where they are. An error means the nodes do not match the parameters.
pub fn node_positions(
    params: &FabricParams,
    j: usize,
    nodes: &[Node],
) -> Result<Vec<f64>, PlotError> {
    let set = &params.threads[j];
    let mismatch = |why: String| {
        PlotError::invalid(
            "nodes",
            format!(
                "the {} nodes do not match its tangent curve: {why}",
                SET_NAMES[j]
            ),
        )
    };
    if params.quadrature == Quadrature::ControlPoints || set.offsets.len() == 1 {
        let s = control_point_positions(set);
        if s.len() != nodes.len() {
            return Err(mismatch(format!(
                "{} nodes for {} control points",
                nodes.len(),
                s.len()
            )));
        }
        return Ok(s);
    }
    let lengths = lengths(set);
    let total: f64 = lengths.iter().sum();
    let mut positions = Vec::with_capacity(nodes.len());
    let mut start = 0.0;
    for (k, &l) in lengths.iter().enumerate() {
        if l == 0.0 {
            continue;
        }
        let share = l / total;
        let flat = set.offsets[k] == set.offsets[k + 1];
        let node = nodes
            .get(positions.len())
            .ok_or_else(|| mismatch(format!("too few nodes for segment {k}")))?;
        let n = if flat {
            1
        } else {
            let n = (share / f64::from(node.weight)).round();
            if !(n >= 1.0 && n.is_finite()) {
                return Err(mismatch(format!("segment {k} has weight {}", node.weight)));
            }
            n as usize
        };
        for i in 0..n {
            positions.push(start + share * (i as f64 + 0.5) / n as f64);
        }
        start += share;
    }
    if positions.len() != nodes.len() {
        return Err(mismatch(format!(
            "{} nodes, but the segments call for {}",
            nodes.len(),
            positions.len()
        )));
    }
    Ok(positions)
}

/// The tangent-curve plot: one panel per thread set, offset against arc length, nodes
/// marked with rings whose area is proportional to their weight.
#[derive(Debug, Clone)]
pub struct CurvePlot<'a> {
    /// The fabric.
    pub fabric: &'a Fabric,
    /// Its name, for the title.
    pub name: String,
}

impl<'a> CurvePlot<'a> {
    /// The plot of `fabric`'s two tangent curves.
    pub fn new(fabric: &'a Fabric, name: impl Into<String>) -> CurvePlot<'a> {
        CurvePlot {
            fabric,
            name: name.into(),
        }
    }
}

impl Plot for CurvePlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let params = self.fabric.params();
        let (w, h) = area.dim_in_pixel();
        let fs = font_px(w, h, 0.045);
        let (title, body) = area.split_vertically((1.8 * fs) as u32);
        let quadrature = match params.quadrature {
            Quadrature::Midpoint => "midpoint rule",
            Quadrature::ControlPoints => "control points",
        };
        title
            .draw_text(
                &format!(
                    "{}: tangent curves and quadrature nodes ({quadrature})",
                    self.name
                ),
                &text(fs),
                (6, (0.2 * fs) as i32),
            )
            .map_err(PlotError::draw)?;
        let panels = body.split_evenly((1, 2));
        let colours = [RGBColor(40, 80, 180), RGBColor(190, 70, 30)];
        for j in 0..2 {
            let set = &params.threads[j];
            let nodes = self.fabric.nodes(j);
            let s = node_positions(params, j, nodes)?;
            let (pw, ph) = panels[j].dim_in_pixel();
            let pfs = font_px(pw, ph, 0.07);
            let mut chart = ChartBuilder::on(&panels[j])
                .caption(
                    format!(
                        "{} (coverage {}), {} nodes",
                        SET_NAMES[j],
                        set.coverage,
                        nodes.len()
                    ),
                    text(pfs).color(&colours[j]),
                )
                .margin(6)
                .x_label_area_size((2.2 * pfs) as u32)
                .y_label_area_size((3.2 * pfs) as u32)
                .build_cartesian_2d(0.0f64..1.0f64, -95.0f64..95.0f64)
                .map_err(PlotError::draw)?;
            chart
                .configure_mesh()
                .x_desc("normalised arc length s")
                .y_desc("tangent offset a (deg)")
                .y_label_formatter(&|v| format!("{v:.0}"))
                .x_labels(6)
                .y_labels(7)
                .label_style(text(pfs * 0.85))
                .axis_desc_style(text(pfs * 0.9))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(PlotError::draw)?;
            for piece in curve_pieces(set) {
                chart
                    .draw_series(LineSeries::new(piece, colours[j].stroke_width(2)))
                    .map_err(PlotError::draw)?;
            }
            // Ring radius: area proportional to weight, the largest ring 0.5 em.
            let w_max = nodes.iter().map(|n| n.weight).fold(0.0f32, f32::max);
            chart
                .draw_series(nodes.iter().zip(&s).map(|(n, &s)| {
                    let r = 0.5 * pfs * f64::from(n.weight / w_max).sqrt();
                    Circle::new(
                        (s, f64::from(n.offset).to_degrees()),
                        r.max(2.0) as i32,
                        BLACK.stroke_width(1),
                    )
                }))
                .map_err(PlotError::draw)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The offset of the tangent curve at `s`, by linear interpolation inside the segment
    /// that contains `s` (not on a jump).
    fn curve_at(set: &ThreadParams, s: f64) -> f64 {
        for piece in curve_pieces(set) {
            for pair in piece.windows(2) {
                let ((s0, a0), (s1, a1)) = (pair[0], pair[1]);
                if (s0..=s1).contains(&s) {
                    return a0 + (a1 - a0) * (s - s0) / (s1 - s0);
                }
            }
        }
        panic!("s = {s} lies on no piece of the curve");
    }

    #[test]
    fn nodes_lie_on_the_curve_for_every_preset() {
        // The nodes come from weft-bsdf; their positions from this crate. Each node's
        // offset must be the curve's value where this crate puts it, and a node's
        // weight must be the share of arc length it stands for.
        for key in weft_bsdf::PRESET_KEYS {
            for samples in [None, Some(3)] {
                let mut params = weft_bsdf::preset(key).unwrap();
                params.tangent_samples = samples;
                let fabric = Fabric::new(params.clone()).unwrap();
                for j in 0..2 {
                    let nodes = fabric.nodes(j);
                    let s = node_positions(&params, j, nodes).unwrap();
                    for (n, &s) in nodes.iter().zip(&s) {
                        let want = curve_at(&params.threads[j], s);
                        let got = f64::from(n.offset).to_degrees();
                        assert!(
                            (got - want).abs() < 1e-3,
                            "{key} set {j} s={s}: {got} vs {want}"
                        );
                    }
                    assert!(s.windows(2).all(|p| p[0] < p[1]), "{key}: {s:?}");
                }
            }
        }
    }

    #[test]
    fn velvet_weft_has_a_jump() {
        let p = weft_bsdf::preset("velvet").unwrap();
        let pieces = curve_pieces(&p.threads[1]);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, -90.0), (0.5, -55.0)]);
        assert_eq!(pieces[1], vec![(0.5, 55.0), (1.0, 90.0)]);
    }

    #[test]
    fn control_points_sit_at_their_arc_length() {
        let mut p = weft_bsdf::preset("silk-shot").unwrap();
        p.quadrature = Quadrature::ControlPoints;
        let f = Fabric::new(p.clone()).unwrap();
        let s = node_positions(&p, 0, f.nodes(0)).unwrap();
        let want = [0.0, 1.33 / 5.33, 4.0 / 5.33, 1.0];
        for (a, b) in s.iter().zip(want) {
            assert!((a - b).abs() < 1e-6, "{s:?}");
        }
    }

    #[test]
    fn mismatched_nodes_are_an_error() {
        let p = weft_bsdf::preset("linen-plain").unwrap();
        let other = Fabric::preset("silk-shot").unwrap();
        assert!(node_positions(&p, 0, other.nodes(0)).is_err());
    }
}
