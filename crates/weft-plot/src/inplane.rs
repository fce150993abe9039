//! In-plane slices: F (or f) against the outgoing polar angle in the plane of incidence.

use crate::canvas::{font_px, safe_range, text};
use crate::{Plot, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use weft_bsdf::{Fabric, Rgb, Vec3};

/// The pair of directions at incident polar angle `theta_i`, azimuth `phi` (from the warp
/// `u` towards the weft `v`) and signed outgoing polar angle `theta_o` in the plane of
/// incidence, all in degrees.
///
/// `theta_o > 0` is the forward side, across the normal from the light: `theta_o =
/// theta_i` is the mirror direction. `theta_o < 0` is the back side, towards the light.
pub fn inplane_directions(theta_i: f32, phi: f32, theta_o: f32) -> (Vec3, Vec3) {
    let (ti, ph, to) = (
        f64::from(theta_i).to_radians(),
        f64::from(phi).to_radians(),
        f64::from(theta_o).to_radians(),
    );
    let dir = |s: f64, c: f64| {
        Vec3::new(
            (s * ph.cos()) as f32,
            (s * ph.sin()) as f32,
            c.max(0.0) as f32,
        )
        .normalize()
    };
    (dir(ti.sin(), ti.cos()), dir(-to.sin(), to.cos()))
}

/// One curve of an in-plane plot.
#[derive(Debug, Clone, PartialEq)]
pub struct InplaneCurve {
    /// Incident polar angle, degrees.
    pub theta_i: f32,
    /// Azimuth of the plane of incidence from the warp, degrees.
    pub phi: f32,
    /// Signed outgoing polar angles, degrees, from -90 to 90 (see [`inplane_directions`]).
    pub theta_o: Vec<f32>,
    /// F (or f) at each `theta_o`, 1/sr.
    pub value: Vec<Rgb>,
}

/// The in-plane plot: one panel per RGB channel (rows) and incidence azimuth (columns),
/// one curve per incident polar angle.
#[derive(Debug, Clone)]
pub struct Inplane<'a> {
    /// The fabric.
    pub fabric: &'a Fabric,
    /// Its name, for the title.
    pub name: String,
    /// Incident polar angles, degrees, each in [0, 90] (below 90 with `conventional`).
    pub theta_i: Vec<f32>,
    /// Azimuths of the plane of incidence relative to the warp, degrees.
    pub azimuths: Vec<f32>,
    /// Plot the conventional f = F / cos(theta_i) instead of the projected F.
    pub conventional: bool,
    /// Number of outgoing angles from -90 to 90 degrees, at least 2.
    pub samples: u32,
}

impl<'a> Inplane<'a> {
    /// The default plot: incidence at 0, 30, 60 and 75 degrees, azimuths 0, 45 and 90, F.
    pub fn new(fabric: &'a Fabric, name: impl Into<String>) -> Inplane<'a> {
        Inplane {
            fabric,
            name: name.into(),
            theta_i: vec![0.0, 30.0, 60.0, 75.0],
            azimuths: vec![0.0, 45.0, 90.0],
            conventional: false,
            samples: 361,
        }
    }

    /// Checks the options.
    pub fn validate(&self) -> Result<(), PlotError> {
        if self.theta_i.is_empty() || self.theta_i.len() > 12 {
            return Err(PlotError::invalid(
                "theta-i",
                format!(
                    "expected 1 to 12 incident angles, got {}",
                    self.theta_i.len()
                ),
            ));
        }
        for &t in &self.theta_i {
            let below_top = if self.conventional {
                t < 90.0
            } else {
                t <= 90.0
            };
            if !(t.is_finite() && t >= 0.0 && below_top) {
                let range = if self.conventional {
                    "[0, 90) (f = F / cos(theta_i) is unbounded at 90)"
                } else {
                    "[0, 90]"
                };
                return Err(PlotError::invalid(
                    "theta-i",
                    format!("incident angle {t} is outside {range} degrees"),
                ));
            }
        }
        if self.azimuths.is_empty() || self.azimuths.len() > 8 {
            return Err(PlotError::invalid(
                "azimuths",
                format!("expected 1 to 8 azimuths, got {}", self.azimuths.len()),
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

    /// The curves, azimuth-major: `curves[a][k]` is azimuth `a`, incident angle `k`.
    pub fn curves(&self) -> Result<Vec<Vec<InplaneCurve>>, PlotError> {
        self.validate()?;
        let n = self.samples;
        let theta_o: Vec<f32> = (0..n)
            .map(|k| -90.0 + 180.0 * k as f32 / (n - 1) as f32)
            .collect();
        Ok(self
            .azimuths
            .iter()
            .map(|&phi| {
                self.theta_i
                    .iter()
                    .map(|&ti| {
                        let value = theta_o
                            .iter()
                            .map(|&to| {
                                let (wi, wo) = inplane_directions(ti, phi, to);
                                if self.conventional {
                                    self.fabric.eval_conventional(wi, wo)
                                } else {
                                    self.fabric.eval(wi, wo)
                                }
                            })
                            .collect();
                        InplaneCurve {
                            theta_i: ti,
                            phi,
                            theta_o: theta_o.clone(),
                            value,
                        }
                    })
                    .collect()
            })
            .collect())
    }
}

/// Colour of the `k`-th of `n` curves: the sequential map without its pale yellow end.
pub(crate) fn series_colour(k: usize, n: usize) -> RGBColor {
    let t = if n > 1 {
        0.85 * k as f64 / (n - 1) as f64
    } else {
        0.0
    };
    crate::sequential(t)
}

const CHANNELS: [(&str, RGBColor); 3] = [
    ("red", RGBColor(200, 30, 30)),
    ("green", RGBColor(20, 140, 40)),
    ("blue", RGBColor(30, 60, 200)),
];

impl Plot for Inplane<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let curves = self.curves()?;
        let (w, h) = area.dim_in_pixel();
        let fs = font_px(w, h, 0.028);
        let quantity = if self.conventional { "f" } else { "F" };
        let title_h = (2.6 * fs) as u32;
        let (title, body) = area.split_vertically(title_h);
        title
            .draw_text(
                &format!(
                    "{}: {quantity} in the plane of incidence (θo > 0: forward, mirror direction at θo = θi)",
                    self.name
                ),
                &text(fs),
                (6, (0.2 * fs) as i32),
            )
            .map_err(PlotError::draw)?;
        // The legend: one coloured entry per incident angle.
        let mut x = 6;
        let legend_y = (1.4 * fs) as i32;
        for (k, ti) in self.theta_i.iter().enumerate() {
            let label = format!("θi = {ti}°");
            let colour = series_colour(k, self.theta_i.len());
            let style = text(fs * 0.9).color(&colour);
            title
                .draw_text(&label, &style, (x, legend_y))
                .map_err(PlotError::draw)?;
            let (lw, _) = title
                .estimate_text_size(&label, &style)
                .map_err(PlotError::draw)?;
            x += lw as i32 + (fs as i32);
        }

        let panels = body.split_evenly((3, self.azimuths.len()));
        for (c, (cname, ccolour)) in CHANNELS.iter().enumerate() {
            let channel = |v: &Rgb| f64::from(v[c]);
            let top = curves
                .iter()
                .flatten()
                .flat_map(|cv| cv.value.iter().map(channel))
                .fold(0.0f64, f64::max);
            let (y0, y1) = safe_range(0.0, top * 1.05);
            for (a, azimuth_curves) in curves.iter().enumerate() {
                let panel = &panels[c * self.azimuths.len() + a];
                let (pw, ph) = panel.dim_in_pixel();
                let pfs = font_px(pw, ph, 0.07);
                let mut chart = ChartBuilder::on(panel)
                    .caption(
                        format!("{cname}, φ = {}°", self.azimuths[a]),
                        text(pfs).color(ccolour),
                    )
                    .margin(4)
                    .x_label_area_size((2.2 * pfs) as u32)
                    .y_label_area_size((3.6 * pfs) as u32)
                    .build_cartesian_2d(-90.0f64..90.0f64, y0..y1)
                    .map_err(PlotError::draw)?;
                chart
                    .configure_mesh()
                    .x_desc("θo (deg)")
                    .x_label_formatter(&|v| format!("{v:.0}"))
                    .y_desc(format!("{quantity} (1/sr)"))
                    .x_labels(7)
                    .y_labels(5)
                    .label_style(text(pfs * 0.85))
                    .axis_desc_style(text(pfs * 0.9))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(PlotError::draw)?;
                for (k, curve) in azimuth_curves.iter().enumerate() {
                    let colour = series_colour(k, self.theta_i.len());
                    chart
                        .draw_series(LineSeries::new(
                            curve
                                .theta_o
                                .iter()
                                .zip(&curve.value)
                                .map(|(&t, v)| (f64::from(t), channel(v))),
                            colour.stroke_width(2),
                        ))
                        .map_err(PlotError::draw)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_are_in_the_plane_of_incidence() {
        let (wi, wo) = inplane_directions(30.0, 90.0, 30.0);
        // Plane of incidence at 90 degrees: the (v, n) plane.
        assert!(wi.x.abs() < 1e-6 && wo.x.abs() < 1e-6);
        // theta_o = theta_i is the mirror direction.
        assert!((wo - Vec3::new(-wi.x, -wi.y, wi.z)).length() < 1e-6);
        assert!((wi.z - 30f32.to_radians().cos()).abs() < 1e-6);
        // Negative theta_o lies on the light's side.
        let (wi, wo) = inplane_directions(45.0, 0.0, -20.0);
        assert!(wi.x > 0.0 && wo.x > 0.0);
    }

    #[test]
    fn rejects_bad_angles() {
        let f = Fabric::preset("linen-plain").unwrap();
        let mut p = Inplane::new(&f, "linen");
        p.theta_i = vec![95.0];
        assert!(p.validate().is_err());
        p.theta_i = vec![90.0];
        assert!(p.validate().is_ok());
        p.conventional = true;
        assert!(p.validate().is_err());
        p.theta_i = vec![];
        assert!(p.validate().is_err());
    }
}
