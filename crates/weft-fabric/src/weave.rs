//! The weave keys of a fabric file (weave spec 8.1): the top-level `transmission` and
//! the `[weave]` table, read into [`FabricFile`], with a WIF draft loaded relative to the
//! fabric file.

use crate::error::{ErrorKind, FabricFileError, Position};
use crate::parse::{describe_value, parse_document};
use crate::suggest::nearest;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};
use weft_bsdf::weave::{SatinFace, ShadowMode, TwillDirection, WeaveMatrix, WeaveParams};
use weft_bsdf::{FabricParams, Rgb};

/// Everything a fabric file says: the far-field parameters, the transmission of its
/// gaps and its weave.
#[derive(Debug, Clone, PartialEq)]
pub struct FabricFile {
    /// The fabric's parameters (cloth spec).
    pub params: FabricParams,
    /// The colour T of light passing straight through the gaps; black by default.
    pub transmission: Rgb,
    /// The `[weave]` table, when the file has one.
    pub weave: Option<WeaveParams>,
    /// How `[weave]` named its pattern (present exactly when `weave` is), so that the
    /// table is written back as it was read ([`crate::file_to_toml`]).
    pub pattern: Option<PatternSource>,
    /// The warnings of a WIF draft the weave was read from.
    pub warnings: Vec<String>,
}

impl FabricFile {
    /// A fabric without weave keys: `params`, a black transmission, no weave.
    pub fn far(params: FabricParams) -> FabricFile {
        FabricFile {
            params,
            transmission: Rgb::ZERO,
            weave: None,
            pattern: None,
            warnings: Vec::new(),
        }
    }

    /// Whether the file says more than the far field: a `[weave]` or a non-black
    /// `transmission`.
    pub fn is_woven(&self) -> bool {
        self.weave.is_some() || self.transmission != Rgb::ZERO
    }
}

/// The pattern of a `[weave]` table as the file names it (weave spec 8.1): the key
/// values that built the matrix, the satin move resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum PatternSource {
    /// `pattern = "plain"`.
    Plain,
    /// `pattern = "twill"` with `over`, `under` and `direction`.
    Twill {
        /// Wefts the warp floats over.
        over: u32,
        /// Wefts it passes under.
        under: u32,
        /// z or s.
        direction: TwillDirection,
    },
    /// `pattern = "satin"` with `harness`, `move` (resolved when the file left it out)
    /// and `face`.
    Satin {
        /// n.
        harness: u32,
        /// k.
        step: u32,
        /// Warp- or weft-faced.
        face: SatinFace,
    },
    /// `pattern = "basket"` with `size`.
    Basket {
        /// m.
        size: u32,
    },
    /// `pattern = "matrix"`: the rows are the weave's matrix.
    Matrix,
    /// `pattern = "wif"`.
    Wif {
        /// The draft, as an absolute path (it was read from there), so that a fabric
        /// written elsewhere still finds it.
        path: PathBuf,
        /// `wif_colors`.
        colors: bool,
    },
}

/// The keys of `[weave]`.
pub const WEAVE_KEYS: &[&str] = &[
    "pattern",
    "over",
    "under",
    "direction",
    "harness",
    "move",
    "face",
    "size",
    "matrix",
    "wif",
    "wif_colors",
    "warp_density",
    "weft_density",
    "highlight",
    "highlight_width",
    "footprint_nodes",
    "shadows",
];

/// The patterns `pattern = "..."` names.
pub const PATTERN_NAMES: &[&str] = &["plain", "twill", "satin", "basket", "matrix", "wif"];

/// The pattern each pattern-specific key belongs to.
fn owner(key: &str) -> Option<&'static str> {
    Some(match key {
        "over" | "under" | "direction" => "twill",
        "harness" | "move" | "face" => "satin",
        "size" => "basket",
        "matrix" => "matrix",
        "wif" | "wif_colors" => "wif",
        _ => return None,
    })
}

/// Parses a fabric file with its weave keys; `file` names it in errors and locates a
/// `wif` draft (relative to the file's folder).
pub fn parse_file(text: &str, file: &str) -> Result<FabricFile, FabricFileError> {
    let document = parse_document(text, file)?;
    let table = document.get_ref();
    let params = crate::parse::from_table_with(table, text, file, true)?;
    let mut reader = WeaveReader { text, file };
    let transmission = match table.get("transmission") {
        Some(value) => reader.transmission(value, &params)?,
        None => Rgb::ZERO,
    };
    let (weave, pattern, warnings) = match table.get_key_value("weave") {
        Some((key, value)) => {
            let (weave, pattern, warnings) = reader.weave(key, value)?;
            (Some(weave), Some(pattern), warnings)
        }
        None => (None, None, Vec::new()),
    };
    Ok(FabricFile {
        params,
        transmission,
        weave,
        pattern,
        warnings,
    })
}

/// Reads and parses the fabric file at `path` with its weave keys.
pub fn load_file(path: impl AsRef<Path>) -> Result<FabricFile, FabricFileError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = crate::read::read_text(path).map_err(|problem| FabricFileError {
        file: file.clone(),
        position: None,
        kind: Box::new(ErrorKind::Read { problem }),
    })?;
    parse_file(&text, &file)
}

struct WeaveReader<'a> {
    text: &'a str,
    file: &'a str,
}

type Value<'i> = Spanned<DeValue<'i>>;

impl WeaveReader<'_> {
    fn error(&self, span: Range<usize>, key: &str, message: String) -> FabricFileError {
        FabricFileError {
            file: self.file.to_owned(),
            position: Some(Position::of_offset(self.text, span.start)),
            kind: Box::new(ErrorKind::Weave {
                key: key.to_owned(),
                message,
            }),
        }
    }

    fn wrong_type(&self, key: &str, value: &Value<'_>, expected: &str) -> FabricFileError {
        FabricFileError {
            file: self.file.to_owned(),
            position: Some(Position::of_offset(self.text, value.span().start)),
            kind: Box::new(ErrorKind::WrongType {
                key: key.to_owned(),
                expected: expected.to_owned(),
                found: describe_value(value.get_ref()),
            }),
        }
    }

    fn number(&self, key: &str, value: &Value<'_>) -> Result<f64, FabricFileError> {
        let parsed = match value.get_ref() {
            DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .ok()
                .map(|i| i as f64),
            _ => None,
        };
        parsed.ok_or_else(|| self.wrong_type(key, value, "a number"))
    }

    fn integer(
        &self,
        key: &str,
        value: &Value<'_>,
        min: i64,
        max: i64,
    ) -> Result<u32, FabricFileError> {
        let expected = format!("an integer from {min} to {max}");
        let Some(i) = value.get_ref().as_integer() else {
            return Err(self.wrong_type(key, value, &expected));
        };
        match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(n) if (min..=max).contains(&n) => Ok(n as u32),
            _ => Err(self.error(
                value.span(),
                key,
                format!(
                    "invalid value for '{key}': expected {expected}, got {}",
                    i.as_str()
                ),
            )),
        }
    }

    fn boolean(&self, key: &str, value: &Value<'_>) -> Result<bool, FabricFileError> {
        match value.get_ref() {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.wrong_type(key, value, "a boolean (true or false)")),
        }
    }

    fn name<'n>(
        &self,
        key: &str,
        value: &Value<'_>,
        names: &[&'n str],
    ) -> Result<&'n str, FabricFileError> {
        let expected = names
            .iter()
            .map(|n| format!("\"{n}\""))
            .collect::<Vec<_>>()
            .join(" or ");
        let Some(s) = value.get_ref().as_str() else {
            return Err(self.wrong_type(key, value, &expected));
        };
        names.iter().find(|n| **n == s).copied().ok_or_else(|| {
            let hint = nearest(s, names)
                .map(|n| format!("; did you mean \"{n}\"?"))
                .unwrap_or_default();
            self.error(
                value.span(),
                key,
                format!("invalid value for '{key}': expected {expected}, got \"{s}\"{hint}"),
            )
        })
    }

    fn transmission(
        &mut self,
        value: &Value<'_>,
        params: &FabricParams,
    ) -> Result<Rgb, FabricFileError> {
        let key = "transmission";
        let expected = "an array of 3 numbers [r, g, b], each in [0, 1]";
        let Some(array) = value.get_ref().as_array().filter(|a| a.len() == 3) else {
            return Err(self.wrong_type(key, value, expected));
        };
        let mut rgb = [0.0f32; 3];
        for (c, item) in array.iter().enumerate() {
            let x = self.number(key, item)?;
            if !(0.0..=1.0).contains(&x) {
                return Err(self.error(
                    item.span(),
                    key,
                    format!(
                        "invalid value for 'transmission.{}': expected a value in [0, 1], got {x}",
                        ["r", "g", "b"][c]
                    ),
                ));
            }
            rgb[c] = x as f32;
        }
        let gap = params.gap.to_array();
        for c in 0..3 {
            if gap[c] + rgb[c] > 1.0 {
                return Err(self.error(
                    value.span(),
                    key,
                    format!(
                        "gap + transmission must be at most 1 in every channel (weave spec 6.1), got {} + {} = {} in {}",
                        gap[c],
                        rgb[c],
                        gap[c] + rgb[c],
                        ["red", "green", "blue"][c]
                    ),
                ));
            }
        }
        Ok(Rgb::from_array(rgb))
    }

    fn weave(
        &mut self,
        key: &Spanned<std::borrow::Cow<'_, str>>,
        value: &Value<'_>,
    ) -> Result<(WeaveParams, PatternSource, Vec<String>), FabricFileError> {
        let Some(table) = value.get_ref().as_table() else {
            return Err(self.wrong_type("weave", value, "a table ([weave])"));
        };
        let header = key.span();
        let get = |name: &str| table.get(name);
        for (k, _) in table.iter() {
            let name = k.get_ref().as_ref();
            if !WEAVE_KEYS.contains(&name) {
                return Err(FabricFileError {
                    file: self.file.to_owned(),
                    position: Some(Position::of_offset(self.text, k.span().start)),
                    kind: Box::new(ErrorKind::UnknownKey {
                        key: name.to_owned(),
                        table: "[weave]".into(),
                        expected: WEAVE_KEYS,
                        suggestion: nearest(name, WEAVE_KEYS),
                    }),
                });
            }
        }
        let Some(pattern_value) = get("pattern") else {
            return Err(self.error(header, "weave.pattern", "missing 'weave.pattern': [weave] needs a pattern (\"plain\", \"twill\", \"satin\", \"basket\", \"matrix\" or \"wif\")".into()));
        };
        let pattern = self.name("weave.pattern", pattern_value, PATTERN_NAMES)?;
        for (k, _) in table.iter() {
            let name = k.get_ref().as_ref();
            if let Some(owner) = owner(name) {
                if owner != pattern {
                    return Err(self.error(
                        k.span(),
                        &format!("weave.{name}"),
                        format!("'{name}' is only valid with pattern = \"{owner}\""),
                    ));
                }
            }
        }
        let required = |name: &str| {
            get(name).ok_or_else(|| {
                self.error(
                    header.clone(),
                    &format!("weave.{name}"),
                    format!("missing 'weave.{name}': required with pattern = \"{pattern}\""),
                )
            })
        };
        let bsdf = |e: weft_bsdf::FabricError, fallback: &Value<'_>| {
            let field = e.field().unwrap_or("weave").to_owned();
            let span = field
                .strip_prefix("weave.")
                .and_then(|k| get(k.split('[').next().unwrap_or(k)))
                .map_or(fallback.span(), |v| v.span());
            let problem = match &e {
                weft_bsdf::FabricError::Invalid { problem, .. } => problem.clone(),
                other => other.to_string(),
            };
            self.error(
                span,
                &field,
                format!("invalid value for '{field}': {problem}"),
            )
        };
        let mut warnings = Vec::new();
        let mut colors = None;
        let source;
        let matrix = match pattern {
            "plain" => {
                source = PatternSource::Plain;
                WeaveMatrix::plain()
            }
            "twill" => {
                let over = self.integer("weave.over", required("over")?, 1, 63)?;
                let under = self.integer("weave.under", required("under")?, 1, 63)?;
                let direction = match get("direction") {
                    Some(v) => match self.name("weave.direction", v, &["z", "s"])? {
                        "s" => TwillDirection::S,
                        _ => TwillDirection::Z,
                    },
                    None => TwillDirection::Z,
                };
                source = PatternSource::Twill {
                    over,
                    under,
                    direction,
                };
                WeaveMatrix::twill(over, under, direction).map_err(|e| bsdf(e, pattern_value))?
            }
            "satin" => {
                let harness = self.integer("weave.harness", required("harness")?, 3, 64)?;
                let step = match get("move") {
                    Some(v) => Some(self.integer("weave.move", v, 1, 63)?),
                    None => None,
                };
                let face = match get("face") {
                    Some(v) => match self.name("weave.face", v, &["warp", "weft"])? {
                        "weft" => SatinFace::Weft,
                        _ => SatinFace::Warp,
                    },
                    None => SatinFace::Warp,
                };
                let matrix =
                    WeaveMatrix::satin(harness, step, face).map_err(|e| bsdf(e, pattern_value))?;
                // Built, so a left-out move has its default.
                let step = step.or_else(|| WeaveMatrix::default_satin_move(harness));
                source = PatternSource::Satin {
                    harness,
                    step: step.unwrap_or(1),
                    face,
                };
                matrix
            }
            "basket" => {
                let size = match get("size") {
                    Some(v) => self.integer("weave.size", v, 1, 32)?,
                    None => 2,
                };
                source = PatternSource::Basket { size };
                WeaveMatrix::basket(size).map_err(|e| bsdf(e, pattern_value))?
            }
            "matrix" => {
                let v = required("matrix")?;
                let expected = "an array of strings of 0 and 1";
                let Some(array) = v.get_ref().as_array() else {
                    return Err(self.wrong_type("weave.matrix", v, expected));
                };
                let mut rows = Vec::with_capacity(array.len());
                for (i, item) in array.iter().enumerate() {
                    let Some(s) = item.get_ref().as_str() else {
                        return Err(self.wrong_type(
                            &format!("weave.matrix[{i}]"),
                            item,
                            "a string of 0 and 1",
                        ));
                    };
                    rows.push(s.to_owned());
                }
                source = PatternSource::Matrix;
                WeaveMatrix::from_strings(&rows, "weave.matrix").map_err(|e| {
                    let field = e.field().unwrap_or("weave.matrix").to_owned();
                    let index = field
                        .strip_prefix("weave.matrix[")
                        .and_then(|r| r.strip_suffix(']'))
                        .and_then(|r| r.parse::<usize>().ok());
                    let span = index
                        .and_then(|i| array.get(i))
                        .map_or(v.span(), |item| item.span());
                    self.error(
                        span,
                        &field,
                        format!(
                            "invalid value for '{field}': {}",
                            match &e {
                                weft_bsdf::FabricError::Invalid { problem, .. } => problem.clone(),
                                other => other.to_string(),
                            }
                        ),
                    )
                })?
            }
            _ => {
                let v = required("wif")?;
                let Some(path) = v.get_ref().as_str() else {
                    return Err(self.wrong_type("weave.wif", v, "a path in quotes"));
                };
                let use_colors = match get("wif_colors") {
                    Some(c) => self.boolean("weave.wif_colors", c)?,
                    None => true,
                };
                let resolved = Path::new(self.file)
                    .parent()
                    .map_or_else(|| Path::new(path).to_path_buf(), |dir| dir.join(path));
                let shown = resolved.display().to_string();
                let fail = |message: String| {
                    self.error(v.span(), "weave.wif", format!("in wif '{path}': {message}"))
                };
                let bytes =
                    crate::read::read_bytes(&resolved, crate::MAX_WIF_BYTES as u64, "a WIF draft")
                        .map_err(|e| fail(format!("{shown}: the draft {e}")))?;
                let draft = crate::wif::read_wif(&bytes, &shown, use_colors)
                    .map_err(|e| fail(e.to_string()))?;
                warnings = draft.warnings.iter().map(ToString::to_string).collect();
                colors = draft.thread_colors();
                // It was just read, so it exists; the absolute path is what a fabric
                // written elsewhere needs.
                source = PatternSource::Wif {
                    path: std::fs::canonicalize(&resolved).unwrap_or(resolved),
                    colors: use_colors,
                };
                draft.matrix
            }
        };
        let warp_density = self.number(
            "weave.warp_density",
            required_density(self, table, "warp_density", &header, pattern)?,
        )?;
        let weft_density = self.number(
            "weave.weft_density",
            required_density(self, table, "weft_density", &header, pattern)?,
        )?;
        let mut weave = WeaveParams::new(matrix, warp_density, weft_density);
        weave.colors = colors;
        if let Some(v) = get("highlight") {
            weave.highlight = self.boolean("weave.highlight", v)?;
        }
        if let Some(v) = get("highlight_width") {
            weave.highlight_width = self.number("weave.highlight_width", v)? as f32;
        }
        if let Some(v) = get("footprint_nodes") {
            weave.footprint_nodes = self.integer("weave.footprint_nodes", v, 1, 8)?;
        }
        if let Some(v) = get("shadows") {
            weave.shadows = match self.name("weave.shadows", v, &["averaged", "resolved"])? {
                "resolved" => ShadowMode::Resolved,
                _ => ShadowMode::Averaged,
            };
        }
        weave.validate().map_err(|e| bsdf(e, pattern_value))?;
        Ok((weave, source, warnings))
    }
}

fn required_density<'t, 'i>(
    reader: &WeaveReader<'_>,
    table: &'t DeTable<'i>,
    name: &str,
    header: &Range<usize>,
    pattern: &str,
) -> Result<&'t Value<'i>, FabricFileError> {
    table.get(name).ok_or_else(|| {
        reader.error(
            header.clone(),
            &format!("weave.{name}"),
            format!("missing 'weave.{name}': required with pattern = \"{pattern}\""),
        )
    })
}
