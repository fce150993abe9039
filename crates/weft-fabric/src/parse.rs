//! Reading a fabric from TOML: a walk over toml's spanned document tree, so that every
//! problem can be reported at its line and column.

use crate::error::{ErrorKind, FabricFileError, Position};
use crate::suggest::nearest;
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeTable, DeValue};
use weft_bsdf::{FabricError, FabricParams, FresnelMode, Quadrature, Rgb, SET_NAMES, ThreadParams};

/// The keys allowed at the top level of a fabric file.
pub const TOP_KEYS: &[&str] = &[
    "preset",
    "gap",
    "quadrature",
    "tangent_samples",
    "fresnel",
    "warp",
    "weft",
];

/// The keys allowed in `[warp]` and `[weft]`.
pub const THREAD_KEYS: &[&str] = &[
    "eta", "albedo", "kd", "gamma_s", "gamma_v", "coverage", "offsets", "lengths",
];

/// The largest `tangent_samples` a file or the command line may ask for: far beyond the
/// 1024 nodes the spec's convergence check uses, and small enough that building the
/// quadrature nodes cannot exhaust memory.
pub const MAX_TANGENT_SAMPLES: u32 = 65_536;

/// The names `quadrature = "..."` accepts, in the order of [`Quadrature`]'s variants.
pub const QUADRATURE_NAMES: [&str; 2] = ["midpoint", "control-points"];

/// The names `fresnel = "..."` accepts, in the order of [`FresnelMode`]'s variants.
pub const FRESNEL_NAMES: [&str; 2] = ["exact", "schlick"];

/// Parses one fabric from TOML `text`; `file` names it in error messages.
///
/// The result has passed the model's validation ([`FabricParams::validate`]), so
/// `weft_bsdf::Fabric::new` accepts it.
pub fn parse(text: &str, file: &str) -> Result<FabricParams, FabricFileError> {
    let document = DeTable::parse(text).map_err(|e| {
        let position = e.span().map(|s| Position::of_offset(text, s.start));
        FabricFileError {
            file: file.to_owned(),
            position,
            kind: Box::new(ErrorKind::Syntax {
                message: e.message().trim().to_owned(),
            }),
        }
    })?;
    from_table(document.get_ref(), text, file)
}

/// Reads a fabric from an already parsed TOML table, e.g. a fabric table inside a scene
/// file. `text` is the whole document the table was parsed from (its spans index into
/// it) and `file` names it in error messages.
pub fn from_table(
    table: &DeTable<'_>,
    text: &str,
    file: &str,
) -> Result<FabricParams, FabricFileError> {
    let mut reader = Reader {
        text,
        file,
        spans: HashMap::new(),
        errors: Vec::new(),
    };
    let params = reader.fabric(table);
    reader.finish(params)
}

/// The thread parameters a file sets for one thread set; `None` where it sets nothing.
#[derive(Default)]
struct ThreadFields {
    eta: Option<f32>,
    albedo: Option<Rgb>,
    kd: Option<f32>,
    gamma_s: Option<f32>,
    gamma_v: Option<f32>,
    coverage: Option<f32>,
    offsets: Option<Vec<f32>>,
    lengths: Option<Vec<f32>>,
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

    /// The whole document: the preset first (it is the base), then everything else.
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
        let fields = [0, 1].map(|j| {
            let name = SET_NAMES[j];
            match table.get_key_value(name) {
                Some((key, value)) => self.thread(name, key, value),
                None => ThreadFields::default(),
            }
        });
        let gap = table.get("gap").map(|v| self.rgb("gap", v));
        let quadrature = table.get("quadrature").map(|v| {
            self.choice("quadrature", v, &QUADRATURE_NAMES)
                .map(|i| [Quadrature::Midpoint, Quadrature::ControlPoints][i])
        });
        let fresnel = table.get("fresnel").map(|v| {
            self.choice("fresnel", v, &FRESNEL_NAMES)
                .map(|i| [FresnelMode::Exact, FresnelMode::Schlick][i])
        });
        let tangent_samples = table
            .get("tangent_samples")
            .map(|v| self.tangent_samples(v));
        if !base_ok {
            return None;
        }

        let [warp, weft] = fields;
        let warp = self.merge(0, warp, table.contains_key("warp"), base.as_ref());
        let weft = self.merge(1, weft, table.contains_key("weft"), base.as_ref());
        // Options the file leaves out come from the preset, else the spec's defaults.
        Some(FabricParams {
            threads: [warp?, weft?],
            gap: match gap {
                Some(gap) => gap?,
                None => base.as_ref().map_or(Rgb::ZERO, |b| b.gap),
            },
            quadrature: match quadrature {
                Some(q) => q?,
                None => base
                    .as_ref()
                    .map_or_else(Quadrature::default, |b| b.quadrature),
            },
            tangent_samples: match tangent_samples {
                Some(n) => Some(n?),
                None => base.as_ref().and_then(|b| b.tangent_samples),
            },
            fresnel: match fresnel {
                Some(f) => f?,
                None => base
                    .as_ref()
                    .map_or_else(FresnelMode::default, |b| b.fresnel),
            },
        })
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

    /// One `[warp]` or `[weft]` table.
    fn thread(
        &mut self,
        set: &str,
        key: &Spanned<std::borrow::Cow<'_, str>>,
        value: &Value<'_>,
    ) -> ThreadFields {
        let mut fields = ThreadFields::default();
        let Some(table) = value.get_ref().as_table() else {
            self.wrong_type(set, value, "a table ([warp] or warp = { ... })");
            return fields;
        };
        // From the `[` of a `[warp]` header, or the key of `warp = { ... }`.
        let start = key.span().start.min(value.span().start);
        self.spans.insert(set.to_owned(), start..key.span().end);
        let section = format!("[{set}]");
        for (key, value) in table.iter() {
            let name = key.get_ref().as_ref();
            let path = format!("{set}.{name}");
            self.spans.insert(path.clone(), key.span());
            match name {
                "eta" => fields.eta = self.number(&path, value),
                "albedo" => fields.albedo = self.rgb(&path, value),
                "kd" => fields.kd = self.number(&path, value),
                "gamma_s" => fields.gamma_s = self.number(&path, value),
                "gamma_v" => fields.gamma_v = self.number(&path, value),
                "coverage" => fields.coverage = self.number(&path, value),
                "offsets" => fields.offsets = self.numbers(&path, value),
                "lengths" => fields.lengths = self.numbers(&path, value),
                _ => {
                    self.spans.remove(&path);
                    self.unknown_key(key, &section, THREAD_KEYS);
                }
            }
        }
        fields
    }

    /// The file's values over the preset's, or, without a preset, the file's values with
    /// every one but `lengths` required. `present`: the file has a `warp`/`weft` key.
    fn merge(
        &mut self,
        j: usize,
        fields: ThreadFields,
        present: bool,
        base: Option<&FabricParams>,
    ) -> Option<ThreadParams> {
        let set = SET_NAMES[j];
        if let Some(base) = base {
            let base = base.threads[j].clone();
            return Some(ThreadParams {
                eta: fields.eta.unwrap_or(base.eta),
                albedo: fields.albedo.unwrap_or(base.albedo),
                kd: fields.kd.unwrap_or(base.kd),
                gamma_s: fields.gamma_s.unwrap_or(base.gamma_s),
                gamma_v: fields.gamma_v.unwrap_or(base.gamma_v),
                coverage: fields.coverage.unwrap_or(base.coverage),
                offsets: fields.offsets.unwrap_or(base.offsets),
                lengths: fields.lengths.or(base.lengths),
            });
        }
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
            return None;
        };
        let given = [
            ("eta", fields.eta.is_some()),
            ("albedo", fields.albedo.is_some()),
            ("kd", fields.kd.is_some()),
            ("gamma_s", fields.gamma_s.is_some()),
            ("gamma_v", fields.gamma_v.is_some()),
            ("coverage", fields.coverage.is_some()),
            ("offsets", fields.offsets.is_some()),
        ];
        for (name, is_set) in given {
            let path = format!("{set}.{name}");
            // A key that is there with a bad value has its own error already.
            if !is_set && !self.spans.contains_key(&path) {
                self.error(Some(header.clone()), ErrorKind::Missing { key: path });
            }
        }
        Some(ThreadParams {
            eta: fields.eta?,
            albedo: fields.albedo?,
            kd: fields.kd?,
            gamma_s: fields.gamma_s?,
            gamma_v: fields.gamma_v?,
            coverage: fields.coverage?,
            offsets: fields.offsets?,
            lengths: fields.lengths,
        })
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

    /// A string that must be one of `names`; returns its index.
    fn choice(&mut self, path: &str, value: &Value<'_>, names: &[&'static str]) -> Option<usize> {
        let quoted = names
            .iter()
            .map(|n| format!("\"{n}\""))
            .collect::<Vec<_>>()
            .join(" or ");
        let Some(s) = value.get_ref().as_str() else {
            self.wrong_type(path, value, &quoted);
            return None;
        };
        let index = names.iter().position(|n| *n == s);
        if index.is_none() {
            self.error(
                Some(value.span()),
                ErrorKind::Invalid {
                    field: path.to_owned(),
                    problem: format!("expected {quoted}, got \"{s}\""),
                    note: None,
                },
            );
        }
        index
    }

    fn tangent_samples(&mut self, value: &Value<'_>) -> Option<u32> {
        let expected = format!("an integer from 1 to {MAX_TANGENT_SAMPLES}");
        let Some(i) = value.get_ref().as_integer() else {
            self.wrong_type("tangent_samples", value, &expected);
            return None;
        };
        match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(n) if (1..=i64::from(MAX_TANGENT_SAMPLES)).contains(&n) => Some(n as u32),
            _ => {
                self.error(
                    Some(value.span()),
                    ErrorKind::Invalid {
                        field: "tangent_samples".into(),
                        problem: format!("expected {expected}, got {i}"),
                        note: None,
                    },
                );
                None
            }
        }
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

/// "a string", "an integer", ... for a TOML value.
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
