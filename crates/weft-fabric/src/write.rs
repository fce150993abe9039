//! Writing a fabric as TOML, every parameter explicit, so that `parse(to_toml(p)) == p`.

use crate::keys::{fresnel_name, quadrature_name};
use std::fmt::Write;
use weft_bsdf::{FabricParams, Rgb, SET_NAMES};

/// Writes `params` as a fabric file: a header comment, the options, then `[warp]` and
/// `[weft]` with every parameter. Reading it back gives `params` exactly (each f32 is
/// written with the fewest digits that read back to the same value).
pub fn to_toml(params: &FabricParams) -> String {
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
    use super::number;

    #[test]
    fn numbers_are_toml_floats() {
        assert_eq!(number(12.0), "12.0");
        assert_eq!(number(-0.5), "-0.5");
        assert_eq!(number(1e-7), "1e-7");
        assert_eq!(number(f32::NAN), "nan");
        assert_eq!(number(f32::NEG_INFINITY), "-inf");
    }
}
