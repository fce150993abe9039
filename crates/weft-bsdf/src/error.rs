//! Errors raised when a fabric's parameters are invalid.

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
