//! Lobe images: F over a whole hemisphere with one direction held fixed.

mod image;
mod view;

pub use image::LobeImage;
pub use view::{Channel, Fixed, Projection, Scale, direction_from_angles, parse_direction};

use crate::canvas::{font_px, text};
use crate::{Plot, PlotError};
use image::{check_resolution, short_number};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use weft_bsdf::{Fabric, Vec3};

/// The lobe plot: one image, two side by side (`compare`), or their difference.
#[derive(Debug, Clone)]
pub struct Lobe<'a> {
    /// The fabric and its name.
    pub fabric: (&'a Fabric, String),
    /// A second fabric to show beside the first, or subtracted from it.
    pub compare: Option<(&'a Fabric, String)>,
    /// Show `fabric - compare` instead of the two side by side.
    pub difference: bool,
    /// The fixed direction.
    pub fixed: Fixed,
    /// The projection.
    pub projection: Projection,
    /// Cells across each image.
    pub resolution: u32,
    /// The channel shown.
    pub channel: Channel,
    /// The colour scale.
    pub scale: Scale,
    /// The top of the colour scale; `None` uses the images' maximum.
    pub max: Option<f64>,
}

impl<'a> Lobe<'a> {
    /// A lobe plot of one fabric with the defaults: equal-area, 128 cells, luminance, log.
    pub fn new(fabric: &'a Fabric, name: impl Into<String>, fixed: Fixed) -> Lobe<'a> {
        Lobe {
            fabric: (fabric, name.into()),
            compare: None,
            difference: false,
            fixed,
            projection: Projection::EqualArea,
            resolution: 128,
            channel: Channel::Luminance,
            scale: Scale::Log,
            max: None,
        }
    }

    /// Checks the options that [`LobeImage::compute`] does not.
    pub fn validate(&self) -> Result<(), PlotError> {
        check_resolution(self.resolution)?;
        if self.difference && self.compare.is_none() {
            return Err(PlotError::invalid(
                "difference",
                "a difference image needs a second fabric (compare)",
            ));
        }
        if self.difference && self.scale == Scale::Log {
            return Err(PlotError::invalid(
                "scale",
                "a difference image has negative values: use the linear scale",
            ));
        }
        if let Some(m) = self.max {
            if !(m.is_finite() && m > 0.0) {
                return Err(PlotError::invalid(
                    "max",
                    format!("expected a positive top of the colour scale, got {m}"),
                ));
            }
        }
        Ok(())
    }

    /// The two title lines: the fabrics, then the view.
    fn title(&self) -> [String; 2] {
        let d = self.fixed.direction();
        let theta = f64::from(d.z).clamp(-1.0, 1.0).acos().to_degrees();
        let phi = f64::from(d.y).atan2(f64::from(d.x)).to_degrees();
        let (what, fixed) = match self.fixed {
            Fixed::Wi(_) => ("F(wi, wo) over wo", "wi"),
            Fixed::Wo(_) => ("F(wi, wo) over wi", "wo"),
        };
        let names = match (&self.compare, self.difference) {
            (None, _) => self.fabric.1.clone(),
            (Some((_, b)), false) => format!("{} (left) and {b} (right)", self.fabric.1),
            (Some((_, b)), true) => format!("{} minus {b}", self.fabric.1),
        };
        let view = format!(
            "{what}, {fixed} at θ = {theta:.0}°, φ = {phi:.0}° (x: fixed {fixed}, o: its mirror); {}, {}{}",
            match self.projection {
                Projection::EqualArea => "equal-area",
                Projection::Polar => "polar",
            },
            self.channel.name(),
            match (self.scale, self.difference) {
                (Scale::Log, false) => ", log scale",
                _ => "",
            }
        );
        [names, view]
    }
}

impl Plot for Lobe<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let first =
            LobeImage::compute(self.fabric.0, self.fixed, self.projection, self.resolution)?;
        let second = match &self.compare {
            Some((f, _)) => Some(LobeImage::compute(
                f,
                self.fixed,
                self.projection,
                self.resolution,
            )?),
            None => None,
        };
        let (w, h) = area.dim_in_pixel();
        let fs = font_px(w, h, 0.032);
        let (title, body) = area.split_vertically((2.9 * fs) as u32);
        let [names, view] = self.title();
        title
            .draw_text(&names, &text(fs), (6, (0.3 * fs) as i32))
            .map_err(PlotError::draw)?;
        title
            .draw_text(&view, &text(fs * 0.75), (6, (1.6 * fs) as i32))
            .map_err(PlotError::draw)?;
        let bar_w = (w / 5).clamp(60, 200);
        let (images, bar) = body.split_horizontally(w.saturating_sub(bar_w));

        // The images to draw, as channel values, and the colour scale.
        let to_channel = |img: &LobeImage| -> Vec<Option<f64>> {
            img.values
                .iter()
                .map(|v| v.map(|v| self.channel.of(v)))
                .collect()
        };
        let quantity = match self.difference {
            true => "ΔF (1/sr)",
            false => "F (1/sr)",
        };
        let (shown, signed): (Vec<Vec<Option<f64>>>, bool) = match (&second, self.difference) {
            (Some(b), true) => {
                let a = to_channel(&first);
                let b = to_channel(b);
                (
                    vec![
                        a.iter()
                            .zip(&b)
                            .map(|(a, b)| a.zip(*b).map(|(a, b)| a - b))
                            .collect(),
                    ],
                    true,
                )
            }
            (Some(b), false) => (vec![to_channel(&first), to_channel(b)], false),
            (None, _) => (vec![to_channel(&first)], false),
        };
        let data_max = shown
            .iter()
            .flatten()
            .flatten()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        let top = self.max.unwrap_or(data_max);
        let top = if top > 0.0 { top } else { 1.0 };
        let bottom = match (signed, self.scale) {
            (true, _) => -top,
            (false, Scale::Linear) => 0.0,
            (false, Scale::Log) => top * 1e-3,
        };
        let colour = |v: f64| -> RGBColor {
            match (signed, self.scale) {
                (true, _) => crate::diverging(v / top),
                (false, Scale::Linear) => crate::sequential(v / top),
                (false, Scale::Log) => {
                    crate::sequential((v.max(bottom) / bottom).log10() / (top / bottom).log10())
                }
            }
        };

        let n = self.resolution;
        let panels = images.split_evenly((1, shown.len()));
        for (img, panel) in shown.iter().zip(&panels) {
            let (pw, ph) = panel.dim_in_pixel();
            let side = pw.min(ph).saturating_sub((2.4 * fs) as u32).max(8);
            let x0 = (pw - side) as i32 / 2;
            let y0 = (ph - side) as i32 / 2;
            let px = |t: f64| (t * f64::from(side)).round() as i32;
            for iy in 0..n {
                for ix in 0..n {
                    if let Some(v) = img[(iy * n + ix) as usize] {
                        let a = (
                            x0 + px(f64::from(ix) / f64::from(n)),
                            y0 + px(f64::from(iy) / f64::from(n)),
                        );
                        let b = (
                            x0 + px(f64::from(ix + 1) / f64::from(n)),
                            y0 + px(f64::from(iy + 1) / f64::from(n)),
                        );
                        panel
                            .draw(&Rectangle::new([a, b], colour(v).filled()))
                            .map_err(PlotError::draw)?;
                    }
                }
            }
            // Disc coordinates to pixels.
            let half = f64::from(side) / 2.0;
            let (cx, cy) = (f64::from(x0) + half, f64::from(y0) + half);
            let to_px = |x: f64, y: f64| {
                (
                    (cx + x * half).round() as i32,
                    (cy - y * half).round() as i32,
                )
            };
            let grey = RGBColor(150, 150, 150);
            // Rings at 30, 60 and 90 degrees from the normal, and the u and v axes.
            for theta in [30.0f64, 60.0, 90.0] {
                let r = self.projection.radius(theta.to_radians());
                let ring: Vec<(i32, i32)> = (0..=96)
                    .map(|k| {
                        let a = 2.0 * PI * f64::from(k) / 96.0;
                        to_px(r * a.cos(), r * a.sin())
                    })
                    .collect();
                panel
                    .draw(&PathElement::new(ring, grey.stroke_width(1)))
                    .map_err(PlotError::draw)?;
                let (lx, ly) = to_px(r * FRAC_1_SQRT_2, r * FRAC_1_SQRT_2);
                panel
                    .draw(&Text::new(
                        format!("{theta:.0}°"),
                        (lx + 2, ly - (0.9 * fs) as i32),
                        text(fs * 0.7).color(&grey),
                    ))
                    .map_err(PlotError::draw)?;
            }
            for (a, b) in [((-1.0, 0.0), (1.0, 0.0)), ((0.0, -1.0), (0.0, 1.0))] {
                panel
                    .draw(&PathElement::new(
                        vec![to_px(a.0, a.1), to_px(b.0, b.1)],
                        grey.stroke_width(1),
                    ))
                    .map_err(PlotError::draw)?;
            }
            let small = text(fs * 0.75);
            let (ux, uy) = to_px(1.0, 0.0);
            panel
                .draw(&Text::new(
                    "+u warp",
                    (ux - (4.0 * fs) as i32, uy + 2),
                    small.clone(),
                ))
                .map_err(PlotError::draw)?;
            let (vx, vy) = to_px(0.0, 1.0);
            panel
                .draw(&Text::new(
                    "+v weft",
                    (vx + 3, vy - (1.0 * fs) as i32),
                    small.clone(),
                ))
                .map_err(PlotError::draw)?;
            // The fixed direction (a cross) and its mirror image about the normal (a ring).
            let d = self.fixed.direction();
            let mark = |w: Vec3| {
                let theta = f64::from(w.z).clamp(0.0, 1.0).acos();
                let r = self.projection.radius(theta);
                let s = f64::from(w.x).hypot(f64::from(w.y));
                if s > 0.0 {
                    to_px(r * f64::from(w.x) / s, r * f64::from(w.y) / s)
                } else {
                    to_px(0.0, 0.0)
                }
            };
            let k = (0.4 * fs).max(3.0) as i32;
            let (fx, fy) = mark(d);
            for (a, b) in [((-k, -k), (k, k)), ((-k, k), (k, -k))] {
                panel
                    .draw(&PathElement::new(
                        vec![(fx + a.0, fy + a.1), (fx + b.0, fy + b.1)],
                        WHITE.stroke_width(2),
                    ))
                    .map_err(PlotError::draw)?;
            }
            let (mx, my) = mark(Vec3::new(-d.x, -d.y, d.z));
            panel
                .draw(&Circle::new((mx, my), k, WHITE.stroke_width(2)))
                .map_err(PlotError::draw)?;
        }

        // The colour bar: a strip with tick labels to its right and the quantity above.
        let (bw, bh) = bar.dim_in_pixel();
        let strip = (bw / 5).clamp(10, 28) as i32;
        let (top_px, bottom_px) = ((2.2 * fs) as i32, bh as i32 - (1.2 * fs) as i32);
        let left = (bw / 10) as i32;
        bar.draw_text(quantity, &text(fs * 0.8), (left, (0.6 * fs) as i32))
            .map_err(PlotError::draw)?;
        // Position along the strip of value v, 0 at the bottom and 1 at the top.
        let place = |v: f64| -> f64 {
            match (signed, self.scale) {
                (false, Scale::Log) => (v / bottom).log10() / (top / bottom).log10(),
                _ => (v - bottom) / (top - bottom),
            }
        };
        let y_of = |t: f64| bottom_px - (t * f64::from(bottom_px - top_px)).round() as i32;
        let steps = 128;
        for k in 0..steps {
            let (t0, t1) = (
                f64::from(k) / f64::from(steps),
                f64::from(k + 1) / f64::from(steps),
            );
            let v = match (signed, self.scale) {
                (false, Scale::Log) => bottom * (top / bottom).powf(t0),
                _ => bottom + (top - bottom) * t0,
            };
            bar.draw(&Rectangle::new(
                [(left, y_of(t1)), (left + strip, y_of(t0))],
                colour(v).filled(),
            ))
            .map_err(PlotError::draw)?;
        }
        bar.draw(&Rectangle::new(
            [(left, top_px), (left + strip, bottom_px)],
            BLACK.stroke_width(1),
        ))
        .map_err(PlotError::draw)?;
        let ticks: Vec<f64> = match (signed, self.scale) {
            (false, Scale::Log) => (0..4).map(|k| bottom * 10f64.powi(k)).collect(),
            _ => (0..5)
                .map(|k| bottom + (top - bottom) * f64::from(k) / 4.0)
                .collect(),
        };
        let label = text(fs * 0.75);
        for v in ticks {
            let y = y_of(place(v));
            bar.draw(&PathElement::new(
                vec![(left + strip, y), (left + strip + 4, y)],
                BLACK.stroke_width(1),
            ))
            .map_err(PlotError::draw)?;
            bar.draw_text(
                &short_number(v),
                &label,
                (left + strip + 7, y - (0.4 * fs) as i32),
            )
            .map_err(PlotError::draw)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projections_cover_the_hemisphere() {
        // The solid angles of all cells add up to 2 pi within the boundary error.
        let f = Fabric::preset("linen-plain").unwrap();
        for p in [Projection::EqualArea, Projection::Polar] {
            let img = LobeImage::compute(&f, Fixed::Wo(Vec3::Z), p, 200).unwrap();
            let mut total = 0.0;
            for iy in 0..200 {
                for ix in 0..200 {
                    total += img.cell_solid_angle(ix, iy);
                }
            }
            assert!((total - 2.0 * PI).abs() < 0.02, "{p:?}: {total}");
        }
    }

    #[test]
    fn projection_maps_radius_to_polar_angle() {
        for p in [Projection::EqualArea, Projection::Polar] {
            for theta in [0.1f64, 0.5, 1.0, 1.5] {
                let r = p.radius(theta);
                let (w, _) = p.direction(0.0, r);
                // At x = 0 the direction lies in the (v, n) plane at the asked angle.
                assert!(w.x.abs() < 1e-6, "{p:?}");
                assert!(
                    (f64::from(w.z).acos() - theta).abs() < 1e-5,
                    "{p:?} {theta}"
                );
                assert!(w.y > 0.0);
            }
        }
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(short_number(0.0), "0");
        assert_eq!(short_number(0.1), "0.1");
        assert_eq!(short_number(0.0123456), "0.0123");
        assert_eq!(short_number(-2.5), "-2.5");
        assert_eq!(short_number(123.456), "123");
        assert_eq!(short_number(1.0e-4), "1.0e-4");
    }

    #[test]
    fn parses_and_rejects_directions() {
        let w = parse_direction("wi", "0, 0, 2").unwrap();
        assert_eq!(w, Vec3::Z);
        for bad in ["1,2", "a,b,c", "0,0,0", "0,0,-1", "1,2,3,4", "nan,0,1"] {
            let e = parse_direction("wi", bad).unwrap_err().to_string();
            assert!(e.starts_with("wi: expected a direction"), "{bad}: {e}");
        }
        assert!(direction_from_angles(91.0, 0.0).is_err());
        let w = direction_from_angles(90.0, 90.0).unwrap();
        assert!(w.x.abs() < 1e-6 && (w.y - 1.0).abs() < 1e-6 && w.z.abs() < 1e-6);
    }
}
