//! Errors raised when a fabric's parameters are invalid, and for an unknown name of an
//! evaluation option.

use thiserror::Error;

/// A fabric parameter that fails validation, or an unknown preset.
///
/// `field` is a dotted path such as `warp.eta` or `weft.lengths[2]`, the same path the
/// fabric file format uses, so a file reader can point at the offending line.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FabricError {
    /// A parameter is out of its valid range.
    #[error("{field}: {problem}")]
    Invalid {
        /// Dotted path of the parameter, e.g. `warp.kd`.
        field: String,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// A preset key that does not exist.
    #[error("unknown preset '{key}'; valid presets are: {}", crate::presets::keys::PRESET_KEYS.join(", "))]
    UnknownPreset {
        /// The key that was asked for.
        key: String,
    },
}

impl FabricError {
    pub(crate) fn invalid(field: impl Into<String>, problem: impl Into<String>) -> Self {
        FabricError::Invalid {
            field: field.into(),
            problem: problem.into(),
        }
    }

    /// The dotted parameter path this error is about, if it is about one.
    pub fn field(&self) -> Option<&str> {
        match self {
            FabricError::Invalid { field, .. } => Some(field),
            FabricError::UnknownPreset { .. } => None,
        }
    }
}

/// A name that is none of an evaluation option's names ([`crate::Quadrature`],
/// [`crate::FresnelMode`]), from their `FromStr`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {option} '{name}'; expected one of: {}", expected.join(", "))]
pub struct ParseOptionError {
    /// The option, as fabric files name it: `quadrature` or `fresnel`.
    pub option: &'static str,
    /// The name that was given.
    pub name: String,
    /// The option's names, in the order of its variants.
    pub expected: &'static [&'static str],
}
