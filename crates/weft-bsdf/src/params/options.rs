//! The evaluation options of a fabric and their names, the ones fabric files and the
//! command line use: [`FromStr`] and [`Display`](fmt::Display) read and write them, and
//! with the `clap` feature the options are `clap::ValueEnum`s with the same names and
//! the command line's help texts.

use crate::error::ParseOptionError;
use std::fmt;
use std::str::FromStr;

/// How the average over a tangent curve is computed (spec section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Quadrature {
    /// Per-segment midpoint rule; flat segments get one node, sloped ones `n` nodes.
    #[default]
    Midpoint,
    /// The control points themselves with equal weights, segment lengths ignored.
    ControlPoints,
}

impl Quadrature {
    /// Every rule, in the order of the variants.
    pub const ALL: [Quadrature; 2] = [Quadrature::Midpoint, Quadrature::ControlPoints];

    /// The names of [`Quadrature::ALL`], in the same order.
    pub const NAMES: [&'static str; 2] = [
        Quadrature::Midpoint.name(),
        Quadrature::ControlPoints.name(),
    ];

    /// The rule's name in fabric files and on the command line: `midpoint` or
    /// `control-points`.
    pub const fn name(self) -> &'static str {
        match self {
            Quadrature::Midpoint => "midpoint",
            Quadrature::ControlPoints => "control-points",
        }
    }

    /// The one-line description the command line shows with the name.
    pub const fn help(self) -> &'static str {
        match self {
            Quadrature::Midpoint => "Per-segment midpoint rule (the default of spec section 3)",
            Quadrature::ControlPoints => {
                "The control points themselves, equal weights, lengths ignored"
            }
        }
    }
}

/// Which Fresnel reflectance every `F_r` of spec section 2.1 uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FresnelMode {
    /// Exact unpolarised dielectric Fresnel reflectance.
    #[default]
    Exact,
    /// Schlick's approximation `F0 + (1 - F0)(1 - c)^5`.
    Schlick,
}

impl FresnelMode {
    /// Every mode, in the order of the variants.
    pub const ALL: [FresnelMode; 2] = [FresnelMode::Exact, FresnelMode::Schlick];

    /// The names of [`FresnelMode::ALL`], in the same order.
    pub const NAMES: [&'static str; 2] = [FresnelMode::Exact.name(), FresnelMode::Schlick.name()];

    /// The mode's name in fabric files and on the command line: `exact` or `schlick`.
    pub const fn name(self) -> &'static str {
        match self {
            FresnelMode::Exact => "exact",
            FresnelMode::Schlick => "schlick",
        }
    }

    /// The one-line description the command line shows with the name.
    pub const fn help(self) -> &'static str {
        match self {
            FresnelMode::Exact => "Exact unpolarised dielectric Fresnel reflectance",
            FresnelMode::Schlick => "Schlick's approximation",
        }
    }
}

/// `Display`, `FromStr` and (with the `clap` feature) `clap::ValueEnum` from the `ALL`,
/// `NAMES`, `name` and `help` of an option; `$option` names it in errors.
macro_rules! named_option {
    ($ty:ident, $option:literal) => {
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = ParseOptionError;

            /// The option of this name (exactly, case included).
            fn from_str(s: &str) -> Result<$ty, ParseOptionError> {
                $ty::ALL
                    .into_iter()
                    .find(|v| v.name() == s)
                    .ok_or_else(|| ParseOptionError {
                        option: $option,
                        name: s.to_owned(),
                        expected: &$ty::NAMES,
                    })
            }
        }

        #[cfg(feature = "clap")]
        impl clap::ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                &$ty::ALL
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.name()).help(self.help()))
            }
        }
    };
}

named_option!(Quadrature, "quadrature");
named_option!(FresnelMode, "fresnel");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_valid_ones() {
        for q in Quadrature::ALL {
            assert_eq!(q.to_string().parse::<Quadrature>(), Ok(q));
        }
        for f in FresnelMode::ALL {
            assert_eq!(f.to_string().parse::<FresnelMode>(), Ok(f));
        }
        assert_eq!(Quadrature::NAMES, ["midpoint", "control-points"]);
        assert_eq!(FresnelMode::NAMES, ["exact", "schlick"]);
        let err = "Exact".parse::<FresnelMode>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown fresnel 'Exact'; expected one of: exact, schlick"
        );
        assert_eq!(err.expected, FresnelMode::NAMES);
    }

    /// clap takes the names, the help texts and the order of the variants from `ALL`,
    /// `name` and `help`, and parses as `FromStr` does.
    #[cfg(feature = "clap")]
    #[test]
    fn value_enums_are_the_names_and_help_texts() {
        use clap::ValueEnum;
        for q in Quadrature::value_variants() {
            let v = q.to_possible_value().unwrap();
            assert_eq!(v.get_name(), q.name());
            assert_eq!(
                v.get_help().map(|h| h.to_string()),
                Some(q.help().to_owned())
            );
            assert_eq!(<Quadrature as ValueEnum>::from_str(q.name(), false), Ok(*q));
        }
        for f in FresnelMode::value_variants() {
            let v = f.to_possible_value().unwrap();
            assert_eq!(v.get_name(), f.name());
            assert_eq!(
                v.get_help().map(|h| h.to_string()),
                Some(f.help().to_owned())
            );
            assert_eq!(
                <FresnelMode as ValueEnum>::from_str(f.name(), false),
                Ok(*f)
            );
        }
        assert_eq!(Quadrature::value_variants(), &Quadrature::ALL);
        assert_eq!(FresnelMode::value_variants(), &FresnelMode::ALL);
    }
}
