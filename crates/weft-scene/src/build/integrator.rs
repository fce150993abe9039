//! `<integrator>`: `path` (the path tracer, with Mitsuba's depth counting), `direct`
//! (the path tracer stopped after one bounce, which converges to Mitsuba's direct
//! illumination integrator), Mitsuba's integrators that converge to the path tracer's
//! image (`ptracer`, `volpath`, `volpathmis`, `prb`, `prbvolpath`, rendered by it with a
//! warning), `aov` and `moment` (their nested integrator's image with Mitsuba's extra
//! channels, in `channels.rs`), and `weft_debug` (an arbitrary output of the first hit).

use weft_render::{Output, Strategy};

use weft_render::ChannelGroup;

use super::channels::refuse_duplicates;
use super::{Build, R, plugin_type};
use crate::xml::Element;

/// Integrator types.
pub const INTEGRATORS: &[&str] = &[
    "path",
    "direct",
    "ptracer",
    "volpath",
    "volpathmis",
    "prb",
    "prbvolpath",
    "aov",
    "moment",
    "weft_debug",
];

/// Mitsuba's `max_depth = -1` (unbounded) becomes this many bounces.
pub const UNBOUNDED_DEPTH: u32 = 1024;

impl<'e> Build<'e> {
    /// The scene's `<integrator>`: its settings, and the extra channels of `aov` and
    /// `moment` (see `channels.rs`).
    pub(super) fn integrator(&mut self, e: &'e Element) -> R<()> {
        let channels = self.integrator_channels(e)?;
        refuse_duplicates(e, &channels)?;
        self.settings.channels = channels;
        Ok(())
    }

    /// Configure the integrator `e` and give the channels it adds: none for a plain one.
    pub(super) fn integrator_channels(&mut self, e: &'e Element) -> R<Vec<ChannelGroup>> {
        let ty = plugin_type(e, INTEGRATORS)?;
        match ty {
            "aov" => return self.aov(e),
            "moment" => return self.moment(e),
            _ => {}
        }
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
            "path" | "ptracer" | "volpath" | "volpathmis" | "prb" | "prbvolpath" => {
                self.settings.max_depth = depth("max_depth", -1)?;
                self.settings.rr_depth = depth("rr_depth", 5)?;
                self.settings.output = Output::Radiance;
                self.settings.hide_emitters = p.bool("hide_emitters", false)?;
                if ty == "ptracer" {
                    p.int_opt("samples_per_pass")?;
                }
                if ty != "path" {
                    self.warn(
                        e,
                        &format!("weft renders '{ty}' with its path tracer, which converges to the same image (without media)"),
                    );
                }
            }
            "direct" => {
                // Direct illumination: emission seen by the camera plus one bounce.
                self.settings.max_depth = 1;
                let count = |name: &'static str| -> R<i64> {
                    let n = p.int_opt(name)?.unwrap_or(1);
                    if n < 0 {
                        return Err(p.error(name, format!("expected a count >= 0, got {n}")));
                    }
                    Ok(n)
                };
                let (emitter, bsdf) = (count("emitter_samples")?, count("bsdf_samples")?);
                p.int_opt("shading_samples")?;
                self.settings.hide_emitters = p.bool("hide_emitters", false)?;
                self.settings.strategy = match (emitter > 0, bsdf > 0) {
                    (true, true) => Strategy::Mis,
                    (true, false) => Strategy::LightOnly,
                    (false, true) => Strategy::BsdfOnly,
                    (false, false) => {
                        return Err(p.error(
                            "emitter_samples",
                            "emitter_samples and bsdf_samples are both 0: nothing is sampled",
                        ));
                    }
                };
                if emitter > 1 || bsdf > 1 {
                    self.warn(
                        e,
                        "weft takes one emitter and one bsdf sample per path sample; the counts change only the noise",
                    );
                }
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
        p.finish()?;
        Ok(Vec::new())
    }
}
