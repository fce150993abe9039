//! Directional albedo against the outgoing polar angle (spec section 7).

use crate::canvas::{font_px, text};
use crate::{Plot, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use weft_bsdf::{Albedo, Fabric, directional_albedo};

/// The albedo of one fabric along one outgoing azimuth.
#[derive(Debug, Clone, PartialEq)]
pub struct AlbedoCurve {
    /// Outgoing azimuth from the warp, degrees.
    pub phi: f32,
    /// Outgoing polar angles, degrees.
    pub theta_o: Vec<f32>,
    /// `rho(wo)` at each angle, with its error estimate.
    pub albedo: Vec<Albedo>,
}

/// The albedo plot: one panel per fabric, the RGB channels along each azimuth.
#[derive(Debug, Clone)]
pub struct AlbedoPlot<'a> {
    /// The fabrics and their names.
    pub fabrics: Vec<(&'a Fabric, String)>,
    /// Outgoing azimuths, degrees (1 to 3: solid, dashed, dotted lines).
    pub azimuths: Vec<f32>,
    /// Outgoing polar angles from 0 to `max_theta`, at least 2.
    pub samples: u32,
    /// The largest outgoing polar angle, degrees, in (0, 90].
    pub max_theta: f32,
    /// The integration grid of `weft_bsdf::directional_albedo`: cells in cos(theta), in phi.
    pub resolution: (u32, u32),
}

impl<'a> AlbedoPlot<'a> {
    /// The default plot: azimuths 0 and 90 degrees, 18 angles up to 85 degrees, a
    /// 128 x 256 grid.
    pub fn new(fabrics: Vec<(&'a Fabric, String)>) -> AlbedoPlot<'a> {
        AlbedoPlot {
            fabrics,
            azimuths: vec![0.0, 90.0],
            samples: 18,
            max_theta: 85.0,
            resolution: (128, 256),
        }
    }

    /// Checks the options.
    pub fn validate(&self) -> Result<(), PlotError> {
        if self.fabrics.is_empty() || self.fabrics.len() > 12 {
            return Err(PlotError::invalid(
                "fabric",
                format!("expected 1 to 12 fabrics, got {}", self.fabrics.len()),
            ));
        }
        if self.azimuths.is_empty() || self.azimuths.len() > 3 {
            return Err(PlotError::invalid(
                "azimuths",
                format!("expected 1 to 3 azimuths, got {}", self.azimuths.len()),
            ));
        }
        if let Some(a) = self.azimuths.iter().find(|a| !a.is_finite()) {
            return Err(PlotError::invalid(
                "azimuths",
                format!("azimuth {a} is not finite"),
            ));
        }
        if !(2..=1000).contains(&self.samples) {
            return Err(PlotError::invalid(
                "samples",
                format!("expected 2 to 1000 outgoing angles, got {}", self.samples),
            ));
        }
        if !(self.max_theta > 0.0 && self.max_theta <= 90.0) {
            return Err(PlotError::invalid(
                "max-theta",
                format!(
                    "expected an angle in (0, 90] degrees, got {}",
                    self.max_theta
                ),
            ));
        }
        let (nz, np) = self.resolution;
        if !(2..=4096).contains(&nz) || !(2..=8192).contains(&np) {
            return Err(PlotError::invalid(
                "resolution",
                format!(
                    "expected 2 to 4096 cells in cos(theta) and 2 to 8192 in phi, got {nz} x {np}"
                ),
            ));
        }
        Ok(())
    }

    /// The curves: `curves[f][a]` is fabric `f` along azimuth `a`. Uses every core.
    pub fn curves(&self) -> Result<Vec<Vec<AlbedoCurve>>, PlotError> {
        self.validate()?;
        let n = self.samples;
        let theta_o: Vec<f32> = (0..n)
            .map(|k| self.max_theta * k as f32 / (n - 1) as f32)
            .collect();
        // Every (fabric, azimuth, angle) is one job; spread them over scoped threads.
        let mut jobs = Vec::new();
        for f in 0..self.fabrics.len() {
            for &phi in &self.azimuths {
                for &theta in &theta_o {
                    let wo = crate::direction_from_angles(f64::from(theta), f64::from(phi))?;
                    jobs.push((f, wo));
                }
            }
        }
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        let chunk = jobs.len().div_ceil(threads);
        let results: Vec<Albedo> = std::thread::scope(|scope| {
            let handles: Vec<_> = jobs
                .chunks(chunk)
                .map(|part| {
                    scope.spawn(move || {
                        part.iter()
                            .map(|&(f, wo)| {
                                directional_albedo(self.fabrics[f].0, wo, self.resolution)
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join())
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(|_| PlotError::Draw("an albedo worker thread panicked".into()))?
        .into_iter()
        .flatten()
        .collect();
        let mut it = results.into_iter();
        Ok((0..self.fabrics.len())
            .map(|_| {
                self.azimuths
                    .iter()
                    .map(|&phi| AlbedoCurve {
                        phi,
                        theta_o: theta_o.clone(),
                        albedo: it.by_ref().take(n as usize).collect(),
                    })
                    .collect()
            })
            .collect())
    }
}

const CHANNELS: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(20, 140, 40),
    RGBColor(30, 60, 200),
];

impl Plot for AlbedoPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let curves = self.curves()?;
        let (w, h) = area.dim_in_pixel();
        let fs = font_px(w, h, 0.028);
        let (title, body) = area.split_vertically((1.8 * fs) as u32);
        let styles = ["solid", "dashed", "dotted"];
        let legend: Vec<String> = self
            .azimuths
            .iter()
            .zip(styles)
            .map(|(a, s)| format!("{s}: φo = {a}°"))
            .collect();
        title
            .draw_text(
                &format!(
                    "Directional albedo ρ(wo) = ∫ F(wi, wo) dwi, red/green/blue; {}",
                    legend.join(", ")
                ),
                &text(fs),
                (6, (0.2 * fs) as i32),
            )
            .map_err(PlotError::draw)?;
        let cols = self.fabrics.len().min(3);
        let rows = self.fabrics.len().div_ceil(cols);
        let panels = body.split_evenly((rows, cols));
        for (f, fabric_curves) in curves.iter().enumerate() {
            let top = fabric_curves
                .iter()
                .flat_map(|c| c.albedo.iter())
                .map(|a| f64::from(a.value.max_element()))
                .fold(1.0f64, f64::max);
            let panel = &panels[f];
            let (pw, ph) = panel.dim_in_pixel();
            let pfs = font_px(pw, ph, 0.07);
            let mut chart = ChartBuilder::on(panel)
                .caption(&self.fabrics[f].1, text(pfs))
                .margin(5)
                .x_label_area_size((2.2 * pfs) as u32)
                .y_label_area_size((3.0 * pfs) as u32)
                .build_cartesian_2d(0.0f64..90.0f64, 0.0f64..top * 1.08)
                .map_err(PlotError::draw)?;
            chart
                .configure_mesh()
                .x_desc("θo (deg)")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("ρ (1)")
                .x_labels(7)
                .y_labels(5)
                .label_style(text(pfs * 0.85))
                .axis_desc_style(text(pfs * 0.9))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(PlotError::draw)?;
            // rho = 1: above it the fabric reflects more than it receives.
            chart
                .draw_series(LineSeries::new(
                    [(0.0, 1.0), (90.0, 1.0)],
                    RGBColor(120, 120, 120).stroke_width(1),
                ))
                .map_err(PlotError::draw)?;
            for (a, curve) in fabric_curves.iter().enumerate() {
                for (c, colour) in CHANNELS.iter().enumerate() {
                    let points: Vec<(f64, f64)> = curve
                        .theta_o
                        .iter()
                        .zip(&curve.albedo)
                        .map(|(&t, al)| (f64::from(t), f64::from(al.value[c])))
                        .collect();
                    let style = colour.stroke_width(2);
                    let result = match a {
                        0 => chart
                            .draw_series(LineSeries::new(points, style))
                            .map(|_| ()),
                        1 => chart
                            .draw_series(DashedLineSeries::new(points, 8, 5, style))
                            .map(|_| ()),
                        _ => chart
                            .draw_series(DashedLineSeries::new(points, 2, 4, style))
                            .map(|_| ()),
                    };
                    result.map_err(PlotError::draw)?;
                }
            }
        }
        Ok(())
    }
}
