//! The lexical layer of a WIF draft (weave spec 2.4.1): a Windows INI file read as
//! Latin-1 bytes, with sections and keys compared case-insensitively.

use std::collections::HashMap;

use super::WifError;

/// The sections the draft reader uses; an error of form inside one of them is fatal.
pub(super) const READ_SECTIONS: &[&str] = &[
    "WIF",
    "WEAVING",
    "WARP",
    "WEFT",
    "THREADING",
    "LIFTPLAN",
    "TIEUP",
    "TREADLING",
    "COLOR PALETTE",
    "COLOR TABLE",
    "WARP COLORS",
    "WEFT COLORS",
];

/// One `KEY=VALUE` line.
#[derive(Debug, Clone)]
pub(super) struct Entry {
    /// Normalised key: trimmed, whitespace runs as one space, upper case.
    pub key: String,
    /// The value, comment removed, trimmed.
    pub value: String,
    /// 1-based line.
    pub line: usize,
}

/// One section: its entries in file order.
#[derive(Debug, Clone, Default)]
pub(super) struct Section {
    pub entries: Vec<Entry>,
}

impl Section {
    /// The entry of `key` (normalised, upper case), if present.
    pub fn get(&self, key: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.key == key)
    }
}

/// The parsed file: its sections by normalised name, and the warnings of form.
#[derive(Debug, Default)]
pub(super) struct Ini {
    pub sections: HashMap<String, Section>,
    pub warnings: Vec<(Option<usize>, String)>,
}

/// Trims, collapses whitespace runs to one space, upper-cases.
fn normalise(name: &str) -> String {
    name.split([' ', '\t'])
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
        .to_uppercase()
}

/// Removes a `;` comment (at the start, or after a space or tab) and trims.
fn strip_comment(value: &str) -> &str {
    let bytes = value.as_bytes();
    let mut end = value.len();
    for (k, &b) in bytes.iter().enumerate() {
        if b == b';' && (k == 0 || bytes[k - 1] == b' ' || bytes[k - 1] == b'\t') {
            end = k;
            break;
        }
    }
    value[..end].trim_matches([' ', '\t'])
}

/// Splits the text into lines at CR LF, LF or CR.
fn lines(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let (mut start, mut k) = (0, 0);
    while k < bytes.len() {
        match bytes[k] {
            b'\n' => {
                out.push(&text[start..k]);
                start = k + 1;
            }
            b'\r' => {
                out.push(&text[start..k]);
                if bytes.get(k + 1) == Some(&b'\n') {
                    k += 1;
                }
                start = k + 1;
            }
            _ => {}
        }
        k += 1;
    }
    if start < bytes.len() {
        out.push(&text[start..]);
    }
    out
}

impl Ini {
    /// Reads `text` (already decoded); fatal errors of form in read sections.
    pub fn parse(text: &str, file: &str) -> Result<Ini, WifError> {
        let mut ini = Ini::default();
        let mut current: Option<String> = None;
        // Sections whose errors of form have been warned about once.
        let mut warned: Vec<String> = Vec::new();
        // A repeated header of an ignored section: its lines are skipped.
        let mut skipping = false;
        for (index, raw) in lines(text).into_iter().enumerate() {
            let line = index + 1;
            let trimmed = raw.trim_matches([' ', '\t']);
            if trimmed.is_empty() || trimmed.starts_with(';') || trimmed.starts_with('#') {
                continue;
            }
            let fault = |ini: &mut Ini,
                         warned: &mut Vec<String>,
                         section: Option<&str>,
                         message: String| {
                match section {
                    Some(s) if READ_SECTIONS.contains(&s) => Err(WifError::at(file, line, message)),
                    _ => {
                        let name = section.unwrap_or("").to_owned();
                        if !warned.contains(&name) {
                            warned.push(name.clone());
                            let place = if name.is_empty() {
                                "before the first section".to_owned()
                            } else {
                                format!("in [{name}]")
                            };
                            ini.warnings
                                .push((Some(line), format!("{message} {place} (ignored)")));
                        }
                        Ok(())
                    }
                }
            };
            if let Some(rest) = trimmed.strip_prefix('[') {
                let Some(name) = rest.strip_suffix(']') else {
                    let message = format!("a section header must end with ']': {trimmed}");
                    fault(&mut ini, &mut warned, current.as_deref(), message)?;
                    continue;
                };
                let name = normalise(name);
                if ini.sections.contains_key(&name) {
                    let message = format!("section [{name}] appears twice");
                    fault(&mut ini, &mut warned, Some(&name), message)?;
                    skipping = true;
                    current = Some(name);
                    continue;
                }
                skipping = false;
                ini.sections.insert(
                    name.clone(),
                    Section {
                        entries: Vec::new(),
                    },
                );
                current = Some(name);
                continue;
            }
            if skipping {
                continue;
            }
            let Some(split) = trimmed.find(['=', ':']) else {
                let message =
                    format!("expected KEY=VALUE, a [SECTION] or a comment, got '{trimmed}'");
                fault(&mut ini, &mut warned, current.as_deref(), message)?;
                continue;
            };
            let key = normalise(&trimmed[..split]);
            let value = strip_comment(&trimmed[split + 1..]).to_owned();
            let Some(name) = current.clone() else {
                let message = format!("key '{key}' before the first section");
                fault(&mut ini, &mut warned, None, message)?;
                continue;
            };
            let section = ini.sections.get_mut(&name).expect("current section exists");
            if section.get(&key).is_some() {
                let message = format!("key '{key}' appears twice in [{name}]");
                fault(&mut ini, &mut warned, Some(&name), message)?;
                continue;
            }
            section.entries.push(Entry { key, value, line });
        }
        Ok(ini)
    }
}

/// An integer of weave spec 2.4.1 rule 6: an optional `+`, then digits.
pub(super) fn integer(text: &str) -> Option<u64> {
    let digits = text.strip_prefix('+').unwrap_or(text);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// A list of integers separated by commas; empty text is the empty list.
pub(super) fn list(text: &str) -> Option<Vec<u64>> {
    if text.is_empty() {
        return Some(Vec::new());
    }
    text.split(',')
        .map(|p| integer(p.trim_matches([' ', '\t'])))
        .collect()
}

/// A boolean: `true yes on 1` or `false no off 0`, any case.
pub(super) fn boolean(text: &str) -> Option<bool> {
    match text.to_ascii_lowercase().as_str() {
        "true" | "yes" | "on" | "1" => Some(true),
        "false" | "no" | "off" | "0" => Some(false),
        _ => None,
    }
}
