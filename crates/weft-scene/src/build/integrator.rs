//! `<integrator>`: `path` (the path tracer, with Mitsuba's depth counting) and
//! `weft_debug` (an arbitrary output of the first hit).

use weft_render::Output;

use super::{Build, R, plugin_type};
use crate::xml::Element;

/// Integrator types.
pub const INTEGRATORS: &[&str] = &["path", "weft_debug"];

/// Mitsuba's `max_depth = -1` (unbounded) becomes this many bounces.
pub const UNBOUNDED_DEPTH: u32 = 1024;

impl<'e> Build<'e> {
    pub(super) fn integrator(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, INTEGRATORS)?;
        let p = self.props(e)?;
        let depth = |name: &'static str, default: i64| -> R<u32> {
            let d = p.int_opt(name)?.unwrap_or(default);
            if d == -1 {
                return Ok(UNBOUNDED_DEPTH);
            }
            if !(1..=UNBOUNDED_DEPTH as i64).contains(&d) {
                return Err(p.error(
                    name,
                    format!("expected -1 (unbounded) or 1 ..= {UNBOUNDED_DEPTH}, got {d}"),
                ));
            }
            // Mitsuba counts the camera segment; weft counts bounces.
            Ok(d as u32 - 1)
        };
        match ty {
            "path" => {
                self.settings.max_depth = depth("max_depth", -1)?;
                self.settings.rr_depth = depth("rr_depth", 5)?;
                self.settings.output = Output::Radiance;
            }
            _ => {
                let out = p.choice("output", "albedo", &["albedo", "normal", "thread", "uv"])?;
                self.settings.output = match out.as_str() {
                    "albedo" => Output::Albedo,
                    "normal" => Output::Normal,
                    "thread" => Output::ThreadDirection,
                    _ => Output::Uv,
                };
            }
        }
        p.finish()
    }
}
