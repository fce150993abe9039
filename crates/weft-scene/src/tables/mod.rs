//! Named material constants that scene files may use instead of numbers.

pub(crate) mod conductor;
pub(crate) mod ior;
