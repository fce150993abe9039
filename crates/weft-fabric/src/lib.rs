//! weft's fabric file format: one woven fabric of the microcylinder cloth model per TOML
//! file, shared by the command line, the renderer's scene files and the fitting tool.
//! The format is documented in `docs/fabric-format.md`.
//!
//! ```toml
//! preset = "linen-plain"     # optional: the base; every other key overrides it
//! fresnel = "schlick"        # optional: "exact" | "schlick"
//!
//! [warp]
//! gamma_s = 8.0              # degrees
//! albedo = [0.1, 0.3, 0.4]
//! ```
//!
//! Without a preset, every thread parameter of both `[warp]` and `[weft]` must be given
//! (`lengths` is optional). Unknown keys, wrong types and invalid values are errors naming
//! the file, the line and column, and the key.
//!
//! ```
//! let params = weft_fabric::parse(
//!     "preset = \"velvet\"\n[weft]\nkd = 0.25\n",
//!     "velvet.toml",
//! )?;
//! assert_eq!(params.threads[1].kd, 0.25);
//! // Writing and reading back is exact.
//! assert_eq!(weft_fabric::parse(&weft_fabric::to_toml(&params), "again.toml")?, params);
//!
//! let err = weft_fabric::parse("preset = \"velvet\"\n[warp]\ngama_s = 3\n", "v.toml").unwrap_err();
//! assert_eq!(err.line(), Some(3));
//! assert!(err.to_string().starts_with("v.toml:3:1: unknown key 'gama_s' in [warp]"));
//! # Ok::<(), weft_fabric::FabricFileError>(())
//! ```

mod error;
mod keys;
mod parse;
mod read;
mod suggest;
pub use suggest::nearest as nearest_name;
mod weave;
mod wif;
mod write;

pub use error::{ErrorKind, FabricFileError, Position};
pub use keys::{
    FRESNEL_NAMES, MAX_TANGENT_SAMPLES, OVERRIDE_KEYS, OverrideError, OverrideKind, OverrideValue,
    QUADRATURE_NAMES, THREAD_KEYS, TOP_KEYS, apply_override,
};
pub use parse::{from_table, parse};
pub use read::{MAX_FILE_BYTES, read_bytes};
pub use weave::{FabricFile, PATTERN_NAMES, PatternSource, WEAVE_KEYS, load_file, parse_file};
pub use wif::{
    EncodedColors, MAX_WIF_BYTES, WifDraft, WifError, WifWarning, read_wif, srgb_to_linear,
};
pub use write::{file_to_toml, to_toml};

use std::path::Path;
use weft_bsdf::FabricParams;

/// Reads and parses the fabric file at `path` (the crate's only I/O): a regular file or a
/// pipe of at most [`MAX_FILE_BYTES`].
pub fn load(path: impl AsRef<Path>) -> Result<FabricParams, FabricFileError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = read::read_text(path).map_err(|problem| FabricFileError {
        file: file.clone(),
        position: None,
        kind: Box::new(ErrorKind::Read { problem }),
    })?;
    parse(&text, &file)
}

/// Resolves a command-line `KEY|FILE.toml` argument: a path ending in `.toml` is loaded
/// as a fabric file, anything else must be a preset key.
pub fn resolve(arg: &str) -> Result<FabricParams, FabricFileError> {
    if arg.ends_with(".toml") {
        return load(arg);
    }
    weft_bsdf::preset(arg).map_err(|_| FabricFileError {
        file: String::new(),
        position: None,
        kind: Box::new(ErrorKind::UnknownFabric {
            arg: arg.to_owned(),
            suggestion: suggest::nearest(arg, &weft_bsdf::PRESET_KEYS),
        }),
    })
}

/// [`resolve`] for the readers of woven fabrics: a fabric file with its weave keys
/// ([`load_file`]), or a preset without them.
pub fn resolve_file(arg: &str) -> Result<FabricFile, FabricFileError> {
    if arg.ends_with(".toml") {
        return load_file(arg);
    }
    resolve(arg).map(FabricFile::far)
}

/// A one-line description of the preset `key`, or `None` for an unknown key.
pub fn preset_description(key: &str) -> Option<&'static str> {
    Some(match key {
        "linen-plain" => "linen in plain weave: matte, the same blue-tinted thread both ways",
        "silk-crepe-de-chine" => {
            "silk crepe de Chine: yellow silk with long flat warp floats and a soft sheen"
        }
        "polyester-satin-charmeuse" => {
            "polyester satin charmeuse, front face: long warp floats, a sharp warp highlight"
        }
        "polyester-satin-charmeuse-back" => {
            "polyester satin charmeuse, back face: shorter floats, a duller highlight"
        }
        "silk-shot" => "shot silk: green warp, red weft, the colour shifts with the view",
        "velvet" => "velvet: steep pile threads, dark at normal view with a bright grazing sheen",
        _ => return None,
    })
}
