//! Dielectric Fresnel reflectance: weft-core's, and the choice between its exact and
//! Schlick forms that a fabric's [`FresnelMode`] makes.

pub(crate) use weft_core::{fr_exact, fr_schlick};

use crate::params::FresnelMode;

/// `F_r(eta, c)` in the chosen mode; an infinite `eta` reflects everything.
#[inline]
pub(crate) fn fr(mode: FresnelMode, eta: f32, cos_i: f32) -> f32 {
    if !eta.is_finite() {
        return 1.0;
    }
    match mode {
        FresnelMode::Exact => fr_exact(eta, cos_i),
        FresnelMode::Schlick => fr_schlick(eta, cos_i),
    }
}

#[cfg(test)]
#[test]
fn an_infinite_index_reflects_everything() {
    assert_eq!(fr(FresnelMode::Exact, f32::INFINITY, 0.7), 1.0);
}
