//! Typed properties of one plugin element (Mitsuba's `integer`, `float`, `boolean`,
//! `string`, `rgb`, `point`, `vector`, `spectrum`, `transform`, nested objects and `ref`).
//!
//! A plugin reads what it knows by name; every read records the name, and
//! [`Props::finish`] turns anything left unread into an error listing the names the
//! plugin reads, as Mitsuba and pbrt do.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;

use glam::{Affine3A, Mat3, Vec3};

use crate::error::{SceneFileError, expected_names};
use crate::xml::Element;
use crate::xml::OBJECT_TAGS;

const PROPERTY_TAGS: &[&str] = &[
    "integer",
    "float",
    "boolean",
    "string",
    "rgb",
    "point",
    "vector",
    "spectrum",
    "transform",
    "ref",
];

#[derive(Debug)]
pub(crate) enum Value<'e> {
    Int(i64),
    Float(f32),
    Bool(bool),
    Str(String),
    Rgb(Vec3),
    Point(Vec3),
    Transform(Affine3A),
    Object(&'e Element),
}

impl Value<'_> {
    fn describe(&self) -> String {
        match self {
            Value::Int(_) => "an integer".into(),
            Value::Float(_) => "a float".into(),
            Value::Bool(_) => "a boolean".into(),
            Value::Str(_) => "a string".into(),
            Value::Rgb(_) => "an rgb or spectrum".into(),
            Value::Point(_) => "a point or vector".into(),
            Value::Transform(_) => "a transform".into(),
            Value::Object(e) => format!("a nested <{}>", e.tag),
        }
    }
}

pub(crate) struct Prop<'e> {
    /// Empty for an unnamed nested object.
    pub name: String,
    pub value: Value<'e>,
    /// The element that gave it (the `<ref>` for a reference).
    pub el: &'e Element,
    used: Cell<bool>,
}

/// The properties of one plugin element.
pub(crate) struct Props<'e> {
    pub owner: &'e Element,
    /// `<bsdf type="diffuse">` as shown in messages.
    pub label: String,
    props: Vec<Prop<'e>>,
    read: RefCell<Vec<String>>,
}

type R<T> = Result<T, SceneFileError>;

impl<'e> Props<'e> {
    /// Parse the children of `owner`; `ids` resolves `<ref id>`.
    pub fn new(owner: &'e Element, ids: &HashMap<String, &'e Element>) -> R<Props<'e>> {
        let ty = owner.attr("type").map(|a| a.value.as_str()).unwrap_or("");
        let label = format!("<{} type=\"{ty}\">", owner.tag);
        let mut props: Vec<Prop<'e>> = Vec::new();
        for c in &owner.children {
            let (name, value, el) = match c.tag.as_str() {
                "ref" => {
                    c.check_attrs(&["id", "name"])?;
                    let id = c.require("id")?;
                    let Some(target) = ids.get(&id.value) else {
                        let mut known: Vec<&str> = ids.keys().map(String::as_str).collect();
                        known.sort_unstable();
                        return Err(c.attr_error(
                            id,
                            format!(
                                "no object has id '{}'{}",
                                id.value,
                                expected_names(&id.value, &known)
                            ),
                        ));
                    };
                    let name = c.attr("name").map(|a| a.value.clone()).unwrap_or_default();
                    (name, Value::Object(target), c)
                }
                t if OBJECT_TAGS.contains(&t) => {
                    let name = c.attr("name").map(|a| a.value.clone()).unwrap_or_default();
                    (name, Value::Object(c), c)
                }
                "transform" => {
                    c.check_attrs(&["name"])?;
                    let name = c.require("name")?.value.clone();
                    (name, Value::Transform(parse_transform(c)?), c)
                }
                "spectrum" if c.attr("type").is_some() => {
                    c.check_attrs(&["name", "type"])?;
                    let name = c.require("name")?.value.clone();
                    (name, Value::Rgb(typed_spectrum(c, owner)?), c)
                }
                t if PROPERTY_TAGS.contains(&t) => {
                    let allowed: &[&str] = if matches!(t, "point" | "vector") {
                        &["name", "value", "x", "y", "z"]
                    } else if t == "spectrum" {
                        &["name", "value", "filename"]
                    } else {
                        &["name", "value"]
                    };
                    c.check_attrs(allowed)?;
                    if let Some(child) = c.children.first() {
                        return Err(child.error(format!("<{t}> takes no nested elements")));
                    }
                    let name = c.require("name")?.value.clone();
                    // Mitsuba converts a spectrum as a reflectance except inside an emitter.
                    (name, parse_value(c, owner.tag != "emitter")?, c)
                }
                other => {
                    let mut all: Vec<&str> = PROPERTY_TAGS.to_vec();
                    all.extend_from_slice(OBJECT_TAGS);
                    return Err(c.error(format!(
                        "unknown element <{other}> inside <{}>{}",
                        owner.tag,
                        expected_names(other, &all)
                    )));
                }
            };
            if !name.is_empty() {
                if let Some(first) = props.iter().find(|p| p.name == name) {
                    return Err(el.error(format!(
                        "property '{name}' is given twice in {label} (first at line {})",
                        first.el.pos.line
                    )));
                }
            }
            props.push(Prop {
                name,
                value,
                el,
                used: Cell::new(false),
            });
        }
        Ok(Props {
            owner,
            label,
            props,
            read: RefCell::new(Vec::new()),
        })
    }

    fn note(&self, name: &str) {
        let mut r = self.read.borrow_mut();
        if !r.iter().any(|n| n == name) {
            r.push(name.to_owned());
        }
    }

    fn get(&self, name: &str) -> Option<&Prop<'e>> {
        self.note(name);
        let p = self.props.iter().find(|p| p.name == name)?;
        p.used.set(true);
        Some(p)
    }

    /// An error at the property `name` (or at the element when it is not given).
    pub fn error(&self, name: &str, message: impl Into<String>) -> SceneFileError {
        let m = message.into();
        match self.props.iter().find(|p| p.name == name) {
            Some(p) => p.el.error(format!("'{name}' of {}: {m}", self.label)),
            None => self.owner.error(format!("{}: {m}", self.label)),
        }
    }

    fn wrong(&self, p: &Prop<'_>, expected: &str) -> SceneFileError {
        p.el.error(format!(
            "'{}' of {} must be {expected}, found {}",
            p.name,
            self.label,
            p.value.describe()
        ))
    }

    pub fn has(&self, name: &str) -> bool {
        self.props.iter().any(|p| p.name == name)
    }

    pub fn float_opt(&self, name: &str) -> R<Option<f32>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Float(x) => Ok(Some(x)),
                Value::Int(i) => Ok(Some(i as f32)),
                _ => Err(self.wrong(p, "a float")),
            },
        }
    }

    pub fn float(&self, name: &str, default: f32) -> R<f32> {
        Ok(self.float_opt(name)?.unwrap_or(default))
    }

    /// A float that must lie in `lo..=hi` (`hi` infinite for no upper bound).
    pub fn float_in(&self, name: &str, default: f32, lo: f32, hi: f32, open_lo: bool) -> R<f32> {
        let x = self.float(name, default)?;
        let ok = if open_lo { x > lo } else { x >= lo } && x <= hi;
        if !ok {
            let range = match (open_lo, hi.is_finite()) {
                (true, false) => format!("> {lo}"),
                (false, false) => format!(">= {lo}"),
                (true, true) => format!("in ({lo}, {hi}]"),
                (false, true) => format!("in [{lo}, {hi}]"),
            };
            return Err(self.error(name, format!("expected a value {range}, got {x}")));
        }
        Ok(x)
    }

    pub fn int_opt(&self, name: &str) -> R<Option<i64>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Int(i) => Ok(Some(i)),
                _ => Err(self.wrong(p, "an integer")),
            },
        }
    }

    pub fn bool(&self, name: &str, default: bool) -> R<bool> {
        match self.get(name) {
            None => Ok(default),
            Some(p) => match p.value {
                Value::Bool(b) => Ok(b),
                _ => Err(self.wrong(p, "a boolean")),
            },
        }
    }

    pub fn string_opt(&self, name: &str) -> R<Option<String>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match &p.value {
                Value::Str(s) => Ok(Some(s.clone())),
                _ => Err(self.wrong(p, "a string")),
            },
        }
    }

    /// A string from a fixed set of choices.
    pub fn choice(&self, name: &str, default: &'static str, choices: &[&str]) -> R<String> {
        let s = self.string_opt(name)?.unwrap_or_else(|| default.to_owned());
        if !choices.contains(&s.as_str()) {
            return Err(self.error(
                name,
                format!("unknown value '{s}'{}", expected_names(&s, choices)),
            ));
        }
        Ok(s)
    }

    /// An rgb, a constant spectrum, or a float (grey).
    pub fn rgb_opt(&self, name: &str) -> R<Option<Vec3>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Rgb(c) => Ok(Some(c)),
                Value::Float(x) => Ok(Some(Vec3::splat(x))),
                Value::Int(i) => Ok(Some(Vec3::splat(i as f32))),
                _ => Err(self.wrong(p, "an rgb or spectrum")),
            },
        }
    }

    pub fn point_opt(&self, name: &str) -> R<Option<Vec3>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Point(v) => Ok(Some(v)),
                _ => Err(self.wrong(p, "a point or vector")),
            },
        }
    }

    pub fn transform(&self, name: &str) -> R<Option<Affine3A>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Transform(t) => Ok(Some(t)),
                _ => Err(self.wrong(p, "a transform")),
            },
        }
    }

    /// A colour or a texture: `Err` for any other type.
    pub fn color_or_texture(&self, name: &str) -> R<Option<ColorSource<'e>>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Rgb(c) => Ok(Some(ColorSource::Constant(c))),
                Value::Float(x) => Ok(Some(ColorSource::Constant(Vec3::splat(x)))),
                Value::Int(i) => Ok(Some(ColorSource::Constant(Vec3::splat(i as f32)))),
                Value::Object(e) if e.tag == "texture" => Ok(Some(ColorSource::Texture(e))),
                _ => Err(self.wrong(p, "an rgb, a float or a <texture>")),
            },
        }
    }

    /// Every nested (or referenced) object with tag `tag` not read yet.
    pub fn objects(&self, tag: &str) -> Vec<&'e Element> {
        self.note(tag);
        let mut out = Vec::new();
        for p in &self.props {
            if let Value::Object(e) = p.value {
                if e.tag == tag && !p.used.get() {
                    p.used.set(true);
                    out.push(e);
                }
            }
        }
        out
    }

    /// At most one nested object of `tag`.
    pub fn object(&self, tag: &str) -> R<Option<&'e Element>> {
        let v = self.objects(tag);
        if v.len() > 1 {
            return Err(v[1].error(format!(
                "{} takes one <{tag}>, found {}",
                self.label,
                v.len()
            )));
        }
        Ok(v.first().copied())
    }

    /// Every property left unread is an error.
    pub fn finish(&self) -> R<()> {
        let read = self.read.borrow();
        for p in &self.props {
            if p.used.get() {
                continue;
            }
            let what = if p.name.is_empty() {
                match &p.value {
                    Value::Object(e) => format!("nested <{}>", e.tag),
                    _ => "property".into(),
                }
            } else {
                format!("property '{}'", p.name)
            };
            let names: Vec<&str> = read.iter().map(String::as_str).collect();
            return Err(p.el.error(format!(
                "unused {what} in {}: {} reads{}",
                self.label,
                self.label,
                expected_names(&p.name, &names).trim_start_matches(';')
            )));
        }
        Ok(())
    }
}

/// A colour given as a constant or a texture element.
pub(crate) enum ColorSource<'e> {
    Constant(Vec3),
    Texture(&'e Element),
}

fn parse_f32(el: &Element, attr: &crate::xml::Attr, s: &str) -> R<f32> {
    match s.trim().parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(el.attr_error(attr, format!("'{s}' is not a finite number"))),
        Err(_) => Err(el.attr_error(attr, format!("'{s}' is not a number"))),
    }
}

/// Numbers separated by commas and/or whitespace.
fn parse_list(el: &Element, attr: &crate::xml::Attr) -> R<Vec<f32>> {
    attr.value
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| parse_f32(el, attr, s))
        .collect()
}

fn parse_vec3(el: &Element, attr: &crate::xml::Attr, allow_scalar: bool) -> R<Vec3> {
    let v = parse_list(el, attr)?;
    match v.len() {
        3 => Ok(Vec3::new(v[0], v[1], v[2])),
        1 if allow_scalar => Ok(Vec3::splat(v[0])),
        n => Err(el.attr_error(
            attr,
            format!(
                "expected 3 numbers{}, found {n} in '{}'",
                if allow_scalar { " (or 1)" } else { "" },
                attr.value
            ),
        )),
    }
}

/// A vector from `value="x, y, z"` or the attributes `x`, `y`, `z` (missing ones `default`).
fn xyz(el: &Element, default: f32) -> R<Vec3> {
    if let Some(v) = el.attr("value") {
        if el.attr("x").or(el.attr("y")).or(el.attr("z")).is_some() {
            return Err(el.attr_error(v, "give either value or x/y/z, not both"));
        }
        return parse_vec3(el, v, false);
    }
    let mut out = Vec3::splat(default);
    for (i, n) in ["x", "y", "z"].iter().enumerate() {
        if let Some(a) = el.attr(n) {
            out[i] = parse_f32(el, a, &a.value)?;
        }
    }
    Ok(out)
}

/// A `wavelength:value, ...` spectrum as linear sRGB, converted as Mitsuba's RGB variants
/// do ([`crate::spectra`]); `bounded` takes it as a reflectance (D65-weighted, clamped to
/// [0, 1]), else as an emission.
fn spectrum_list(c: &Element, a: &crate::xml::Attr, bounded: bool) -> R<Vec3> {
    let mut wavelengths = Vec::new();
    let mut values = Vec::new();
    for pair in a.value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let Some((w, v)) = pair.split_once(':') else {
            return Err(c.attr_error(
                a,
                format!("'{pair}' is not wavelength:value (e.g. 500:0.3)"),
            ));
        };
        let (w, v) = (parse_f32(c, a, w)? as f64, parse_f32(c, a, v)? as f64);
        if wavelengths.last().is_some_and(|&last| w <= last) {
            return Err(c.attr_error(
                a,
                format!(
                    "the wavelengths must increase; {w} follows {}",
                    wavelengths[wavelengths.len() - 1]
                ),
            ));
        }
        wavelengths.push(w);
        values.push(v);
    }
    if wavelengths.len() < 2 {
        return Err(c.attr_error(
            a,
            "a spectrum list needs at least two wavelength:value pairs",
        ));
    }
    Ok(crate::spectra::spectrum_list_to_srgb(&wavelengths, &values, bounded).rgb)
}

/// Largest `.spd` spectrum file read (a measured spectrum is a few kilobytes).
const MAX_SPD_BYTES: u64 = 1 << 20;

/// `<spectrum filename="x.spd">`: a file of `wavelength value` lines (nm, increasing; `#`
/// starts a comment line), found on the search path and converted as a list is.
fn spectrum_file(c: &Element, f: &crate::xml::Attr, bounded: bool) -> R<Vec3> {
    let path = c.resolve(&f.value);
    let shown = path.display().to_string();
    let bytes = weft_render::input::read_file(&path, MAX_SPD_BYTES)
        .map_err(|err| c.attr_error(f, format!("the spectrum file {shown} {err}")))?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|_| c.attr_error(f, format!("the spectrum file {shown} is not text")))?;
    let at = |line: usize, what: String| c.attr_error(f, format!("{shown}:{line}: {what}"));
    let (mut wavelengths, mut values) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let numbers: Vec<&str> = line.split_whitespace().collect();
        let [w, v] = numbers[..] else {
            return Err(at(
                i + 1,
                format!("expected 'wavelength value', found '{line}'"),
            ));
        };
        let number = |t: &str| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(at(i + 1, format!("'{t}' is not a finite number"))),
        };
        let (w, v) = (number(w)?, number(v)?);
        if wavelengths.last().is_some_and(|&last| w <= last) {
            return Err(at(
                i + 1,
                format!(
                    "the wavelengths must increase; {w} follows {}",
                    wavelengths[wavelengths.len() - 1]
                ),
            ));
        }
        wavelengths.push(w);
        values.push(v);
    }
    if wavelengths.len() < 2 {
        return Err(c.attr_error(
            f,
            format!("the spectrum file {shown} needs at least two wavelength value lines"),
        ));
    }
    Ok(crate::spectra::spectrum_list_to_srgb(&wavelengths, &values, bounded).rgb)
}

/// `<spectrum type="blackbody">` (an emission only, with one `<float name="temperature">`
/// in kelvin) or `<spectrum type="d65">` as linear sRGB, as Mitsuba's RGB variants give them.
fn typed_spectrum(c: &Element, owner: &Element) -> R<Vec3> {
    let ty = c.require("type")?;
    match ty.value.as_str() {
        "blackbody" => {}
        "d65" => return d65_spectrum(c),
        "regular" | "irregular" => {
            return Err(c.attr_error(
                ty,
                format!(
                    "a '{}' spectrum cannot be rendered in RGB (Mitsuba 3's RGB variants cannot \
                     evaluate it either); give it as value=\"wavelength:value, ...\"",
                    ty.value
                ),
            ));
        }
        other => {
            return Err(c.attr_error(
                ty,
                format!(
                    "unknown spectrum type '{other}'; expected blackbody or d65 (or a value \
                     attribute)"
                ),
            ));
        }
    }
    if owner.tag != "emitter" {
        return Err(c.error("a blackbody spectrum is an emission; it belongs inside an <emitter>"));
    }
    let mut kelvin = None;
    for p in &c.children {
        let is_temperature =
            p.tag == "float" && p.attr("name").is_some_and(|n| n.value == "temperature");
        if !is_temperature {
            return Err(p.error(format!(
                "a blackbody spectrum takes only <float name=\"temperature\">, not <{}>",
                p.tag
            )));
        }
        p.check_attrs(&["name", "value"])?;
        let a = p.require("value")?;
        let t = parse_f32(p, a, &a.value)?;
        if !(t.is_finite() && t > 0.0) {
            return Err(p.attr_error(a, format!("the temperature must be > 0 kelvin, not {t}")));
        }
        kelvin = Some(t);
    }
    let Some(kelvin) = kelvin else {
        return Err(c.error("a blackbody spectrum needs <float name=\"temperature\" value=...>"));
    };
    Ok(crate::spectra::blackbody_to_srgb(kelvin as f64).rgb)
}

/// `<spectrum type="d65">`: in Mitsuba's RGB variants, its `color` (white by default) times
/// its `scale` (1 by default); the illuminant's own shape belongs to spectral rendering.
fn d65_spectrum(c: &Element) -> R<Vec3> {
    let (mut color, mut scale) = (Vec3::ONE, 1.0f32);
    for p in &c.children {
        let name = p.attr("name").map(|n| n.value.as_str());
        match (p.tag.as_str(), name) {
            ("rgb", Some("color")) => {
                p.check_attrs(&["name", "value"])?;
                color = parse_vec3(p, p.require("value")?, true)?;
            }
            ("float", Some("scale")) => {
                p.check_attrs(&["name", "value"])?;
                let a = p.require("value")?;
                scale = parse_f32(p, a, &a.value)?;
            }
            _ => {
                return Err(p.error(format!(
                    "a d65 spectrum takes <rgb name=\"color\"> and <float name=\"scale\">, not <{}>",
                    p.tag
                )));
            }
        }
    }
    let rgb = color * scale;
    if !rgb.is_finite() || rgb.min_element() < 0.0 {
        return Err(c.error(format!(
            "a d65 spectrum needs a finite colour and scale >= 0, got {rgb}"
        )));
    }
    Ok(rgb)
}

fn parse_value<'e>(c: &'e Element, bounded: bool) -> R<Value<'e>> {
    let value = || c.require("value");
    Ok(match c.tag.as_str() {
        "integer" => {
            let a = value()?;
            Value::Int(
                a.value
                    .trim()
                    .parse::<i64>()
                    .map_err(|_| c.attr_error(a, format!("'{}' is not an integer", a.value)))?,
            )
        }
        "float" => {
            let a = value()?;
            Value::Float(parse_f32(c, a, &a.value)?)
        }
        "boolean" => {
            let a = value()?;
            Value::Bool(match a.value.trim().to_ascii_lowercase().as_str() {
                "true" => true,
                "false" => false,
                _ => {
                    return Err(c.attr_error(
                        a,
                        format!("'{}' is not a boolean; expected true or false", a.value),
                    ));
                }
            })
        }
        "string" => Value::Str(value()?.value.clone()),
        "rgb" => Value::Rgb(parse_vec3(c, value()?, true)?),
        "spectrum" => {
            if let Some(f) = c.attr("filename") {
                if let Some(v) = c.attr("value") {
                    return Err(c.attr_error(v, "give either value or filename, not both"));
                }
                return Ok(Value::Rgb(spectrum_file(c, f, bounded)?));
            }
            let a = value()?;
            if a.value.contains(':') {
                return Ok(Value::Rgb(spectrum_list(c, a, bounded)?));
            }
            let v = parse_list(c, a)?;
            if v.len() != 1 {
                return Err(c.attr_error(
                    a,
                    format!("expected one number, found {} in '{}'", v.len(), a.value),
                ));
            }
            if bounded {
                Value::Rgb(Vec3::splat(v[0]))
            } else {
                // Mitsuba 3's RGB variants give a uniform emission spectrum the colour
                // of the equal-energy white, not sRGB's white.
                Value::Rgb(crate::spectra::uniform_emission(v[0]))
            }
        }
        "point" | "vector" => Value::Point(xyz(c, 0.0)?),
        _ => unreachable!("only property tags reach here"),
    })
}

/// A transform: its operations applied in order (each one left-multiplies).
pub(crate) fn parse_transform(t: &Element) -> R<Affine3A> {
    let mut m: Option<Affine3A> = None;
    for op in &t.children {
        let x = match op.tag.as_str() {
            "translate" => {
                op.check_attrs(&["value", "x", "y", "z"])?;
                Affine3A::from_translation(xyz(op, 0.0)?)
            }
            "scale" => {
                op.check_attrs(&["value", "x", "y", "z"])?;
                let s = match op.attr("value") {
                    Some(v) if op.attr("x").or(op.attr("y")).or(op.attr("z")).is_none() => {
                        parse_vec3(op, v, true)?
                    }
                    _ => xyz(op, 1.0)?,
                };
                Affine3A::from_scale(s)
            }
            "rotate" => {
                op.check_attrs(&["value", "x", "y", "z", "angle"])?;
                let axis = xyz(op, 0.0)?;
                let angle_attr = op.require("angle")?;
                let angle = degrees_to_radians(parse_f32(op, angle_attr, &angle_attr.value)?);
                if axis == Vec3::X {
                    Affine3A::from_rotation_x(angle)
                } else if axis == Vec3::Y {
                    Affine3A::from_rotation_y(angle)
                } else if axis == Vec3::Z {
                    Affine3A::from_rotation_z(angle)
                } else {
                    let n = axis.normalize_or_zero();
                    if n == Vec3::ZERO {
                        return Err(op.error("the rotation axis is zero; give x, y and/or z"));
                    }
                    Affine3A::from_axis_angle(n, angle)
                }
            }
            "matrix" => {
                op.check_attrs(&["value"])?;
                let a = op.require("value")?;
                let v = parse_list(op, a)?;
                match v.len() {
                    16 => {
                        if v[12] != 0.0 || v[13] != 0.0 || v[14] != 0.0 || v[15] != 1.0 {
                            return Err(op.attr_error(a, "the last row of the matrix must be 0 0 0 1 (projective transforms are not supported)"));
                        }
                        Affine3A::from_mat3_translation(
                            Mat3::from_cols(
                                Vec3::new(v[0], v[4], v[8]),
                                Vec3::new(v[1], v[5], v[9]),
                                Vec3::new(v[2], v[6], v[10]),
                            ),
                            Vec3::new(v[3], v[7], v[11]),
                        )
                    }
                    9 => Affine3A::from_mat3(Mat3::from_cols(
                        Vec3::new(v[0], v[3], v[6]),
                        Vec3::new(v[1], v[4], v[7]),
                        Vec3::new(v[2], v[5], v[8]),
                    )),
                    n => {
                        return Err(op.attr_error(
                            a,
                            format!("expected 16 (4x4, row by row) or 9 (3x3) numbers, found {n}"),
                        ));
                    }
                }
            }
            "lookat" => {
                op.check_attrs(&["origin", "target", "up"])?;
                let origin = parse_vec3(op, op.require("origin")?, false)?;
                let ta = op.require("target")?;
                let target = parse_vec3(op, ta, false)?;
                let dir = (target - origin).normalize_or_zero();
                if dir == Vec3::ZERO {
                    return Err(op.attr_error(ta, "the target equals the origin"));
                }
                let left = match op.attr("up") {
                    Some(ua) => {
                        let up = parse_vec3(op, ua, false)?;
                        let l = up.cross(dir).normalize_or_zero();
                        if l == Vec3::ZERO || !l.is_finite() {
                            return Err(op.attr_error(
                                ua,
                                "'up' is zero or parallel to the viewing direction",
                            ));
                        }
                        l
                    }
                    None => dir.any_orthonormal_vector(),
                };
                let new_up = dir.cross(left);
                Affine3A::from_mat3_translation(Mat3::from_cols(left, new_up, dir), origin)
            }
            other => {
                return Err(op.error(format!(
                    "unknown transform operation <{other}>{}",
                    expected_names(other, &["translate", "rotate", "scale", "matrix", "lookat"])
                )));
            }
        };
        m = Some(match m {
            None => x,
            Some(m) => x * m,
        });
    }
    let m = m.unwrap_or(Affine3A::IDENTITY);
    if !m.is_finite() || m.matrix3.determinant() == 0.0 {
        return Err(t.error("the transform is singular (a zero scale?) or not finite"));
    }
    Ok(m)
}

/// Degrees to radians in double precision, rounded once.
pub(crate) fn degrees_to_radians(deg: f32) -> f32 {
    (deg as f64).to_radians() as f32
}
