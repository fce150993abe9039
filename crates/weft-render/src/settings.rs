//! How to render: [`RenderSettings`] and the choices in it, [`Output`], [`Strategy`] and
//! [`SamplerKind`].
//!
//! The choices read and print the names the command line uses (`FromStr`, `Display`, and
//! with the `clap` feature `clap::ValueEnum`), so a front end takes them as they are.

use std::fmt;
use std::str::FromStr;

use crate::channels::ChannelGroup;
use crate::film::Filter;

/// Which estimators of direct light the integrator combines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Strategy {
    /// BSDF sampling and light sampling, weighted by the power heuristic.
    #[default]
    Mis,
    /// BSDF sampling only (delta lights are still sampled: nothing else can reach them).
    BsdfOnly,
    /// Light sampling only (emission found by BSDF rays counts only after specular bounces).
    LightOnly,
}

/// Which numbers camera samples draw ([`crate::SampleStream`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SamplerKind {
    /// Each pixel's own Owen-scrambled Sobol sequence, padded over dimensions.
    #[default]
    Sobol,
    /// Independent uniform numbers (PCG32).
    Independent,
}

/// What each pixel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Output {
    /// Radiance.
    #[default]
    Radiance,
    /// The first hit's albedo.
    Albedo,
    /// The first hit's shading normal, mapped from [-1, 1] to [0, 1].
    Normal,
    /// The first hit's thread direction u, mapped from [-1, 1] to [0, 1].
    ThreadDirection,
    /// The first hit's texture coordinates (fractional part) as red and green.
    Uv,
}

/// The names of an enum's values, and one line of help for each, in one table that
/// `FromStr`, `Display` and `clap::ValueEnum` share.
macro_rules! named_values {
    ($ty:ident, $what:literal, [$($variant:ident = $name:literal: $help:literal,)*]) => {
        impl $ty {
            /// Every value, in the order the command line lists them.
            pub const ALL: &'static [$ty] = &[$($ty::$variant,)*];

            /// The value's name on the command line and in files.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)*
                }
            }

            /// One line of help for the command line.
            pub fn help(self) -> &'static str {
                match self {
                    $($ty::$variant => $help,)*
                }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = String;

            fn from_str(s: &str) -> Result<$ty, String> {
                $ty::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| {
                    let names: Vec<&str> = $ty::ALL.iter().map(|v| v.name()).collect();
                    format!(
                        concat!("unknown ", $what, " '{}' (expected {})"),
                        s,
                        names.join(", ")
                    )
                })
            }
        }

        #[cfg(feature = "clap")]
        impl clap::ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                $ty::ALL
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.name()).help(self.help()))
            }
        }
    };
}

named_values!(Output, "output", [
    Radiance = "radiance": "Radiance",
    Albedo = "albedo": "First-hit albedo",
    Normal = "normal": "Shading normals",
    ThreadDirection = "thread": "Thread direction u",
    Uv = "uv": "Texture coordinates",
]);

named_values!(SamplerKind, "sampler", [
    Sobol = "sobol": "Owen-scrambled Sobol sequence per pixel",
    Independent = "independent": "Independent random numbers",
]);

named_values!(Strategy, "strategy", [
    Mis = "mis": "Multiple importance sampling",
    BsdfOnly = "bsdf": "BSDF sampling only",
    LightOnly = "light": "Light sampling only",
]);

/// How to render.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    /// Image size in pixels.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// Scene seed for the random streams.
    pub seed: u64,
    /// Batch of samples: 0 is the plain render; any other value gives samples independent of
    /// it for the same pixels (see [`crate::stream_seed`]).
    pub seed_offset: u64,
    /// Longest path, in bounces (1 = direct light only).
    pub max_depth: u32,
    /// Bounces before Russian roulette starts.
    pub rr_depth: u32,
    /// Direct-light estimator.
    pub strategy: Strategy,
    /// The numbers samples draw.
    pub sampler: SamplerKind,
    /// What to output.
    pub output: Output,
    /// Pixel filter.
    pub filter: Filter,
    /// Worker threads (None: rayon's default).
    pub threads: Option<usize>,
    /// Tile edge in pixels.
    pub tile_size: u32,
    /// Emitters (area lights and environments) give no radiance along camera rays, only
    /// through a bounce, as Mitsuba 3.9's `hide_emitters` (a mirror still shows them).
    pub hide_emitters: bool,
    /// Extra channels each sample adds to (Mitsuba's AOVs and moments); none for a plain
    /// render, which then stores and computes nothing more.
    pub channels: Vec<ChannelGroup>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            resolution: (640, 360),
            spp: 16,
            seed: 0,
            seed_offset: 0,
            max_depth: 8,
            rr_depth: 3,
            strategy: Strategy::Mis,
            sampler: SamplerKind::Sobol,
            output: Output::Radiance,
            filter: Filter::default(),
            threads: None,
            tile_size: 16,
            hide_emitters: false,
            channels: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_read_and_print_the_command_line_names() {
        let names: Vec<String> = Output::ALL.iter().map(|o| o.to_string()).collect();
        assert_eq!(names, ["radiance", "albedo", "normal", "thread", "uv"]);
        let names: Vec<String> = Strategy::ALL.iter().map(|s| s.to_string()).collect();
        assert_eq!(names, ["mis", "bsdf", "light"]);
        for &o in Output::ALL {
            assert_eq!(o.name().parse::<Output>(), Ok(o));
        }
        for &s in Strategy::ALL {
            assert_eq!(s.name().parse::<Strategy>(), Ok(s));
        }
        assert_eq!("thread".parse::<Output>(), Ok(Output::ThreadDirection));
        assert_eq!("bsdf".parse::<Strategy>(), Ok(Strategy::BsdfOnly));
        assert_eq!(
            "Mis".parse::<Strategy>().unwrap_err(),
            "unknown strategy 'Mis' (expected mis, bsdf, light)"
        );
        assert_eq!(
            "depth".parse::<Output>().unwrap_err(),
            "unknown output 'depth' (expected radiance, albedo, normal, thread, uv)"
        );
    }

    #[cfg(feature = "clap")]
    #[test]
    fn clap_takes_the_same_names() {
        use clap::ValueEnum;
        assert_eq!(
            <Output as ValueEnum>::from_str("thread", false),
            Ok(Output::ThreadDirection)
        );
        assert_eq!(
            <Strategy as ValueEnum>::from_str("light", false),
            Ok(Strategy::LightOnly)
        );
        assert!(<Strategy as ValueEnum>::from_str("bsdf-only", false).is_err());
    }
}
