//! Extra image channels (Mitsuba 3's AOVs and moments): what each sample adds to the film
//! beside its radiance, named as Mitsuba's `aov` and `moment` integrators name them.
//!
//! A render asks for a list of [`ChannelGroup`]s; each gives one to four channels named
//! `<name>.<component>` (`nn.X`, `image.R`, `m2_image.Y`). Every channel of a pixel is the
//! filter-weighted mean of its samples' values, with the very weights of the radiance, as
//! Mitsuba's film develops its AOVs. A render without groups stores nothing more.

use std::fmt;

/// A first-hit quantity of the camera ray (an `aov` type weft computes as Mitsuba does).
/// A ray that hits nothing gives zeros, as in Mitsuba.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AovKind {
    /// The material's diffuse reflectance (`albedo`: weft's albedo of the material seen
    /// from the camera, which is the reflectance for `diffuse`).
    Albedo,
    /// The distance along the camera ray from where Mitsuba's camera starts it: the pinhole
    /// (or the lens point) of a perspective camera, the near plane of an orthographic one.
    Depth,
    /// The world-space hit point.
    Position,
    /// The texture coordinates in Mitsuba's convention, v down the image: (u, 1 - v) of
    /// weft's, whose v runs up.
    Uv,
    /// The geometric normal (from the winding; not turned towards the ray).
    GeoNormal,
    /// The shading normal of the shape (interpolated vertex normals; before normal or bump
    /// maps, as Mitsuba's `sh_frame`).
    ShNormal,
}

impl AovKind {
    /// Every kind with its name in Mitsuba's `aovs` string.
    pub const ALL: &'static [(AovKind, &'static str)] = &[
        (AovKind::Albedo, "albedo"),
        (AovKind::Depth, "depth"),
        (AovKind::Position, "position"),
        (AovKind::Uv, "uv"),
        (AovKind::GeoNormal, "geo_normal"),
        (AovKind::ShNormal, "sh_normal"),
    ];

    /// Mitsuba's types that weft does not compute, with why.
    pub const REFUSED: &'static [(&'static str, &'static str)] = &[
        (
            "dp_du",
            "weft's shapes are triangle meshes, so the derivatives of analytic shapes differ",
        ),
        (
            "dp_dv",
            "weft's shapes are triangle meshes, so the derivatives of analytic shapes differ",
        ),
        ("duv_dx", "weft traces no ray differentials for AOVs"),
        ("duv_dy", "weft traces no ray differentials for AOVs"),
        (
            "prim_index",
            "weft's primitives are its own triangles, not Mitsuba's",
        ),
        ("shape_index", "Mitsuba's value is a pointer's bits"),
        ("boundary_test", "weft has no boundary test"),
    ];

    /// The kind named `name` in an `aovs` string.
    pub fn from_name(name: &str) -> Option<AovKind> {
        AovKind::ALL
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(k, _)| *k)
    }

    /// The name in an `aovs` string.
    pub fn name(self) -> &'static str {
        AovKind::ALL
            .iter()
            .find(|(k, _)| *k == self)
            .map(|(_, n)| *n)
            .expect("every kind is listed")
    }
}

/// Where a group's values come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelSource {
    /// The integrator's radiance and coverage (`.R .G .B .A`): A is 1 where the camera ray
    /// hits a surface or sees a visible environment, as Mitsuba's path tracer says.
    Rgba,
    /// A first-hit quantity.
    Aov(AovKind),
    /// The radiance as CIE XYZ (`.X .Y .Z`, by Mitsuba's sRGB-to-XYZ matrix).
    Xyz,
}

/// One group of channels: `name.component` for each component of its source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelGroup {
    /// The prefix before the component's letter.
    pub name: String,
    /// What it holds.
    pub source: ChannelSource,
    /// Each sample adds the square of its value (a `moment`'s second moment, `m2_...`).
    pub squared: bool,
}

impl ChannelGroup {
    /// The component letters after the name.
    pub fn components(&self) -> &'static [&'static str] {
        match self.source {
            ChannelSource::Rgba => &["R", "G", "B", "A"],
            ChannelSource::Xyz => &["X", "Y", "Z"],
            ChannelSource::Aov(k) => match k {
                AovKind::Albedo => &["R", "G", "B"],
                AovKind::Depth => &["T"],
                AovKind::Uv => &["U", "V"],
                AovKind::Position | AovKind::GeoNormal | AovKind::ShNormal => &["X", "Y", "Z"],
            },
        }
    }

    /// Whether its values need the camera ray's first hit.
    pub(crate) fn needs_hit(&self) -> bool {
        !matches!(self.source, ChannelSource::Xyz)
    }
}

impl fmt::Display for ChannelGroup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = self.components();
        write!(f, "{}.{}", self.name, c.join("/"))
    }
}

/// The channel names of `groups` in order: `name.component` for each.
pub fn channel_names(groups: &[ChannelGroup]) -> Vec<String> {
    groups
        .iter()
        .flat_map(|g| g.components().iter().map(|c| format!("{}.{c}", g.name)))
        .collect()
}

/// Mitsuba 3's linear sRGB to CIE XYZ matrix (rows), as its `moment` integrator converts
/// the radiance (`srgb_to_xyz` in `mitsuba/core/spectrum.h`).
pub const SRGB_TO_XYZ: [[f32; 3]; 3] = [
    [0.412453, 0.357580, 0.180423],
    [0.212671, 0.715160, 0.072169],
    [0.019334, 0.119193, 0.950227],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_prefix_and_the_component() {
        let g = |name: &str, source, squared| ChannelGroup {
            name: name.into(),
            source,
            squared,
        };
        let groups = [
            g("image", ChannelSource::Rgba, false),
            g("dd.y", ChannelSource::Aov(AovKind::Depth), false),
            g("m2_uv", ChannelSource::Aov(AovKind::Uv), true),
        ];
        assert_eq!(
            channel_names(&groups),
            [
                "image.R", "image.G", "image.B", "image.A", "dd.y.T", "m2_uv.U", "m2_uv.V"
            ]
        );
        for &(k, n) in AovKind::ALL {
            assert_eq!(AovKind::from_name(n), Some(k));
            assert_eq!(k.name(), n);
        }
        assert_eq!(AovKind::from_name("prim_index"), None);
    }

    #[test]
    fn the_y_row_sums_to_one() {
        // A grey radiance v has Y = v: the luminance row of the matrix sums to 1.
        let y: f32 = SRGB_TO_XYZ[1].iter().sum();
        assert!((y - 1.0).abs() < 1e-6);
    }
}
