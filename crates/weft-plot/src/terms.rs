//! The terms F is made of (spec sections 2.1 and 4), and the Fresnel factors.

use crate::canvas::{font_px, text};
use crate::inplane::inplane_directions;
use crate::{Channel, Plot, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use weft_bsdf::{Fabric, fr_exact, fr_schlick};

/// One in-plane curve per term of F: each set's surface reflection and volume scattering
/// (times its albedo) and the gap term, with F itself, from `Fabric::eval_parts`.
#[derive(Debug, Clone)]
pub struct TermsPlot<'a> {
    /// The fabric.
    pub fabric: &'a Fabric,
    /// Its name, for the title.
    pub name: String,
    /// Incident polar angle, degrees, in [0, 90].
    pub theta_i: f32,
    /// Azimuths of the plane of incidence from the warp, degrees: one panel each (1 to 4).
    pub azimuths: Vec<f32>,
    /// Outgoing angles from -90 to 90 degrees, at least 2.
    pub samples: u32,
    /// The channel the volume and gap terms are shown in.
    pub channel: Channel,
}

/// The terms at one pair of directions, in the order of [`TERM_NAMES`].
pub fn terms(
    fabric: &Fabric,
    wi: weft_bsdf::Vec3,
    wo: weft_bsdf::Vec3,
    channel: Channel,
) -> [f64; 6] {
    let parts = fabric.eval_parts(wi, wo);
    let p = fabric.params();
    let albedo = |j: usize| channel.of(p.threads[j].albedo);
    [
        f64::from(parts.surface[0]),
        f64::from(parts.surface[1]),
        f64::from(parts.volume[0]) * albedo(0),
        f64::from(parts.volume[1]) * albedo(1),
        f64::from(parts.gap) * channel.of(p.gap),
        channel.of(fabric.eval(wi, wo)),
    ]
}

/// The names of the terms [`terms`] returns.
pub const TERM_NAMES: [&str; 6] = [
    "surface, warp",
    "surface, weft",
    "volume, warp (x A)",
    "volume, weft (x A)",
    "gap",
    "F, all terms",
];

const TERM_COLOURS: [RGBColor; 6] = [
    RGBColor(30, 90, 200),
    RGBColor(210, 90, 20),
    RGBColor(100, 160, 230),
    RGBColor(240, 170, 80),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

impl<'a> TermsPlot<'a> {
    /// The default: incidence at 30 degrees in the planes along the warp and the weft.
    pub fn new(fabric: &'a Fabric, name: impl Into<String>) -> TermsPlot<'a> {
        TermsPlot {
            fabric,
            name: name.into(),
            theta_i: 30.0,
            azimuths: vec![0.0, 90.0],
            samples: 361,
            channel: Channel::Luminance,
        }
    }

    /// Checks the options.
    pub fn validate(&self) -> Result<(), PlotError> {
        if !(self.theta_i.is_finite() && (0.0..=90.0).contains(&self.theta_i)) {
            return Err(PlotError::invalid(
                "theta-i",
                format!("incident angle {} is outside [0, 90] degrees", self.theta_i),
            ));
        }
        if self.azimuths.is_empty() || self.azimuths.len() > 4 {
            return Err(PlotError::invalid(
                "azimuths",
                format!("expected 1 to 4 azimuths, got {}", self.azimuths.len()),
            ));
        }
        if let Some(a) = self.azimuths.iter().find(|a| !a.is_finite()) {
            return Err(PlotError::invalid(
                "azimuths",
                format!("azimuth {a} is not finite"),
            ));
        }
        if !(2..=100_000).contains(&self.samples) {
            return Err(PlotError::invalid(
                "samples",
                format!("expected 2 to 100000 outgoing angles, got {}", self.samples),
            ));
        }
        Ok(())
    }
}

impl Plot for TermsPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let (w, h) = area.dim_in_pixel();
        let fs = font_px(w, h, 0.04);
        let (title, body) = area.split_vertically((1.8 * fs) as u32);
        title
            .draw_text(
                &format!(
                    "{}: the terms of F in the plane of incidence, θi = {}° ({})",
                    self.name,
                    self.theta_i,
                    match self.channel {
                        Channel::Luminance => "luminance",
                        Channel::Red => "red",
                        Channel::Green => "green",
                        Channel::Blue => "blue",
                    }
                ),
                &text(fs),
                (6, (0.2 * fs) as i32),
            )
            .map_err(PlotError::draw)?;
        let n = self.samples;
        let theta_o: Vec<f64> = (0..n)
            .map(|k| -90.0 + 180.0 * f64::from(k) / f64::from(n - 1))
            .collect();
        let curves: Vec<Vec<[f64; 6]>> = self
            .azimuths
            .iter()
            .map(|&phi| {
                theta_o
                    .iter()
                    .map(|&to| {
                        let (wi, wo) = inplane_directions(self.theta_i, phi, to as f32);
                        terms(self.fabric, wi, wo, self.channel)
                    })
                    .collect()
            })
            .collect();
        let top = curves
            .iter()
            .flatten()
            .flat_map(|t| t.iter().copied())
            .fold(0.0f64, f64::max);
        let top = if top > 0.0 { top * 1.05 } else { 1.0 };
        let panels = body.split_evenly((1, self.azimuths.len()));
        for (a, panel) in panels.iter().enumerate() {
            let (pw, ph) = panel.dim_in_pixel();
            let pfs = font_px(pw, ph, 0.055);
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("φ = {}°", self.azimuths[a]), text(pfs))
                .margin(5)
                .x_label_area_size((2.2 * pfs) as u32)
                .y_label_area_size((3.4 * pfs) as u32)
                .build_cartesian_2d(-90.0f64..90.0f64, 0.0f64..top)
                .map_err(PlotError::draw)?;
            chart
                .configure_mesh()
                .x_desc("θo (deg)")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("term of F (1/sr)")
                .x_labels(7)
                .y_labels(5)
                .label_style(text(pfs * 0.85))
                .axis_desc_style(text(pfs * 0.9))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(PlotError::draw)?;
            for (t, (name, colour)) in TERM_NAMES.iter().zip(TERM_COLOURS).enumerate() {
                let width = if t == 5 { 1 } else { 2 };
                let series = chart
                    .draw_series(LineSeries::new(
                        theta_o.iter().zip(&curves[a]).map(|(&x, v)| (x, v[t])),
                        colour.stroke_width(width),
                    ))
                    .map_err(PlotError::draw)?;
                if a == 0 {
                    series.label(*name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                    });
                }
            }
            if a == 0 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperLeft)
                    .label_font(text(pfs * 0.75))
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(200, 200, 200))
                    .draw()
                    .map_err(PlotError::draw)?;
            }
        }
        Ok(())
    }
}

/// The Fresnel factors of spec section 2.1: `F_r(eta, cos)` exact and Schlick for the
/// presets' indices, and the exit transmittance `1 - F_r(eta'(theta_o), cos(phi_o))`.
#[derive(Debug, Clone)]
pub struct FresnelPlot {
    /// Indices of refraction to show.
    pub etas: Vec<f32>,
    /// Longitudinal exit angles `theta_o` for the exit transmittance, degrees.
    pub theta_o: Vec<f32>,
}

impl Default for FresnelPlot {
    fn default() -> FresnelPlot {
        FresnelPlot {
            etas: vec![1.345, 1.46, 1.539],
            theta_o: vec![0.0, 40.0, 60.0, 75.0, 85.0],
        }
    }
}

/// The exit transmittance `1 - F_r(eta'(theta_o), cos(phi_o))` with the Bravais index
/// `eta'(m) = sqrt(eta^2 - sin^2 m) / cos m` (spec section 2.1), angles in degrees.
pub fn exit_transmittance(eta: f32, theta_o: f32, phi_o: f32) -> f32 {
    let (m, p) = (theta_o.to_radians(), phi_o.to_radians());
    let cos_m = m.cos();
    if cos_m <= 0.0 {
        return 0.0;
    }
    let bravais = (eta * eta - m.sin() * m.sin()).sqrt() / cos_m;
    1.0 - fr_exact(bravais, p.cos().max(0.0))
}

impl Plot for FresnelPlot {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        if self.etas.is_empty() || self.etas.iter().any(|e| !(e.is_finite() && *e > 1.0)) {
            return Err(PlotError::invalid(
                "eta",
                "expected indices of refraction > 1",
            ));
        }
        let (w, h) = area.dim_in_pixel();
        let pfs = font_px(w / 2, h, 0.055);
        let panels = area.split_evenly((1, 2));
        let angles: Vec<f64> = (0..=180).map(|k| f64::from(k) * 0.5).collect();
        // Reflectance against the incidence angle.
        let mut chart = ChartBuilder::on(&panels[0])
            .caption("F_r(η, cos θ): exact (solid), Schlick (dashed)", text(pfs))
            .margin(6)
            .x_label_area_size((2.2 * pfs) as u32)
            .y_label_area_size((3.0 * pfs) as u32)
            .build_cartesian_2d(0.0f64..90.0f64, 0.0f64..1.0f64)
            .map_err(PlotError::draw)?;
        chart
            .configure_mesh()
            .x_desc("incidence angle (deg)")
            .y_desc("reflectance (1)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style(text(pfs * 0.85))
            .axis_desc_style(text(pfs * 0.9))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(PlotError::draw)?;
        for (k, &eta) in self.etas.iter().enumerate() {
            let colour = crate::inplane::series_colour(k, self.etas.len());
            let at = |f: fn(f32, f32) -> f32| {
                angles
                    .iter()
                    .map(move |&a| (a, f64::from(f(eta, (a as f32).to_radians().cos()))))
                    .collect::<Vec<_>>()
            };
            chart
                .draw_series(LineSeries::new(at(fr_exact), colour.stroke_width(2)))
                .map_err(PlotError::draw)?
                .label(format!("η = {eta}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(DashedLineSeries::new(
                    at(fr_schlick),
                    6,
                    4,
                    colour.stroke_width(1),
                ))
                .map_err(PlotError::draw)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(text(pfs * 0.8))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(PlotError::draw)?;
        // Exit transmittance against phi_o for several theta_o, at the middle index.
        let eta = self.etas[self.etas.len() / 2];
        let mut chart = ChartBuilder::on(&panels[1])
            .caption(
                format!("exit: 1 - F_r(η'(θo), cos φo), η = {eta}"),
                text(pfs),
            )
            .margin(6)
            .x_label_area_size((2.2 * pfs) as u32)
            .y_label_area_size((3.0 * pfs) as u32)
            .build_cartesian_2d(0.0f64..90.0f64, 0.0f64..1.0f64)
            .map_err(PlotError::draw)?;
        chart
            .configure_mesh()
            .x_desc("φo (deg)")
            .y_desc("transmittance (1)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style(text(pfs * 0.85))
            .axis_desc_style(text(pfs * 0.9))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(PlotError::draw)?;
        for (k, &t) in self.theta_o.iter().enumerate() {
            let colour = crate::inplane::series_colour(k, self.theta_o.len());
            chart
                .draw_series(LineSeries::new(
                    angles
                        .iter()
                        .map(|&p| (p, f64::from(exit_transmittance(eta, t, p as f32)))),
                    colour.stroke_width(2),
                ))
                .map_err(PlotError::draw)?
                .label(format!("θo = {t}°"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font(text(pfs * 0.8))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(PlotError::draw)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_add_up_to_f() {
        for key in weft_bsdf::PRESET_KEYS {
            let f = Fabric::preset(key).unwrap();
            for (ti, phi, to) in [(30.0, 0.0, 20.0), (60.0, 90.0, -40.0), (10.0, 45.0, 70.0)] {
                let (wi, wo) = inplane_directions(ti, phi, to);
                let t = terms(&f, wi, wo, Channel::Green);
                let sum: f64 = t[..5].iter().sum();
                assert!((sum - t[5]).abs() <= 1e-5 * t[5].max(1e-3), "{key}: {t:?}");
            }
        }
    }

    #[test]
    fn exit_transmittance_is_the_normal_incidence_value_head_on() {
        // theta_o = 0: eta' = eta; phi_o = 0: normal incidence, 1 - ((eta-1)/(eta+1))^2.
        let eta = 1.5f32;
        let want = 1.0 - ((eta - 1.0) / (eta + 1.0)).powi(2);
        assert!((exit_transmittance(eta, 0.0, 0.0) - want).abs() < 1e-6);
        // Grazing exit along the thread: nothing leaves.
        assert_eq!(exit_transmittance(eta, 90.0, 0.0), 0.0);
        assert!(exit_transmittance(eta, 0.0, 90.0) < 1e-6);
    }
}
