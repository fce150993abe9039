//! `--plot`: measured against fitted values, as a PNG.
//!
//! Left: every measured value against the fitted model's value at the same directions
//! (log-log, one colour per channel), with the line of perfect agreement. Right: the
//! first in-plane sweep of the file (the rows sharing the first row's light direction
//! with phi_o on that plane), measured as dots and fitted as a line, against the signed
//! viewing angle.

use crate::FitError;
use crate::data::Dataset;
use crate::model::evaluate;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;
use weft_bsdf::{Fabric, FabricParams};

const CHANNELS: [RGBColor; 3] = [
    RGBColor(210, 40, 40),
    RGBColor(40, 150, 40),
    RGBColor(40, 70, 210),
];

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font ships inside the `dejavu` crate, so plots need no system fonts.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Draws the plot of `data` against `fitted` to `path` (PNG, 1200 x 500).
pub fn plot_fit(path: &Path, data: &Dataset, fitted: &FabricParams) -> Result<(), FitError> {
    let err = |e: &dyn std::fmt::Display| FitError::Plot {
        path: path.to_owned(),
        problem: e.to_string(),
    };
    register_font();
    let fabric = Fabric::new(fitted.clone())?;
    let model = evaluate(&fabric, data);
    let root = BitMapBackend::new(path, (1200, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (left, right) = root.split_horizontally(600);

    // Scatter of measured against fitted, log-log.
    let positive: Vec<f64> = data
        .points
        .iter()
        .flat_map(|p| p.value)
        .chain(model.iter().flat_map(|v| v.rgb))
        .filter(|v| *v > 0.0)
        .collect();
    // No positive value at all (a black sample) still gets a valid axis.
    let lo = if positive.is_empty() {
        1e-6
    } else {
        positive
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .max(1e-9)
    };
    let hi = positive.iter().copied().fold(0.0, f64::max).max(lo * 10.0);
    let (lo, hi) = (lo * 0.8, hi * 1.25);
    let mut chart = ChartBuilder::on(&left)
        .caption("measured vs fitted", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((lo..hi).log_scale(), (lo..hi).log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("measured")
        .y_desc("fitted")
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series(LineSeries::new([(lo, lo), (hi, hi)], BLACK.mix(0.5)))
        .map_err(|e| err(&e))?;
    for (c, colour) in CHANNELS.iter().enumerate() {
        let pts = data
            .points
            .iter()
            .zip(&model)
            .map(|(p, v)| (p.value[c], v.rgb[c]))
            .filter(|(a, b)| *a > 0.0 && *b > 0.0);
        chart
            .draw_series(pts.map(|(a, b)| Circle::new((a, b), 2, colour.mix(0.5).filled())))
            .map_err(|e| err(&e))?;
    }

    // The first in-plane sweep against the signed viewing angle.
    let first = data.points[0].angles;
    let mut sweep: Vec<(f64, usize)> = data
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.angles[0] == first[0] && p.angles[1] == first[1])
        .filter_map(|(k, p)| {
            let d = (p.angles[3] - first[1]).rem_euclid(360.0);
            if d.abs() < 1e-9 {
                Some((-p.angles[2], k))
            } else if (d - 180.0).abs() < 1e-9 {
                Some((p.angles[2], k))
            } else {
                None
            }
        })
        .collect();
    sweep.sort_by(|a, b| a.0.total_cmp(&b.0));
    let top = sweep
        .iter()
        .flat_map(|&(_, k)| data.points[k].value.into_iter().chain(model[k].rgb))
        .fold(0.0, f64::max)
        .max(1e-12)
        * 1.1;
    let mut chart = ChartBuilder::on(&right)
        .caption(
            format!(
                "in-plane sweep: theta_i = {}, phi_i = {}",
                first[0], first[1]
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-90.0..90.0, 0.0..top)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("signed theta_o (degrees; negative = light's side)")
        .y_desc(match data.quantity {
            crate::Quantity::Conventional => "f (1/sr)",
            crate::Quantity::Projected => "F (1/sr)",
        })
        .draw()
        .map_err(|e| err(&e))?;
    for (c, colour) in CHANNELS.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                sweep.iter().map(|&(t, k)| (t, model[k].rgb[c])),
                colour.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                sweep
                    .iter()
                    .map(|&(t, k)| Circle::new((t, data.points[k].value[c]), 3, colour.filled())),
            )
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
