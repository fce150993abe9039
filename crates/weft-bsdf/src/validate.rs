//! What makes fabric parameters valid: the range of every value (spec section 5), and the
//! quadrature node budget of the tangent curve, which depends on the node rule of `curve`
//! (so it lives here, above both).

use crate::curve::{DEFAULT_SPACING_PER_WIDTH, MAX_NODES, node_total};
use crate::error::FabricError;
use crate::params::{FabricParams, SET_NAMES, ThreadParams};

impl FabricParams {
    /// Checks every parameter, returning the first problem with its field path.
    pub fn validate(&self) -> Result<(), FabricError> {
        for (set, name) in self.threads.iter().zip(SET_NAMES) {
            set.validate(name)?;
        }
        let total = self.threads[0].coverage + self.threads[1].coverage;
        if total > 1.0 + 1e-6 {
            return Err(FabricError::invalid(
                "weft.coverage",
                format!("warp.coverage + weft.coverage must be at most 1, got {total}"),
            ));
        }
        for (c, value) in ["r", "g", "b"].iter().zip(self.gap.to_array()) {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FabricError::invalid(
                    format!("gap.{c}"),
                    format!("expected a finite value >= 0, got {value}"),
                ));
            }
        }
        if self.tangent_samples == Some(0) {
            return Err(FabricError::invalid(
                "tangent_samples",
                "expected at least 1 node per sloped segment, got 0",
            ));
        }
        self.check_node_counts()
    }

    /// An error when a set's tangent curve would need more than [`crate::curve::MAX_NODES`]
    /// quadrature nodes, naming the bound and the lobe width that keeps within it.
    fn check_node_counts(&self) -> Result<(), FabricError> {
        for (set, name) in self.threads.iter().zip(SET_NAMES) {
            let n = node_total(set, self.quadrature, self.tangent_samples);
            if n <= MAX_NODES {
                continue;
            }
            if self.tangent_samples.is_some() {
                return Err(FabricError::invalid(
                    "tangent_samples",
                    format!(
                        "{name}'s tangent curve would get {n} quadrature nodes; at most {MAX_NODES} are allowed per thread set"
                    ),
                ));
            }
            // Each segment gets at most span / (1.15 width) + 2 nodes once the width sets
            // the spacing: the narrowest width that keeps n in bounds.
            let span: f64 = set
                .offsets
                .windows(2)
                .map(|w| f64::from(w[1] - w[0]).abs())
                .sum();
            let segments = set.offsets.len() as f64 - 1.0;
            let least = span / (DEFAULT_SPACING_PER_WIDTH * (MAX_NODES - 2.0 * segments));
            let field = if set.gamma_s <= set.gamma_v {
                "gamma_s"
            } else {
                "gamma_v"
            };
            let width = set.gamma_s.min(set.gamma_v);
            return Err(FabricError::invalid(
                format!("{name}.{field}"),
                format!(
                    "a lobe width of {width} degrees needs {n:.3e} quadrature nodes over the tangent curve's {span} degrees; at most {MAX_NODES} are allowed per thread set, so the narrower of gamma_s and gamma_v must be at least about {least:.2e} degrees"
                ),
            ));
        }
        Ok(())
    }
}

impl ThreadParams {
    fn validate(&self, set: &str) -> Result<(), FabricError> {
        let field = |name: &str| format!("{set}.{name}");
        if !(self.eta > 1.0 && self.eta.is_finite()) {
            return Err(FabricError::invalid(
                field("eta"),
                format!("expected an index of refraction > 1, got {}", self.eta),
            ));
        }
        for (c, value) in ["r", "g", "b"].iter().zip(self.albedo.to_array()) {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FabricError::invalid(
                    format!("{set}.albedo.{c}"),
                    format!("expected a finite value >= 0, got {value}"),
                ));
            }
        }
        unit_interval(&field("kd"), self.kd)?;
        unit_interval(&field("coverage"), self.coverage)?;
        for (name, value) in [("gamma_s", self.gamma_s), ("gamma_v", self.gamma_v)] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(FabricError::invalid(
                    field(name),
                    format!("expected a lobe width > 0 degrees, got {value}"),
                ));
            }
        }
        if self.offsets.is_empty() {
            return Err(FabricError::invalid(
                field("offsets"),
                "expected at least one tangent offset",
            ));
        }
        for (k, &a) in self.offsets.iter().enumerate() {
            if !(a.is_finite() && (-90.0..=90.0).contains(&a)) {
                return Err(FabricError::invalid(
                    format!("{set}.offsets[{k}]"),
                    format!("expected an angle in [-90, 90] degrees, got {a}"),
                ));
            }
        }
        if let Some(lengths) = &self.lengths {
            let segments = self.offsets.len() - 1;
            if lengths.len() != segments {
                return Err(FabricError::invalid(
                    field("lengths"),
                    format!(
                        "expected {segments} segment lengths for {} offsets, got {}",
                        self.offsets.len(),
                        lengths.len()
                    ),
                ));
            }
            for (k, &l) in lengths.iter().enumerate() {
                if !(l.is_finite() && l >= 0.0) {
                    return Err(FabricError::invalid(
                        format!("{set}.lengths[{k}]"),
                        format!("expected a finite length >= 0, got {l}"),
                    ));
                }
            }
            if segments > 0 && lengths.iter().sum::<f32>() <= 0.0 {
                return Err(FabricError::invalid(
                    field("lengths"),
                    "the tangent curve has total length 0; at least one segment must be longer than 0",
                ));
            }
        }
        Ok(())
    }
}

fn unit_interval(field: &str, value: f32) -> Result<(), FabricError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(FabricError::invalid(
            field,
            format!("expected a value in [0, 1], got {value}"),
        ))
    }
}
