//! Reading a fabric from TOML: a walk over toml's spanned document tree, so that every
//! problem can be reported at its line and column.

use crate::error::{ErrorKind, FabricFileError, Position};
use crate::keys::{
    MAX_TANGENT_SAMPLES, OverrideError, OverrideKind, OverrideValue, THREAD_KEYS, TOP_KEYS,
    apply_override,
};
use crate::suggest::nearest;
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeTable, DeValue};
use weft_bsdf::{FabricError, FabricParams, FresnelMode, Quadrature, Rgb, SET_NAMES, ThreadParams};

/// Parses one fabric from TOML `text`; `file` names it in error messages.
///
/// The result has passed the model's validation ([`FabricParams::validate`]), so
/// `weft_bsdf::Fabric::new` accepts it.
pub fn parse(text: &str, file: &str) -> Result<FabricParams, FabricFileError> {
    let document = parse_document(text, file)?;
    from_table(document.get_ref(), text, file)
}

/// The TOML document of a fabric file, or its syntax error.
pub(crate) fn parse_document<'t>(
    text: &'t str,
    file: &str,
) -> Result<Spanned<DeTable<'t>>, FabricFileError> {
    DeTable::parse(text).map_err(|e| {
        let position = e.span().map(|s| Position::of_offset(text, s.start));
        FabricFileError {
            file: file.to_owned(),
            position,
            kind: Box::new(ErrorKind::Syntax {
                message: e.message().trim().to_owned(),
            }),
        }
    })
}

/// Reads a fabric from an already parsed TOML table, e.g. a fabric table inside a scene
/// file. `text` is the whole document the table was parsed from (its spans index into
/// it) and `file` names it in error messages.
///
/// The far-field parameters only: a table with the weave keys (`[weave]`,
/// `transmission`) is refused here, since dropping them would render a different
/// fabric; [`crate::parse_file`] reads them.
pub fn from_table(
    table: &DeTable<'_>,
    text: &str,
    file: &str,
) -> Result<FabricParams, FabricFileError> {
    from_table_with(table, text, file, false)
}

/// [`from_table`], accepting the weave keys (left to the caller) when `woven`.
pub(crate) fn from_table_with(
    table: &DeTable<'_>,
    text: &str,
    file: &str,
    woven: bool,
) -> Result<FabricParams, FabricFileError> {
    if !woven {
        // The first of the weave keys in the file.
        if let Some((key, _)) = ["weave", "transmission"]
            .iter()
            .filter_map(|k| table.get_key_value(*k))
            .min_by_key(|(key, _)| key.span().start)
        {
            let name = key.get_ref().to_string();
            return Err(FabricFileError {
                file: file.to_owned(),
                position: Some(Position::of_offset(text, key.span().start)),
                kind: Box::new(ErrorKind::Weave {
                    message: format!(
                        "'{name}' is a weave key, and this reads far-field fabrics only: woven files are read by scenes and by `weft bsdf eval|pdf|sample|show`, `weft fit` and `weft weave` (a library reads them with weft_fabric::parse_file)"
                    ),
                    key: name,
                }),
            });
        }
    }
    let mut reader = Reader {
        text,
        file,
        spans: HashMap::new(),
        errors: Vec::new(),
    };
    let params = reader.fabric(table);
    reader.finish(params)
}

struct Reader<'a> {
    text: &'a str,
    file: &'a str,
    /// Where each dotted path the file sets is written: the key for a whole value, the
    /// element for an array element (`warp.offsets[2]`, `gap.g`).
    spans: HashMap<String, Range<usize>>,
    /// Every problem found, with its byte offset; the earliest is reported.
    errors: Vec<(usize, FabricFileError)>,
}

type Value<'i> = Spanned<DeValue<'i>>;

impl Reader<'_> {
    fn error(&mut self, span: Option<Range<usize>>, kind: ErrorKind) {
        let offset = span.as_ref().map_or(usize::MAX, |s| s.start);
        let position = span.map(|s| Position::of_offset(self.text, s.start));
        self.errors.push((
            offset,
            FabricFileError {
                file: self.file.to_owned(),
                position,
                kind: Box::new(kind),
            },
        ));
    }

    fn wrong_type(&mut self, path: &str, value: &Value<'_>, expected: &str) {
        self.error(
            Some(value.span()),
            ErrorKind::WrongType {
                key: path.to_owned(),
                expected: expected.to_owned(),
                found: describe(value.get_ref()),
            },
        );
    }

    /// The whole document: the preset first (it is the base), then every other key set
    /// on it with [`apply_override`]. Without a preset the keys are set on a blank, and
    /// every thread parameter but `lengths` must be given; the options default.
    fn fabric(&mut self, table: &DeTable<'_>) -> Option<FabricParams> {
        for (key, _) in table.iter() {
            if !TOP_KEYS.contains(&key.get_ref().as_ref()) {
                self.unknown_key(key, "the top level", TOP_KEYS);
            }
        }
        // A preset that fails to load still lets the rest be read for its own errors.
        let (base, base_ok) = match table.get("preset") {
            Some(value) => {
                let base = self.preset(value);
                let ok = base.is_some();
                (base, ok)
            }
            None => (None, true),
        };
        let mut params = base.clone().unwrap_or_else(blank);
        for name in SET_NAMES {
            if let Some((key, value)) = table.get_key_value(name) {
                self.thread(name, key, value, &mut params);
            }
        }
        for name in ["gap", "quadrature", "tangent_samples", "fresnel"] {
            if let Some(value) = table.get(name) {
                self.set(name, value, &mut params);
            }
        }
        if !base_ok {
            return None;
        }
        if base.is_none() {
            let complete = [0, 1].map(|j| self.complete(j, table.contains_key(SET_NAMES[j])));
            if complete.contains(&false) {
                return None;
            }
        }
        Some(params)
    }

    fn unknown_key(
        &mut self,
        key: &Spanned<std::borrow::Cow<'_, str>>,
        table: &str,
        expected: &'static [&'static str],
    ) {
        let name = key.get_ref().to_string();
        let suggestion = nearest(&name, expected);
        self.error(
            Some(key.span()),
            ErrorKind::UnknownKey {
                key: name,
                table: table.to_owned(),
                expected,
                suggestion,
            },
        );
    }

    fn preset(&mut self, value: &Value<'_>) -> Option<FabricParams> {
        self.spans.insert("preset".into(), value.span());
        let Some(key) = value.get_ref().as_str() else {
            self.wrong_type("preset", value, "a preset key in quotes");
            return None;
        };
        match weft_bsdf::preset(key) {
            Ok(params) => Some(params),
            Err(_) => {
                let suggestion = nearest(key, &weft_bsdf::PRESET_KEYS);
                self.error(
                    Some(value.span()),
                    ErrorKind::UnknownPreset {
                        key: key.to_owned(),
                        suggestion,
                    },
                );
                None
            }
        }
    }

    /// One `[warp]` or `[weft]` table, set on `params`.
    fn thread(
        &mut self,
        set: &str,
        key: &Spanned<std::borrow::Cow<'_, str>>,
        value: &Value<'_>,
        params: &mut FabricParams,
    ) {
        let Some(table) = value.get_ref().as_table() else {
            self.wrong_type(set, value, "a table ([warp] or warp = { ... })");
            return;
        };
        // From the `[` of a `[warp]` header, or the key of `warp = { ... }`.
        let start = key.span().start.min(value.span().start);
        self.spans.insert(set.to_owned(), start..key.span().end);
        let section = format!("[{set}]");
        for (key, value) in table.iter() {
            let name = key.get_ref().as_ref();
            if !THREAD_KEYS.contains(&name) {
                self.unknown_key(key, &section, THREAD_KEYS);
                continue;
            }
            let path = format!("{set}.{name}");
            self.spans.insert(path.clone(), key.span());
            self.set(&path, value, params);
        }
    }

    /// Reads `value` as the type the key `path` takes and sets it on `params`.
    fn set(&mut self, path: &str, value: &Value<'_>, params: &mut FabricParams) {
        let read = match OverrideKind::of(path) {
            Some(OverrideKind::Number) => self.number(path, value).map(OverrideValue::Number),
            Some(OverrideKind::Rgb) => self.rgb(path, value).map(OverrideValue::Rgb),
            Some(OverrideKind::Numbers) => self.numbers(path, value).map(OverrideValue::Numbers),
            Some(OverrideKind::Name(names)) => {
                self.name(path, value, names).map(OverrideValue::Name)
            }
            Some(OverrideKind::Count) => self.count(path, value).map(OverrideValue::Integer),
            // The callers pass the format's keys only; say so plainly rather than panic.
            None => {
                let problem = "not a key of the format (internal error)".to_owned();
                self.invalid_value(path, value, problem);
                None
            }
        };
        if let Some(read) = read {
            if let Err(error) = apply_override(params, path, read) {
                let problem = match error {
                    OverrideError::UnknownName { name, expected, .. } => {
                        format!("expected {}, got \"{name}\"", quoted(expected))
                    }
                    OverrideError::OutOfRange { min, max, .. } => {
                        // The integer as written (`0x10`), as the reader keeps it.
                        let shown = value.get_ref().as_integer().map(|i| i.to_string());
                        format!(
                            "expected an integer from {min} to {max}, got {}",
                            shown.unwrap_or_default()
                        )
                    }
                    other => other.to_string(),
                };
                self.invalid_value(path, value, problem);
            }
        }
    }

    fn invalid_value(&mut self, path: &str, value: &Value<'_>, problem: String) {
        self.error(
            Some(value.span()),
            ErrorKind::Invalid {
                field: path.to_owned(),
                problem,
                note: None,
            },
        );
    }

    /// Without a preset: whether the file gives every thread parameter of set `j` but
    /// `lengths`, recording an error for each it leaves out. `present`: the file has a
    /// `warp`/`weft` key.
    fn complete(&mut self, j: usize, present: bool) -> bool {
        let set = SET_NAMES[j];
        let Some(header) = self.spans.get(set).cloned() else {
            if !present {
                self.error(
                    None,
                    ErrorKind::Missing {
                        key: format!("[{set}]"),
                    },
                );
            }
            // Else the key is there but not a table, an error already recorded.
            return false;
        };
        let mut complete = true;
        for name in THREAD_KEYS.iter().filter(|k| **k != "lengths") {
            let path = format!("{set}.{name}");
            // A key that is there with a bad value has its own error already.
            if !self.spans.contains_key(&path) {
                self.error(Some(header.clone()), ErrorKind::Missing { key: path });
                complete = false;
            }
        }
        complete
    }

    /// A number: a TOML float or integer (`kd = 1` means 1.0), converted to f32 with one
    /// rounding. `nan` and `inf` are read as such and left to validation.
    fn number(&mut self, path: &str, value: &Value<'_>) -> Option<f32> {
        let parsed = match value.get_ref() {
            // The parser hands over the float with underscores removed; Rust's f32 parser
            // accepts TOML's forms (`1e5`, `+1.5`, `nan`, `-inf`) and rounds once.
            DeValue::Float(f) => f.as_str().parse::<f32>().ok(),
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .ok()
                .map(|i| i as f32),
            _ => {
                self.wrong_type(path, value, "a number");
                return None;
            }
        };
        if parsed.is_none() {
            self.wrong_type(path, value, "a number representable as f32");
        }
        parsed
    }

    /// An array of numbers; element `k` is at path `path[k]`.
    fn numbers(&mut self, path: &str, value: &Value<'_>) -> Option<Vec<f32>> {
        let Some(array) = value.get_ref().as_array() else {
            self.wrong_type(path, value, "an array of numbers");
            return None;
        };
        let mut out = Vec::with_capacity(array.len());
        let mut ok = true;
        for (k, item) in array.iter().enumerate() {
            let item_path = format!("{path}[{k}]");
            self.spans.insert(item_path.clone(), item.span());
            match self.number(&item_path, item) {
                Some(x) => out.push(x),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// An RGB triple `[r, g, b]`; the channels are at paths `path.r`, `path.g`, `path.b`.
    fn rgb(&mut self, path: &str, value: &Value<'_>) -> Option<Rgb> {
        match value.get_ref().as_array() {
            Some(array) if array.len() == 3 => {
                let mut rgb = [0.0f32; 3];
                let mut ok = true;
                for (c, item) in array.iter().enumerate() {
                    let item_path = format!("{path}.{}", ["r", "g", "b"][c]);
                    self.spans.insert(item_path.clone(), item.span());
                    match self.number(&item_path, item) {
                        Some(x) => rgb[c] = x,
                        None => ok = false,
                    }
                }
                ok.then(|| Rgb::from_array(rgb))
            }
            Some(array) => {
                let found = format!("an array of {} elements", array.len());
                self.error(
                    Some(value.span()),
                    ErrorKind::WrongType {
                        key: path.to_owned(),
                        expected: "an array of 3 numbers [r, g, b]".into(),
                        found,
                    },
                );
                None
            }
            None => {
                self.wrong_type(path, value, "an array of 3 numbers [r, g, b]");
                None
            }
        }
    }

    /// A string for an option that takes one of `names` (checked when it is set).
    fn name(&mut self, path: &str, value: &Value<'_>, names: &[&'static str]) -> Option<String> {
        let Some(s) = value.get_ref().as_str() else {
            self.wrong_type(path, value, &quoted(names));
            return None;
        };
        Some(s.to_owned())
    }

    /// An integer for `tangent_samples` (its range is checked when it is set).
    fn count(&mut self, path: &str, value: &Value<'_>) -> Option<i64> {
        let expected = format!("an integer from 1 to {MAX_TANGENT_SAMPLES}");
        let Some(i) = value.get_ref().as_integer() else {
            self.wrong_type(path, value, &expected);
            return None;
        };
        let parsed = i64::from_str_radix(i.as_str(), i.radix()).ok();
        if parsed.is_none() {
            self.invalid_value(path, value, format!("expected {expected}, got {i}"));
        }
        parsed
    }

    /// The earliest problem in the file, else the model's validation of the result.
    fn finish(mut self, params: Option<FabricParams>) -> Result<FabricParams, FabricFileError> {
        if let Some(first) = (0..self.errors.len()).min_by_key(|&i| self.errors[i].0) {
            return Err(self.errors.swap_remove(first).1);
        }
        match params {
            Some(params) => match params.validate() {
                Ok(()) => Ok(params),
                Err(error) => Err(self.invalid(error)),
            },
            // Every failed read records an error, so this is not reached; say so plainly
            // rather than panic if it ever is.
            None => Err(FabricFileError {
                file: self.file.to_owned(),
                position: None,
                kind: Box::new(ErrorKind::Syntax {
                    message: "the fabric could not be read (internal error: no cause recorded)"
                        .into(),
                }),
            }),
        }
    }

    /// A validation error placed at the key it is about, or, when the file does not set
    /// that parameter (it comes from the preset), at the nearest key that caused it.
    fn invalid(&self, error: FabricError) -> FabricFileError {
        let (field, problem) = match error {
            FabricError::Invalid { field, problem } => (field, problem),
            // The preset was read successfully above, so this cannot happen; report it
            // plainly rather than panic.
            other => (String::new(), other.to_string()),
        };
        let mut candidates = vec![field.clone()];
        if let Some(set) = field.strip_suffix(".lengths") {
            // A lengths count that no longer matches offsets the file changed.
            candidates.push(format!("{set}.offsets"));
        }
        if field == "weft.coverage" {
            // The coverage sum is reported against the weft; the file may set only the warp's.
            candidates.push("warp.coverage".into());
        }
        let mut parent = field.as_str();
        while let Some(end) = parent.rfind(['.', '[']) {
            parent = &parent[..end];
            candidates.push(parent.to_owned());
        }
        candidates.push("preset".into());
        let found = candidates
            .iter()
            .find_map(|c| self.spans.get(c).map(|s| (c, s)));
        let note = match found {
            Some((c, _)) if *c == field => None,
            _ => Some(format!(
                "the file does not set '{field}'; its value comes from the preset"
            )),
        };
        FabricFileError {
            file: self.file.to_owned(),
            position: found.map(|(_, s)| Position::of_offset(self.text, s.start)),
            kind: Box::new(ErrorKind::Invalid {
                field,
                problem,
                note,
            }),
        }
    }
}

/// What a file without a preset is read onto: its thread parameters must all be given
/// (all but `lengths`, which is `None` unless given); the options are the spec's defaults.
fn blank() -> FabricParams {
    let thread = ThreadParams {
        eta: f32::NAN,
        albedo: Rgb::ZERO,
        kd: f32::NAN,
        gamma_s: f32::NAN,
        gamma_v: f32::NAN,
        coverage: f32::NAN,
        offsets: Vec::new(),
        lengths: None,
    };
    FabricParams {
        threads: [thread.clone(), thread],
        gap: Rgb::ZERO,
        quadrature: Quadrature::default(),
        tangent_samples: None,
        fresnel: FresnelMode::default(),
    }
}

/// `"a" or "b"`.
fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(" or ")
}

/// "a string", "an integer", ... for a TOML value.
pub(crate) fn describe_value(value: &DeValue<'_>) -> String {
    describe(value)
}

fn describe(value: &DeValue<'_>) -> String {
    match value {
        DeValue::String(s) => format!("the string \"{s}\""),
        DeValue::Integer(_) => "an integer".into(),
        DeValue::Float(_) => "a float".into(),
        DeValue::Boolean(b) => format!("the boolean {b}"),
        DeValue::Datetime(_) => "a date-time".into(),
        DeValue::Array(_) => "an array".into(),
        DeValue::Table(_) => "a table".into(),
    }
}
