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
use crate::numbers::{parse_f32, parse_list, parse_vec3};
use crate::spectrum_values::{spectrum_file, spectrum_list, typed_spectrum};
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
                        let hint = if known.is_empty() {
                            String::from("; the scene gives no object an id")
                        } else {
                            expected_names(&id.value, &known)
                        };
                        return Err(
                            c.attr_error(id, format!("no object has id '{}'{hint}", id.value))
                        );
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
