//! The microcylinder cloth BSDF.
