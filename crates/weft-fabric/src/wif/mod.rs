//! A reader of WIF weaving drafts (weave spec section 2.4): bytes in; the weave matrix,
//! the thread colours and the warnings out; no file access. Every error names the file
//! and the line.

mod ini;

use ini::{Entry, Ini, Section, boolean, integer, list};
use std::fmt;
use weft_bsdf::Rgb;
use weft_bsdf::weave::{MAX_REPEAT, ThreadColors, WeaveMatrix};

/// The largest draft read, in bytes.
pub const MAX_WIF_BYTES: usize = 16 << 20;

/// A fatal problem of a draft: `FILE:LINE: message` (line 1 for something missing).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct WifError {
    /// The draft's name as given by the caller.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl WifError {
    fn at(file: &str, line: usize, message: impl Into<String>) -> WifError {
        WifError {
            file: file.to_owned(),
            line,
            message: message.into(),
        }
    }
}

/// A non-fatal remark about a draft, with its line when it has one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WifWarning {
    /// The draft's name.
    pub file: String,
    /// 1-based line, when the remark is about one.
    pub line: Option<usize>,
    /// What was noticed.
    pub message: String,
}

impl fmt::Display for WifWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: warning: {}", self.file, self.message),
            None => write!(f, "{}: warning: {}", self.file, self.message),
        }
    }
}

/// Per warp end and per weft pick, an sRGB-encoded colour in [0, 1], or `None`.
pub type EncodedColors = [Vec<Option<[f64; 3]>>; 2];

/// A draft read: the matrix (end e is row e - 1, pick p column p - 1) and the thread
/// colours, sRGB-encoded in [0, 1] as the draft gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct WifDraft {
    /// The weave matrix W, rising-shed face up.
    pub matrix: WeaveMatrix,
    /// Per warp end and per weft pick, the encoded colour, when colours were read.
    pub colors: Option<EncodedColors>,
    /// Everything noticed that did not stop the reading.
    pub warnings: Vec<WifWarning>,
}

/// The sRGB decoding of weave spec 2.4.5.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl WifDraft {
    /// The thread colours in linear RGB (weave spec 2.4.5), for the BSDF.
    pub fn thread_colors(&self) -> Option<ThreadColors> {
        let [warp, weft] = self.colors.as_ref()?;
        let linear = |list: &Vec<Option<[f64; 3]>>| {
            list.iter()
                .map(|c| c.map(|c| Rgb::from_array(c.map(|v| srgb_to_linear(v) as f32))))
                .collect()
        };
        Some(ThreadColors {
            warp: linear(warp),
            weft: linear(weft),
        })
    }
}

/// Reads a WIF draft from its bytes; `file` names it in messages. `use_colors` reads and
/// validates the colour sections (the fabric's `wif_colors`).
pub fn read_wif(bytes: &[u8], file: &str, use_colors: bool) -> Result<WifDraft, WifError> {
    if bytes.len() > MAX_WIF_BYTES {
        return Err(WifError::at(
            file,
            1,
            format!(
                "the draft has {} bytes, more than the 16 MiB a draft may have",
                bytes.len()
            ),
        ));
    }
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    // Latin-1: every byte is the code point of its value.
    let text: String = bytes.iter().map(|&b| char::from(b)).collect();
    let ini = Ini::parse(&text, file)?;
    Reader {
        file,
        ini: &ini,
        warnings: Vec::new(),
    }
    .draft(use_colors)
}

struct Reader<'a> {
    file: &'a str,
    ini: &'a Ini,
    warnings: Vec<WifWarning>,
}

impl<'a> Reader<'a> {
    fn err(&self, line: usize, message: impl Into<String>) -> WifError {
        WifError::at(self.file, line, message)
    }

    fn warn(&mut self, line: Option<usize>, message: impl Into<String>) {
        self.warnings.push(WifWarning {
            file: self.file.to_owned(),
            line,
            message: message.into(),
        });
    }

    fn section(&self, name: &str) -> Option<&'a Section> {
        self.ini.sections.get(name)
    }

    /// An optional integer key with a lower bound.
    fn bounded(
        &self,
        section: &str,
        key: &str,
        min: u64,
    ) -> Result<Option<(u64, usize)>, WifError> {
        let Some(e) = self.section(section).and_then(|s| s.get(key)) else {
            return Ok(None);
        };
        match integer(&e.value) {
            Some(n) if n >= min => Ok(Some((n, e.line))),
            _ => {
                // The key as drafts write it: `Threads`, `Shafts`, `Treadles`.
                let name = key[..1].to_owned() + &key[1..].to_lowercase();
                Err(self.err(
                    e.line,
                    format!(
                        "[{section}] {name} must be an integer >= {min}, got '{}'",
                        e.value
                    ),
                ))
            }
        }
    }

    /// The entries of a numbered section: (number, list, line), numbers checked against
    /// `max` (when given) and the list elements against `element_max`.
    fn numbered(
        &self,
        section: &str,
        max: Option<(u64, &str)>,
        element_max: Option<(u64, &str)>,
    ) -> Result<Vec<(u64, Vec<u64>, usize)>, WifError> {
        let Some(s) = self.section(section) else {
            return Ok(Vec::new());
        };
        let mut out = Vec::with_capacity(s.entries.len());
        for Entry { key, value, line } in &s.entries {
            let n = match integer(key) {
                Some(n) if n >= 1 => n,
                _ => {
                    return Err(self.err(
                        *line,
                        format!("[{section}] keys must be positive integers, got '{key}'"),
                    ));
                }
            };
            if let Some((max, what)) = max {
                if n > max {
                    return Err(self.err(*line, format!("{what} {n} out of range 1..{max}")));
                }
            }
            let Some(items) = list(value) else {
                return Err(self.err(
                    *line,
                    format!("[{section}] {key}: expected non-negative integers separated by commas, got '{value}'"),
                ));
            };
            let items: Vec<u64> = items.into_iter().filter(|&i| i != 0).collect();
            if let Some((max, what)) = element_max {
                if let Some(&bad) = items.iter().find(|&&i| i > max) {
                    return Err(self.err(*line, format!("{what} {bad} out of range 1..{max}")));
                }
            }
            out.push((n, items, *line));
        }
        Ok(out)
    }

    fn draft(mut self, use_colors: bool) -> Result<WifDraft, WifError> {
        let Some(wif) = self.section("WIF") else {
            return Err(self.err(1, "not a WIF file: no [WIF] section"));
        };
        if let Some(v) = wif.get("VERSION") {
            if v.value != "1.0" && v.value != "1.1" {
                let (line, value) = (v.line, v.value.clone());
                self.warn(
                    Some(line),
                    format!("WIF version '{value}' (expected 1.0 or 1.1); read as 1.1"),
                );
            }
        }
        let shafts = self.bounded("WEAVING", "SHAFTS", 1)?.map(|s| s.0);
        let treadles = self.bounded("WEAVING", "TREADLES", 0)?.map(|s| s.0);
        let rising = match self.section("WEAVING").and_then(|s| s.get("RISING SHED")) {
            Some(e) => boolean(&e.value).ok_or_else(|| {
                self.err(
                    e.line,
                    format!(
                        "Rising Shed must be a boolean (true/false, yes/no, on/off, 1/0), got '{}'",
                        e.value
                    ),
                )
            })?,
            None => {
                self.warn(
                    None,
                    "no Rising Shed in [WEAVING]; a rising shed is assumed",
                );
                true
            }
        };
        let threads = [
            self.bounded("WARP", "THREADS", 1)?.map(|t| t.0),
            self.bounded("WEFT", "THREADS", 1)?.map(|t| t.0),
        ];
        if self.section("THREADING").is_none() {
            return Err(self.err(1, "no [THREADING] section"));
        }
        let has_lift = self.section("LIFTPLAN").is_some();
        let has_tie = self.section("TIEUP").is_some() && self.section("TREADLING").is_some();
        if !has_lift && !has_tie {
            return Err(self.err(
                1,
                "no [LIFTPLAN], and not both [TIEUP] and [TREADLING]: the draft says nothing of the picks",
            ));
        }
        let shaft_bound = shafts.map(|s| (s, "shaft"));
        let threading = self.numbered("THREADING", threads[0].map(|t| (t, "end")), shaft_bound)?;
        let liftplan = self.numbered("LIFTPLAN", threads[1].map(|t| (t, "pick")), shaft_bound)?;
        let tieup = self.numbered("TIEUP", treadles.map(|t| (t, "treadle")), shaft_bound)?;
        let treadling = self.numbered(
            "TREADLING",
            threads[1].map(|t| (t, "pick")),
            treadles.map(|t| (t, "treadle")),
        )?;

        // The repeat's size: Threads, else the largest number used.
        let n1 = match threads[0] {
            Some(n) => n,
            None => {
                let n = threading.iter().map(|e| e.0).max().unwrap_or(0);
                self.warn(
                    None,
                    format!("no Threads in [WARP]; {n} ends inferred from [THREADING]"),
                );
                n
            }
        };
        let n2 = match threads[1] {
            Some(n) => n,
            None => {
                let picks = if has_lift { &liftplan } else { &treadling };
                let n = picks.iter().map(|e| e.0).max().unwrap_or(0);
                self.warn(None, format!("no Threads in [WEFT]; {n} picks inferred"));
                n
            }
        };
        for (n, set) in [(n1, "ends (warp threads)"), (n2, "picks (weft threads)")] {
            if n == 0 || n > MAX_REPEAT as u64 {
                return Err(self.err(
                    1,
                    format!("the repeat has {n} {set}; expected 1 to {MAX_REPEAT}"),
                ));
            }
        }
        let (n1, n2) = (n1 as usize, n2 as usize);
        let mut ends: Vec<Vec<u64>> = vec![Vec::new(); n1];
        for (e, shafts, _) in threading {
            ends[e as usize - 1] = shafts;
        }
        let ties: std::collections::HashMap<u64, Vec<u64>> =
            tieup.into_iter().map(|(t, s, _)| (t, s)).collect();
        let mut tie_lift: Vec<Vec<u64>> = vec![Vec::new(); n2];
        for (p, pressed, _) in &treadling {
            if (*p as usize) <= n2 {
                let mut shafts: Vec<u64> = pressed
                    .iter()
                    .flat_map(|t| ties.get(t).cloned().unwrap_or_default())
                    .collect();
                shafts.sort_unstable();
                shafts.dedup();
                tie_lift[*p as usize - 1] = shafts;
            }
        }
        let lift = if has_lift {
            let mut lift: Vec<Vec<u64>> = vec![Vec::new(); n2];
            for (p, shafts, _) in liftplan {
                if (p as usize) <= n2 {
                    let mut shafts = shafts;
                    shafts.sort_unstable();
                    shafts.dedup();
                    lift[p as usize - 1] = shafts;
                }
            }
            if has_tie && lift != tie_lift {
                self.warn(
                    None,
                    "[LIFTPLAN] and [TIEUP] with [TREADLING] disagree; the liftplan is used",
                );
            }
            lift
        } else {
            tie_lift
        };

        let unthreaded: Vec<usize> = (0..n1)
            .filter(|&e| ends[e].is_empty())
            .map(|e| e + 1)
            .collect();
        if !unthreaded.is_empty() {
            let first: Vec<String> = unthreaded.iter().take(5).map(usize::to_string).collect();
            self.warn(
                None,
                format!(
                    "{} ends on no shaft (first: {})",
                    unthreaded.len(),
                    first.join(", ")
                ),
            );
        }
        let empty: Vec<usize> = (0..n2)
            .filter(|&p| lift[p].is_empty())
            .map(|p| p + 1)
            .collect();
        if !empty.is_empty() {
            let first: Vec<String> = empty.iter().take(5).map(usize::to_string).collect();
            self.warn(
                None,
                format!(
                    "{} picks lift nothing (first: {})",
                    empty.len(),
                    first.join(", ")
                ),
            );
        }
        let rows: Vec<Vec<bool>> = (0..n1)
            .map(|e| {
                (0..n2)
                    .map(|p| {
                        let raised = ends[e].iter().any(|s| lift[p].contains(s));
                        raised == rising
                    })
                    .collect()
            })
            .collect();
        let matrix =
            WeaveMatrix::from_rows(&rows, "wif").map_err(|e| self.err(1, e.to_string()))?;
        let colors = if use_colors {
            self.colors([n1, n2])?
        } else {
            None
        };
        Ok(WifDraft {
            matrix,
            colors,
            warnings: self.warnings,
        })
    }

    /// The thread colours (weave spec 2.4.5), or `None` when no thread has an index.
    fn colors(&mut self, n: [usize; 2]) -> Result<Option<EncodedColors>, WifError> {
        // Each thread's colour index and the line that gave it.
        let mut index: [Vec<Option<(u64, usize)>>; 2] = [vec![None; n[0]], vec![None; n[1]]];
        for (k, (set, list)) in [("WARP", "WARP COLORS"), ("WEFT", "WEFT COLORS")]
            .into_iter()
            .enumerate()
        {
            let default = match self.section(set).and_then(|s| s.get("COLOR")) {
                Some(e) => {
                    let first = e
                        .value
                        .split(',')
                        .next()
                        .unwrap_or("")
                        .trim_matches([' ', '\t']);
                    match integer(first) {
                        Some(i) => Some((i, e.line)),
                        None => {
                            return Err(self.err(
                                e.line,
                                format!("[{set}] Color must be a colour index, got '{}'", e.value),
                            ));
                        }
                    }
                }
                None => None,
            };
            index[k].fill(default);
            if let Some(s) = self.section(list) {
                for e in &s.entries {
                    let t = match integer(&e.key) {
                        Some(t) if t >= 1 => t,
                        _ => {
                            return Err(self.err(
                                e.line,
                                format!("[{list}] keys must be positive integers, got '{}'", e.key),
                            ));
                        }
                    };
                    if t > n[k] as u64 {
                        let what = if k == 0 { "end" } else { "pick" };
                        return Err(
                            self.err(e.line, format!("{what} {t} out of range 1..{}", n[k]))
                        );
                    }
                    if e.value.is_empty() {
                        continue;
                    }
                    let Some(i) = integer(&e.value) else {
                        return Err(self.err(
                            e.line,
                            format!(
                                "[{list}] {}: expected a colour index, got '{}'",
                                e.key, e.value
                            ),
                        ));
                    };
                    index[k][t as usize - 1] = Some((i, e.line));
                }
            }
        }
        if index.iter().flatten().all(Option::is_none) {
            return Ok(None);
        }
        let palette = self.section("COLOR PALETTE");
        let (min, max) = match palette.and_then(|s| s.get("RANGE")) {
            Some(e) => {
                let range = list(&e.value).filter(|r| r.len() == 2 && r[0] < r[1]);
                match range {
                    Some(r) => (r[0], r[1]),
                    None => {
                        return Err(self.err(
                            e.line,
                            format!("[COLOR PALETTE] Range must be two integers min,max with min < max, got '{}'", e.value),
                        ));
                    }
                }
            }
            None => {
                self.warn(
                    None,
                    "colours used but no Range in [COLOR PALETTE]; 0,255 assumed",
                );
                (0, 255)
            }
        };
        if let Some(e) = palette.and_then(|s| s.get("FORM")) {
            if !e.value.eq_ignore_ascii_case("RGB") {
                return Err(self.err(
                    e.line,
                    format!("[COLOR PALETTE] Form must be RGB, got '{}'", e.value),
                ));
            }
        }
        let mut table = std::collections::HashMap::new();
        let entries = self
            .section("COLOR TABLE")
            .map(|s| s.entries.clone())
            .unwrap_or_default();
        for e in &entries {
            let k = match integer(&e.key) {
                Some(k) if k >= 1 => k,
                _ => {
                    return Err(self.err(
                        e.line,
                        format!(
                            "[COLOR TABLE] keys must be positive integers, got '{}'",
                            e.key
                        ),
                    ));
                }
            };
            let rgb = list(&e.value)
                .filter(|v| v.len() == 3 && v.iter().all(|&c| (min..=max).contains(&c)));
            let Some(rgb) = rgb else {
                return Err(self.err(
                    e.line,
                    format!(
                        "[COLOR TABLE] {k}: expected three integers in {min}..{max}, got '{}'",
                        e.value
                    ),
                ));
            };
            let span = (max - min) as f64;
            table.insert(k, [0, 1, 2].map(|c| (rgb[c] - min) as f64 / span));
        }
        if let Some(e) = palette.and_then(|s| s.get("ENTRIES")) {
            if integer(&e.value) != Some(table.len() as u64) {
                let (line, value) = (e.line, e.value.clone());
                self.warn(
                    Some(line),
                    format!(
                        "Entries={value} but [COLOR TABLE] has {} entries",
                        table.len()
                    ),
                );
            }
        }
        let mut out: EncodedColors = [Vec::new(), Vec::new()];
        for k in 0..2 {
            for entry in &index[k] {
                out[k].push(match entry {
                    Some((i, line)) => Some(*table.get(i).ok_or_else(|| {
                        self.err(*line, format!("colour index {i} is not in [COLOR TABLE]"))
                    })?),
                    None => None,
                });
            }
            if out[k].iter().any(Option::is_none) {
                let set = ["warp", "weft"][k];
                self.warn(
                    None,
                    format!("some {set} threads have no colour; they keep the fabric's albedo"),
                );
            }
        }
        Ok(Some(out))
    }
}
