//! The format's keys and the one mapping of each onto [`FabricParams`]: setting a
//! parameter by its dotted key (`warp.eta`, `quadrature`) with [`apply_override`].
//!
//! The TOML reader sets every key it reads this way, and hosts that carry fabric
//! parameters in a syntax of their own (a scene file's properties) do the same, so the
//! names of the keys and options, their types and their ranges are written once.

use weft_bsdf::{FabricParams, FresnelMode, Quadrature, Rgb, ThreadParams};

use crate::error::Suggestion;
use crate::suggest::nearest;

/// The keys allowed at the top level of a fabric file.
pub const TOP_KEYS: &[&str] = &[
    "preset",
    "gap",
    "quadrature",
    "tangent_samples",
    "fresnel",
    "warp",
    "weft",
    "transmission",
    "weave",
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

/// Every key [`apply_override`] sets, dotted as in error messages: the [`THREAD_KEYS`]
/// of `warp`, then of `weft`, then `gap`, `quadrature`, `fresnel` and `tangent_samples`.
/// A host that reads overrides in this order reports the first bad one of them.
pub const OVERRIDE_KEYS: [&str; 20] = [
    "warp.eta",
    "warp.albedo",
    "warp.kd",
    "warp.gamma_s",
    "warp.gamma_v",
    "warp.coverage",
    "warp.offsets",
    "warp.lengths",
    "weft.eta",
    "weft.albedo",
    "weft.kd",
    "weft.gamma_s",
    "weft.gamma_v",
    "weft.coverage",
    "weft.offsets",
    "weft.lengths",
    "gap",
    "quadrature",
    "fresnel",
    "tangent_samples",
];

/// The type of value a key takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OverrideKind {
    /// A number (`warp.eta`, `weft.gamma_s`; angles in degrees).
    Number,
    /// An RGB triple (`warp.albedo`, `gap`).
    Rgb,
    /// A list of numbers (`warp.offsets`, `warp.lengths`).
    Numbers,
    /// One of the names given (`quadrature`, `fresnel`).
    Name(&'static [&'static str]),
    /// An integer from 1 to [`MAX_TANGENT_SAMPLES`] (`tangent_samples`).
    Count,
}

impl OverrideKind {
    /// The kind of `key` (one of [`OVERRIDE_KEYS`]), `None` for any other key.
    pub fn of(key: &str) -> Option<OverrideKind> {
        Field::of(key).map(Field::kind)
    }

    /// "a number", "an RGB triple", ... for messages.
    fn describe(self) -> &'static str {
        match self {
            OverrideKind::Number => "a number",
            OverrideKind::Rgb => "an RGB triple",
            OverrideKind::Numbers => "a list of numbers",
            OverrideKind::Name(_) => "a name",
            OverrideKind::Count => "an integer",
        }
    }
}

/// A value for a key, as a host read it.
#[derive(Clone, Debug, PartialEq)]
pub enum OverrideValue {
    /// A number; an integer given for a number is read as one.
    Number(f32),
    /// An integer.
    Integer(i64),
    /// An RGB triple.
    Rgb(Rgb),
    /// A list of numbers.
    Numbers(Vec<f32>),
    /// A name (an option's value).
    Name(String),
}

impl OverrideValue {
    fn describe(&self) -> &'static str {
        match self {
            OverrideValue::Number(_) => "a number",
            OverrideValue::Integer(_) => "an integer",
            OverrideValue::Rgb(_) => "an RGB triple",
            OverrideValue::Numbers(_) => "a list of numbers",
            OverrideValue::Name(_) => "a name",
        }
    }
}

/// Why [`apply_override`] refused a value. `Display` says what is wrong without naming
/// the key's place: the host knows where the value was written and prefixes that.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// A key the format does not have.
    #[error(
        "unknown fabric key '{key}'; expected one of: {}{}",
        OVERRIDE_KEYS.join(", "),
        Suggestion(suggestion)
    )]
    UnknownKey {
        /// The key as given.
        key: String,
        /// The key nearest to `key`, if one is close.
        suggestion: Option<&'static str>,
    },
    /// A value of another type than the key takes.
    #[error("'{key}' takes {expected}, not {found}")]
    WrongType {
        /// The key.
        key: &'static str,
        /// What the key takes, e.g. `a number`.
        expected: &'static str,
        /// What was given.
        found: &'static str,
    },
    /// A name that is not one of the option's names.
    #[error(
        "unknown {key} '{name}'; expected one of: {}{}",
        expected.join(", "),
        Suggestion(suggestion)
    )]
    UnknownName {
        /// The option, `quadrature` or `fresnel`.
        key: &'static str,
        /// The name as given.
        name: String,
        /// The names the option takes.
        expected: &'static [&'static str],
        /// The name nearest to `name`, if one is close.
        suggestion: Option<&'static str>,
    },
    /// An integer outside its range.
    #[error("expected {min} ..= {max}, got {value}")]
    OutOfRange {
        /// The key, `tangent_samples`.
        key: &'static str,
        /// The integer given.
        value: i64,
        /// The smallest valid value.
        min: i64,
        /// The largest valid value.
        max: i64,
    },
}

/// Sets the parameter `key` (one of [`OVERRIDE_KEYS`]) of `params` to `value`, and
/// nothing else: `warp.offsets` keeps the lengths, `weft.eta` the warp's eta.
///
/// This checks what one key can check alone (its type, an option's name, the range of
/// `tangent_samples`); the fabric as a whole is checked by [`FabricParams::validate`]
/// once every key is set, since one value's validity can depend on another's.
///
/// ```
/// use weft_fabric::{OverrideValue, apply_override};
/// let mut params = weft_bsdf::preset("velvet").unwrap();
/// apply_override(&mut params, "weft.kd", OverrideValue::Number(0.25))?;
/// apply_override(&mut params, "quadrature", OverrideValue::Name("control-points".into()))?;
/// assert_eq!(params.threads[1].kd, 0.25);
///
/// let err = apply_override(&mut params, "fresnel", OverrideValue::Name("schlik".into()));
/// assert_eq!(
///     err.unwrap_err().to_string(),
///     "unknown fresnel 'schlik'; expected one of: exact, schlick; did you mean 'schlick'?"
/// );
/// # Ok::<(), weft_fabric::OverrideError>(())
/// ```
pub fn apply_override(
    params: &mut FabricParams,
    key: &str,
    value: OverrideValue,
) -> Result<(), OverrideError> {
    let Some(field) = Field::of(key) else {
        return Err(OverrideError::UnknownKey {
            key: key.to_owned(),
            suggestion: nearest(key, &OVERRIDE_KEYS),
        });
    };
    let key = field.key();
    let wrong = |value: &OverrideValue| OverrideError::WrongType {
        key,
        expected: field.kind().describe(),
        found: value.describe(),
    };
    let number = |value: OverrideValue| match value {
        OverrideValue::Number(x) => Ok(x),
        OverrideValue::Integer(i) => Ok(i as f32),
        other => Err(wrong(&other)),
    };
    let rgb = |value: OverrideValue| match value {
        OverrideValue::Rgb(c) => Ok(c),
        other => Err(wrong(&other)),
    };
    let numbers = |value: OverrideValue| match value {
        OverrideValue::Numbers(xs) => Ok(xs),
        other => Err(wrong(&other)),
    };
    match field {
        Field::Thread(set, name) => {
            let t: &mut ThreadParams = &mut params.threads[set];
            match name {
                ThreadKey::Eta => t.eta = number(value)?,
                ThreadKey::Albedo => t.albedo = rgb(value)?,
                ThreadKey::Kd => t.kd = number(value)?,
                ThreadKey::GammaS => t.gamma_s = number(value)?,
                ThreadKey::GammaV => t.gamma_v = number(value)?,
                ThreadKey::Coverage => t.coverage = number(value)?,
                ThreadKey::Offsets => t.offsets = numbers(value)?,
                ThreadKey::Lengths => t.lengths = Some(numbers(value)?),
            }
        }
        Field::Gap => params.gap = rgb(value)?,
        Field::Quadrature => {
            let i = name_index(key, &QUADRATURE_NAMES, value, wrong)?;
            params.quadrature = [Quadrature::Midpoint, Quadrature::ControlPoints][i];
        }
        Field::Fresnel => {
            let i = name_index(key, &FRESNEL_NAMES, value, wrong)?;
            params.fresnel = [FresnelMode::Exact, FresnelMode::Schlick][i];
        }
        Field::TangentSamples => {
            let n = match value {
                OverrideValue::Integer(n) => n,
                other => return Err(wrong(&other)),
            };
            let max = i64::from(MAX_TANGENT_SAMPLES);
            if !(1..=max).contains(&n) {
                return Err(OverrideError::OutOfRange {
                    key,
                    value: n,
                    min: 1,
                    max,
                });
            }
            params.tangent_samples = Some(n as u32);
        }
    }
    Ok(())
}

/// The name `quadrature = "..."` gives `q`.
pub(crate) fn quadrature_name(q: Quadrature) -> &'static str {
    match q {
        Quadrature::Midpoint => QUADRATURE_NAMES[0],
        Quadrature::ControlPoints => QUADRATURE_NAMES[1],
    }
}

/// The name `fresnel = "..."` gives `f`.
pub(crate) fn fresnel_name(f: FresnelMode) -> &'static str {
    match f {
        FresnelMode::Exact => FRESNEL_NAMES[0],
        FresnelMode::Schlick => FRESNEL_NAMES[1],
    }
}

/// The index in `names` of the name `value`.
fn name_index(
    key: &'static str,
    names: &'static [&'static str],
    value: OverrideValue,
    wrong: impl Fn(&OverrideValue) -> OverrideError,
) -> Result<usize, OverrideError> {
    let OverrideValue::Name(name) = value else {
        return Err(wrong(&value));
    };
    names
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| OverrideError::UnknownName {
            key,
            suggestion: nearest(&name, names),
            name,
            expected: names,
        })
}

/// A parameter of one thread set, in the order of [`THREAD_KEYS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ThreadKey {
    Eta,
    Albedo,
    Kd,
    GammaS,
    GammaV,
    Coverage,
    Offsets,
    Lengths,
}

const THREAD_FIELDS: [ThreadKey; 8] = [
    ThreadKey::Eta,
    ThreadKey::Albedo,
    ThreadKey::Kd,
    ThreadKey::GammaS,
    ThreadKey::GammaV,
    ThreadKey::Coverage,
    ThreadKey::Offsets,
    ThreadKey::Lengths,
];

/// A parameter of [`FabricParams`] a key sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    /// Thread set 0 (warp) or 1 (weft).
    Thread(usize, ThreadKey),
    Gap,
    Quadrature,
    Fresnel,
    TangentSamples,
}

impl Field {
    fn of(key: &str) -> Option<Field> {
        OVERRIDE_KEYS
            .iter()
            .position(|k| *k == key)
            .map(|i| match i {
                0..16 => Field::Thread(i / 8, THREAD_FIELDS[i % 8]),
                16 => Field::Gap,
                17 => Field::Quadrature,
                18 => Field::Fresnel,
                _ => Field::TangentSamples,
            })
    }

    /// The key, from [`OVERRIDE_KEYS`].
    fn key(self) -> &'static str {
        match self {
            Field::Thread(set, name) => OVERRIDE_KEYS[8 * set + name as usize],
            Field::Gap => OVERRIDE_KEYS[16],
            Field::Quadrature => OVERRIDE_KEYS[17],
            Field::Fresnel => OVERRIDE_KEYS[18],
            Field::TangentSamples => OVERRIDE_KEYS[19],
        }
    }

    fn kind(self) -> OverrideKind {
        match self {
            Field::Thread(_, ThreadKey::Albedo) | Field::Gap => OverrideKind::Rgb,
            Field::Thread(_, ThreadKey::Offsets | ThreadKey::Lengths) => OverrideKind::Numbers,
            Field::Thread(..) => OverrideKind::Number,
            Field::Quadrature => OverrideKind::Name(&QUADRATURE_NAMES),
            Field::Fresnel => OverrideKind::Name(&FRESNEL_NAMES),
            Field::TangentSamples => OverrideKind::Count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use weft_bsdf::SET_NAMES;

    #[test]
    fn override_keys_are_the_thread_keys_of_each_set_then_the_options() {
        let mut want: Vec<String> = SET_NAMES
            .iter()
            .flat_map(|s| THREAD_KEYS.iter().map(move |k| format!("{s}.{k}")))
            .collect();
        want.extend(["gap", "quadrature", "fresnel", "tangent_samples"].map(String::from));
        assert_eq!(OVERRIDE_KEYS.to_vec(), want);
        // The options are the top-level keys other than the preset, the tables and the
        // weave keys (`transmission`, `weave`), which overrides do not set.
        for k in &OVERRIDE_KEYS[16..] {
            assert!(TOP_KEYS.contains(k), "{k}");
        }
        assert_eq!(TOP_KEYS.len(), OVERRIDE_KEYS.len() - 16 + 5);
    }

    #[test]
    fn every_key_maps_to_its_own_field_and_back() {
        for (i, key) in OVERRIDE_KEYS.iter().enumerate() {
            let field = Field::of(key).unwrap();
            assert_eq!(field.key(), *key);
            if let Field::Thread(set, name) = field {
                assert_eq!(
                    format!("{}.{}", SET_NAMES[set], THREAD_KEYS[name as usize]),
                    *key
                );
                assert_eq!(8 * set + name as usize, i);
            }
        }
        assert_eq!(Field::of("warp"), None);
        assert_eq!(Field::of("preset"), None);
    }

    #[test]
    fn names_round_trip() {
        for q in [Quadrature::Midpoint, Quadrature::ControlPoints] {
            let mut p = weft_bsdf::preset("velvet").unwrap();
            let name = OverrideValue::Name(quadrature_name(q).into());
            apply_override(&mut p, "quadrature", name).unwrap();
            assert_eq!(p.quadrature, q);
        }
        for f in [FresnelMode::Exact, FresnelMode::Schlick] {
            let mut p = weft_bsdf::preset("velvet").unwrap();
            apply_override(
                &mut p,
                "fresnel",
                OverrideValue::Name(fresnel_name(f).into()),
            )
            .unwrap();
            assert_eq!(p.fresnel, f);
        }
    }

    #[test]
    fn refusals_say_what_was_expected() {
        let mut p = weft_bsdf::preset("velvet").unwrap();
        let before = p.clone();
        let e = apply_override(&mut p, "warp.gama_s", OverrideValue::Number(3.0)).unwrap_err();
        assert!(
            e.to_string().contains("did you mean 'warp.gamma_s'?"),
            "{e}"
        );
        let e = apply_override(&mut p, "gap", OverrideValue::Number(0.5)).unwrap_err();
        assert_eq!(e.to_string(), "'gap' takes an RGB triple, not a number");
        let e = apply_override(&mut p, "tangent_samples", OverrideValue::Integer(0)).unwrap_err();
        assert_eq!(e.to_string(), "expected 1 ..= 65536, got 0");
        let e = apply_override(&mut p, "tangent_samples", OverrideValue::Number(8.0));
        assert!(matches!(e, Err(OverrideError::WrongType { .. })));
        // A refused value changes nothing.
        assert_eq!(p, before);
    }
}
