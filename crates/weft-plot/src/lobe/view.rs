//! What a lobe image shows: the fixed direction, the projection of the hemisphere onto a
//! disc, the channel and the scale, and directions given by angles or components.

use crate::PlotError;
use std::f64::consts::FRAC_PI_2;
use weft_bsdf::{Fabric, Rgb, Vec3};

/// Which direction is held fixed; the image shows F as a function of the other one.
///
/// F(wi, wo) is not reciprocal, so the two views differ:
/// - `Wi` (the default of `weft plot lobe`): the light is fixed and the image is over the
///   viewing direction `wo`. This is what a viewer walking around a lit swatch sees: where
///   the highlight is and how it spreads.
/// - `Wo`: the viewer is fixed and the image is over the light direction `wi`. Its
///   integral over the hemisphere is the directional albedo `rho(wo)` (spec section 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fixed {
    /// A fixed incident direction; the image is over `wo`.
    Wi(Vec3),
    /// A fixed outgoing direction; the image is over `wi`.
    Wo(Vec3),
}

impl Fixed {
    pub(crate) fn direction(&self) -> Vec3 {
        match *self {
            Fixed::Wi(w) | Fixed::Wo(w) => w,
        }
    }

    pub(crate) fn eval(&self, fabric: &Fabric, free: Vec3) -> Rgb {
        match *self {
            Fixed::Wi(wi) => fabric.eval(wi, free),
            Fixed::Wo(wo) => fabric.eval(free, wo),
        }
    }
}

/// How the hemisphere is mapped onto the unit disc. Both put the normal at the centre,
/// the warp `+u` to the right and the weft `+v` up, and the horizon on the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    /// Lambert's azimuthal equal-area projection, `r = sqrt(1 - cos(theta))`: every pixel
    /// covers the same solid angle, so the image's mean is the integral over 2 pi.
    #[default]
    EqualArea,
    /// The polar (azimuthal equidistant) projection, `r = theta / 90 degrees`.
    Polar,
}

impl Projection {
    /// The disc radius of polar angle `theta` (radians).
    pub fn radius(self, theta: f64) -> f64 {
        match self {
            Projection::EqualArea => (1.0 - theta.cos()).max(0.0).sqrt(),
            Projection::Polar => theta / FRAC_PI_2,
        }
    }

    /// The direction at disc point `(x, y)` with `x^2 + y^2 <= 1`, and the solid angle per
    /// unit disc area there (sr per unit area).
    pub fn direction(self, x: f64, y: f64) -> (Vec3, f64) {
        let r = (x * x + y * y).sqrt();
        let (sin_t, cos_t, density) = match self {
            Projection::EqualArea => {
                // cos(theta) = 1 - r^2, so d(cos theta) d(phi) = 2 r dr dphi = 2 dA.
                let cos_t = 1.0 - r * r;
                (r * (2.0 - r * r).max(0.0).sqrt(), cos_t, 2.0)
            }
            Projection::Polar => {
                let theta = r * FRAC_PI_2;
                // sin(theta) dtheta dphi = sin(theta) (pi/2) / r  r dr dphi.
                let density = if r > 0.0 {
                    theta.sin() * FRAC_PI_2 / r
                } else {
                    FRAC_PI_2 * FRAC_PI_2
                };
                (theta.sin(), theta.cos(), density)
            }
        };
        let (cx, cy) = if r > 0.0 { (x / r, y / r) } else { (1.0, 0.0) };
        let w = Vec3::new(
            (sin_t * cx) as f32,
            (sin_t * cy) as f32,
            cos_t.max(0.0) as f32,
        );
        (w.normalize(), density)
    }
}

/// Which number of the RGB value an image shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Channel {
    /// Rec. 709 luminance `0.2126 r + 0.7152 g + 0.0722 b`.
    #[default]
    Luminance,
    /// The red channel.
    Red,
    /// The green channel.
    Green,
    /// The blue channel.
    Blue,
}

impl Channel {
    /// The channel's value of `v`.
    pub fn of(self, v: Rgb) -> f64 {
        let v = v.as_dvec3();
        match self {
            Channel::Luminance => 0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z,
            Channel::Red => v.x,
            Channel::Green => v.y,
            Channel::Blue => v.z,
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            Channel::Luminance => "luminance",
            Channel::Red => "red",
            Channel::Green => "green",
            Channel::Blue => "blue",
        }
    }
}

/// The colour scale of an image.
///
/// Log is the default: the 1/Q factor of spec section 4 makes F many times larger at
/// grazing views than elsewhere, and a linear scale shows little but that rim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear from 0 to the maximum.
    Linear,
    /// Logarithmic over three decades below the maximum.
    #[default]
    Log,
}

/// A unit direction from polar angle `theta` in [0, 90] and azimuth `phi` (from the warp
/// towards the weft), both in degrees.
pub fn direction_from_angles(theta: f64, phi: f64) -> Result<Vec3, PlotError> {
    if !(theta.is_finite() && (0.0..=90.0).contains(&theta)) {
        return Err(PlotError::invalid(
            "theta",
            format!("polar angle {theta} is outside [0, 90] degrees"),
        ));
    }
    if !phi.is_finite() {
        return Err(PlotError::invalid(
            "phi",
            format!("azimuth {phi} is not finite"),
        ));
    }
    let (t, p) = (theta.to_radians(), phi.to_radians());
    Ok(Vec3::new(
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos().max(0.0) as f32,
    )
    .normalize())
}

/// Parses a direction `x,y,z` in the local frame (u, v, n); normalised, upper hemisphere.
pub fn parse_direction(option: &str, textual: &str) -> Result<Vec3, PlotError> {
    let bad = |why: &str| {
        PlotError::invalid(
            option,
            format!(
                "expected a direction x,y,z with z >= 0, e.g. 0.5,0,0.866; got '{textual}' ({why})"
            ),
        )
    };
    let parts: Vec<&str> = textual.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad("not three numbers"));
    }
    let mut c = [0.0f64; 3];
    for (k, p) in parts.iter().enumerate() {
        c[k] = p.parse().map_err(|_| bad("not a number"))?;
        if !c[k].is_finite() {
            return Err(bad("not finite"));
        }
    }
    let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    if len < 1e-9 {
        return Err(bad("zero length"));
    }
    if c[2] < 0.0 {
        return Err(bad("below the surface: the cloth reflects only"));
    }
    Ok(Vec3::new(
        (c[0] / len) as f32,
        (c[1] / len) as f32,
        (c[2] / len) as f32,
    )
    .normalize())
}
