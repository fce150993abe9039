//! Writing a fabric as TOML, every parameter explicit, so that `parse(to_toml(p)) == p`
//! and `parse_file(file_to_toml(f)) == f`.

use crate::keys::{fresnel_name, quadrature_name};
use crate::weave::{FabricFile, PatternSource};
use std::fmt::Write;
use weft_bsdf::weave::{SatinFace, ShadowMode, TwillDirection, WeaveParams};
use weft_bsdf::{FabricParams, Rgb, SET_NAMES};

/// Writes `params` as a fabric file: a header comment, the options, then `[warp]` and
/// `[weft]` with every parameter. Reading it back gives `params` exactly (each f32 is
/// written with the fewest digits that read back to the same value).
pub fn to_toml(params: &FabricParams) -> String {
    write_params(params, None)
}

/// Writes a whole fabric file, its weave keys too: for a fabric with a `[weave]` or a
/// non-black `transmission` ([`FabricFile::is_woven`]), [`to_toml`]'s text with
/// `transmission` among the options and the `[weave]` table at the end, every key
/// written out (the satin move resolved, a WIF draft by its absolute path); for any
/// other fabric exactly [`to_toml`]'s text. [`crate::parse_file`] reads it back to the
/// same parameters, transmission, weave and pattern.
pub fn file_to_toml(file: &FabricFile) -> String {
    if !file.is_woven() {
        return to_toml(&file.params);
    }
    let mut out = write_params(&file.params, Some(file.transmission));
    if let (Some(weave), Some(pattern)) = (&file.weave, &file.pattern) {
        write_weave(&mut out, weave, pattern);
    }
    out
}

/// The `[weave]` table.
fn write_weave(out: &mut String, weave: &WeaveParams, pattern: &PatternSource) {
    out.push_str("\n[weave]\n");
    // Writing to a String cannot fail.
    match pattern {
        PatternSource::Plain => out.push_str("pattern = \"plain\"\n"),
        PatternSource::Twill {
            over,
            under,
            direction,
        } => {
            let d = match direction {
                TwillDirection::Z => "z",
                TwillDirection::S => "s",
            };
            let _ = writeln!(
                out,
                "pattern = \"twill\"\nover = {over}\nunder = {under}\ndirection = \"{d}\""
            );
        }
        PatternSource::Satin {
            harness,
            step,
            face,
        } => {
            let f = match face {
                SatinFace::Warp => "warp",
                SatinFace::Weft => "weft",
            };
            let _ = writeln!(
                out,
                "pattern = \"satin\"\nharness = {harness}\nmove = {step}\nface = \"{f}\""
            );
        }
        PatternSource::Basket { size } => {
            let _ = writeln!(out, "pattern = \"basket\"\nsize = {size}");
        }
        PatternSource::Matrix => {
            out.push_str("pattern = \"matrix\"\n# Row i is warp thread i, 1 = warp over (weave spec 1.2).\nmatrix = [\n");
            for row in weave.matrix.row_strings() {
                let _ = writeln!(out, "    \"{row}\",");
            }
            out.push_str("]\n");
        }
        PatternSource::Wif { path, colors } => {
            let _ = writeln!(
                out,
                "pattern = \"wif\"\nwif = {}\nwif_colors = {colors}",
                basic_string(&path.to_string_lossy())
            );
        }
    }
    let _ = writeln!(out, "warp_density = {:?}", weave.warp_density);
    let _ = writeln!(out, "weft_density = {:?}", weave.weft_density);
    let _ = writeln!(out, "highlight = {}", weave.highlight);
    let _ = writeln!(out, "highlight_width = {}", number(weave.highlight_width));
    let _ = writeln!(out, "footprint_nodes = {}", weave.footprint_nodes);
    let shadows = match weave.shadows {
        ShadowMode::Averaged => "averaged",
        ShadowMode::Resolved => "resolved",
    };
    let _ = writeln!(out, "shadows = \"{shadows}\"");
}

/// `s` as a TOML basic string: quoted, with backslash, quote and control characters
/// escaped.
fn basic_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The fabric file of `params`, with `transmission` after `gap` when given.
fn write_params(params: &FabricParams, transmission: Option<Rgb>) -> String {
    let mut out = String::new();
    out.push_str(
        "# weft fabric file: one woven fabric of the microcylinder cloth model\n\
         # (Sadeghi et al. 2013). Format: docs/fabric-format.md.\n\
         # Angles in degrees, colours linear RGB. Every parameter is written explicitly.\n\n",
    );
    let quadrature = quadrature_name(params.quadrature);
    let fresnel = fresnel_name(params.fresnel);
    // Writing to a String cannot fail.
    let _ = writeln!(out, "quadrature = \"{quadrature}\"");
    match params.tangent_samples {
        Some(n) => {
            let _ = writeln!(out, "tangent_samples = {n}");
        }
        None => out.push_str(
            "# tangent_samples is not set: sloped segments get the default node rule (spec section 3).\n",
        ),
    }
    let _ = writeln!(out, "fresnel = \"{fresnel}\"");
    let _ = writeln!(out, "gap = {}", rgb(params.gap));
    if let Some(t) = transmission {
        let _ = writeln!(out, "transmission = {}", rgb(t));
    }
    for (thread, name) in params.threads.iter().zip(SET_NAMES) {
        let _ = writeln!(out, "\n[{name}]");
        let _ = writeln!(out, "eta = {}", number(thread.eta));
        let _ = writeln!(out, "albedo = {}", rgb(thread.albedo));
        let _ = writeln!(out, "kd = {}", number(thread.kd));
        let _ = writeln!(out, "gamma_s = {}", number(thread.gamma_s));
        let _ = writeln!(out, "gamma_v = {}", number(thread.gamma_v));
        let _ = writeln!(out, "coverage = {}", number(thread.coverage));
        let _ = writeln!(out, "offsets = {}", list(&thread.offsets));
        match &thread.lengths {
            Some(lengths) => {
                let _ = writeln!(out, "lengths = {}", list(lengths));
            }
            None => out.push_str("# lengths is not set: every segment has length 1.\n"),
        }
    }
    out
}

/// An f32 as a TOML float: the shortest decimal that reads back to the same f32, always
/// with a point or an exponent, and TOML's spelling of the non-finite values.
fn number(x: f32) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        // Debug gives the shortest round-trip form with a `.0` or an exponent (`1e-7`),
        // both valid TOML floats.
        format!("{x:?}")
    }
}

fn list(xs: &[f32]) -> String {
    let items: Vec<String> = xs.iter().map(|&x| number(x)).collect();
    format!("[{}]", items.join(", "))
}

fn rgb(c: Rgb) -> String {
    list(&c.to_array())
}

#[cfg(test)]
mod tests {
    use super::{basic_string, number};

    #[test]
    fn strings_are_escaped() {
        assert_eq!(basic_string("a/b c.wif"), "\"a/b c.wif\"");
        assert_eq!(basic_string("q\"b\\\n"), "\"q\\\"b\\\\\\u000A\"");
    }

    #[test]
    fn numbers_are_toml_floats() {
        assert_eq!(number(12.0), "12.0");
        assert_eq!(number(-0.5), "-0.5");
        assert_eq!(number(1e-7), "1e-7");
        assert_eq!(number(f32::NAN), "nan");
        assert_eq!(number(f32::NEG_INFINITY), "-inf");
    }
}
