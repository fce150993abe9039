//! PLY reader: ASCII, binary little endian and binary big endian, as Blender and Mitsuba
//! write them. Reads `vertex` (`x y z`, optional `nx ny nz`, uvs as `u v`, `s t`,
//! `texture_u texture_v` or `texture_s texture_t`) and `face` (`vertex_indices` or
//! `vertex_index`, polygons fan-triangulated); the other vertex and face properties
//! become attributes ([`crate::ply_attributes`]), other elements are skipped. This file
//! reads the header and lays the values out; [`crate::ply_body`] reads them one by one.
//! Header and ASCII problems name the line and column; binary ones the byte offset and
//! the element.

use glam::{Vec2, Vec3};
use weft_render::Mesh;

use crate::error::{Position, SceneFileError};
use crate::ply_attributes::{self, Group, MeshAttributes};
use crate::ply_body::{Body, Ctx, Format, Scalar};

#[derive(Debug)]
struct Property {
    name: String,
    /// `Some(count type)` for a list.
    list: Option<Scalar>,
    ty: Scalar,
}

#[derive(Debug)]
struct ElementDef {
    name: String,
    count: usize,
    props: Vec<Property>,
    line: usize,
}

const SCALAR_NAMES: &str =
    "char, uchar, short, ushort, int, uint, float, double (or int8 .. float64)";

/// Parse PLY bytes; `file` names the file in errors.
pub fn read_ply(bytes: &[u8], file: &str) -> Result<Mesh, SceneFileError> {
    read_ply_with_attributes(bytes, file).map(|(mesh, _)| mesh)
}

/// Parse PLY bytes, with the vertex and face attributes Mitsuba makes of the other
/// properties ([`crate::ply_attributes`]); `file` names the file in errors.
pub fn read_ply_with_attributes(
    bytes: &[u8],
    file: &str,
) -> Result<(Mesh, MeshAttributes), SceneFileError> {
    let at = |line: usize, column: usize, msg: String| {
        SceneFileError::at(file, Position { line, column }, msg)
    };
    // The header is ASCII lines up to and including "end_header".
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut format = None;
    let mut elements: Vec<ElementDef> = Vec::new();
    let mut ended = false;
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i);
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        line_no += 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| at(line_no, 1, "the PLY header is not ASCII text".into()))?;
        let line = line.strip_suffix('\r').unwrap_or(line);
        let words: Vec<&str> = line.split_whitespace().collect();
        let col_of = |k: usize| -> usize {
            // Column of the k-th word.
            let mut count = 0;
            let mut prev_ws = true;
            for (i, c) in line.char_indices() {
                let ws = c.is_whitespace();
                if !ws && prev_ws {
                    if count == k {
                        return line[..i].chars().count() + 1;
                    }
                    count += 1;
                }
                prev_ws = ws;
            }
            line.chars().count() + 1
        };
        if line_no == 1 {
            if line != "ply" {
                // A byte order mark is invisible in an editor: say it is there.
                let bom = if line.starts_with('\u{feff}') {
                    " (this one starts with a UTF-8 byte order mark, which PLY does not allow)"
                } else {
                    ""
                };
                return Err(at(
                    1,
                    1,
                    format!("not a PLY file: the first line must be 'ply'{bom}"),
                ));
            }
            continue;
        }
        match words.first().copied() {
            None => continue,
            Some("comment") | Some("obj_info") => continue,
            Some("format") => {
                format = Some(match words.get(1).copied() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::Little,
                    Some("binary_big_endian") => Format::Big,
                    other => {
                        return Err(at(
                            line_no,
                            col_of(1),
                            format!(
                                "unknown PLY format '{}'; expected ascii, binary_little_endian or binary_big_endian",
                                other.unwrap_or("")
                            ),
                        ));
                    }
                });
                if words.get(2).copied() != Some("1.0") {
                    return Err(at(
                        line_no,
                        col_of(2),
                        "expected PLY format version 1.0".into(),
                    ));
                }
            }
            Some("element") => {
                let (Some(name), Some(count)) = (words.get(1), words.get(2)) else {
                    return Err(at(
                        line_no,
                        col_of(words.len()),
                        "expected 'element NAME COUNT'".into(),
                    ));
                };
                let count: usize = count.parse().map_err(|_| {
                    at(
                        line_no,
                        col_of(2),
                        format!("element count '{count}' is not a non-negative integer"),
                    )
                })?;
                elements.push(ElementDef {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                    line: line_no,
                });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(at(line_no, 1, "'property' before any 'element'".into()));
                };
                let ty_at = |k: usize| -> Result<Scalar, SceneFileError> {
                    let w = words.get(k).copied().unwrap_or("");
                    Scalar::parse(w).ok_or_else(|| {
                        at(
                            line_no,
                            col_of(k),
                            format!("unknown property type '{w}'; expected {SCALAR_NAMES}"),
                        )
                    })
                };
                let prop = if words.get(1).copied() == Some("list") {
                    let count = ty_at(2)?;
                    if matches!(count, Scalar::F32 | Scalar::F64) {
                        return Err(at(
                            line_no,
                            col_of(2),
                            "a list's count type must be an integer type".into(),
                        ));
                    }
                    Property {
                        list: Some(count),
                        ty: ty_at(3)?,
                        name: words.get(4).unwrap_or(&"").to_string(),
                    }
                } else {
                    Property {
                        list: None,
                        ty: ty_at(1)?,
                        name: words.get(2).unwrap_or(&"").to_string(),
                    }
                };
                if prop.name.is_empty() {
                    return Err(at(
                        line_no,
                        col_of(words.len()),
                        "the property has no name".into(),
                    ));
                }
                el.props.push(prop);
            }
            Some("end_header") => {
                ended = true;
                break;
            }
            Some(w) => {
                return Err(at(
                    line_no,
                    1,
                    format!(
                        "unknown PLY header line '{w}'; expected format, element, property, comment, obj_info or end_header"
                    ),
                ));
            }
        }
    }
    if !ended {
        return Err(at(
            line_no.max(1),
            1,
            "the PLY header ends without 'end_header' (truncated file?)".into(),
        ));
    }
    let Some(format) = format else {
        return Err(at(line_no, 1, "the PLY header has no 'format' line".into()));
    };
    let Some(vi) = elements.iter().position(|e| e.name == "vertex") else {
        return Err(SceneFileError::file(
            file,
            "the PLY file has no 'vertex' element",
        ));
    };
    let vertex_count = elements[vi].count;
    let fi = elements.iter().position(|e| e.name == "face");
    // Where each attribute lives in the vertex element.
    let vprops = &elements[vi].props;
    let find = |names: &[&str]| {
        vprops
            .iter()
            .position(|p| names.contains(&p.name.as_str()) && p.list.is_none())
    };
    let (Some(px), Some(py), Some(pz)) = (find(&["x"]), find(&["y"]), find(&["z"])) else {
        return Err(at(
            elements[vi].line,
            1,
            "the vertex element needs properties x, y and z".into(),
        ));
    };
    let normal_idx = match (find(&["nx"]), find(&["ny"]), find(&["nz"])) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let uv_idx = match (
        find(&["u", "s", "texture_u", "texture_s"]),
        find(&["v", "t", "texture_v", "texture_t"]),
    ) {
        (Some(a), Some(b)) => Some([a, b]),
        _ => None,
    };
    let face_list = match fi {
        Some(fi) => {
            let k = elements[fi].props.iter().position(|p| {
                p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
            });
            match k {
                Some(k) => Some((fi, k)),
                None => {
                    return Err(at(
                        elements[fi].line,
                        1,
                        "the face element needs a list property 'vertex_indices'".into(),
                    ));
                }
            }
        }
        None => None,
    };

    // The other properties of the vertex and face elements, grouped into attributes.
    let mut reserved: Vec<usize> = vec![px, py, pz];
    reserved.extend(normal_idx.into_iter().flatten());
    reserved.extend(uv_idx.into_iter().flatten());
    let names = |props: &[Property], reserved: &[usize]| -> Vec<Option<String>> {
        props
            .iter()
            .enumerate()
            .map(|(k, p)| (p.list.is_none() && !reserved.contains(&k)).then(|| p.name.clone()))
            .collect()
    };
    let group = |element: &str, names: &[Option<String>]| {
        let names: Vec<Option<&str>> = names.iter().map(|n| n.as_deref()).collect();
        ply_attributes::groups(element, &names)
    };
    let vgroups = group("vertex", &names(vprops, &reserved));
    let fgroups = match fi {
        Some(fi) => group("face", &names(&elements[fi].props, &[])),
        None => Vec::new(),
    };
    let mut vvalues: Vec<Vec<Vec3>> = vec![Vec::new(); vgroups.len()];
    let mut fvalues: Vec<Vec<Vec3>> = vec![Vec::new(); fgroups.len()];

    let mut mesh = Mesh::default();
    let body = &bytes[pos..];
    let mut reader = Body {
        bytes: body,
        pos: 0,
        format,
        base: pos,
        line: line_no + 1,
        col: 1,
        file,
    };
    let cap = |count: usize| count.min(body.len() / 4 + 1);
    mesh.positions.reserve(cap(vertex_count));
    // A triangle per face at least, reserved once: a grown index buffer is held twice.
    let faces = fi.map_or(0, |fi| elements[fi].count);
    mesh.indices.reserve(cap(faces));
    let mut values: Vec<f64> = Vec::new();
    let mut list: Vec<f64> = Vec::new();
    // An element without properties holds no bytes: walking its instances would spin
    // through a declared count of up to 2^64 reading nothing.
    for (ei, el) in elements
        .iter()
        .enumerate()
        .filter(|(_, el)| !el.props.is_empty())
    {
        for instance in 0..el.count {
            values.clear();
            let mut face_corners: Vec<f64> = Vec::new();
            for (k, p) in el.props.iter().enumerate() {
                let ctx = Ctx {
                    element: &el.name,
                    instance,
                    count: el.count,
                    property: &p.name,
                };
                match p.list {
                    None => values.push(reader.scalar(p.ty, &ctx)?),
                    Some(ct) => {
                        let n = reader.scalar(ct, &ctx)?;
                        if !(0.0..=1.0e6).contains(&n) {
                            return Err(
                                reader.error(&ctx, format!("list length {n} is out of range"))
                            );
                        }
                        list.clear();
                        for _ in 0..n as usize {
                            list.push(reader.scalar(p.ty, &ctx)?);
                        }
                        if face_list == Some((ei, k)) {
                            face_corners = list.clone();
                        }
                        values.push(0.0);
                    }
                }
            }
            if ei == vi {
                let ctx = Ctx {
                    element: "vertex",
                    instance,
                    count: el.count,
                    property: "",
                };
                let v3 = |i: [usize; 3]| {
                    Vec3::new(
                        values[i[0]] as f32,
                        values[i[1]] as f32,
                        values[i[2]] as f32,
                    )
                };
                let p = v3([px, py, pz]);
                if !p.is_finite() {
                    return Err(reader.error(
                        &ctx,
                        format!("vertex {instance} has a non-finite position {p}"),
                    ));
                }
                mesh.positions.push(p);
                if let Some(n) = normal_idx {
                    let n = v3(n);
                    if !n.is_finite() {
                        return Err(reader.error(
                            &ctx,
                            format!("vertex {instance} has a non-finite normal {n}"),
                        ));
                    }
                    mesh.normals.push(n);
                }
                if let Some([a, b]) = uv_idx {
                    let uv = Vec2::new(values[a] as f32, values[b] as f32);
                    if !uv.is_finite() {
                        return Err(reader
                            .error(&ctx, format!("vertex {instance} has non-finite uvs {uv}")));
                    }
                    mesh.uvs.push(uv);
                }
                for (g, out) in vgroups.iter().zip(&mut vvalues) {
                    out.push(attribute(g, &values, &el.props));
                }
            } else if face_list.is_some_and(|(f, _)| f == ei) {
                let ctx = Ctx {
                    element: "face",
                    instance,
                    count: el.count,
                    property: "vertex_indices",
                };
                if face_corners.len() < 3 {
                    return Err(reader.error(
                        &ctx,
                        format!(
                            "face {instance} has {} corners; expected at least 3",
                            face_corners.len()
                        ),
                    ));
                }
                let mut idx = Vec::with_capacity(face_corners.len());
                for &c in &face_corners {
                    if c < 0.0 || c >= vertex_count as f64 || c.fract() != 0.0 {
                        return Err(reader.error(&ctx, format!(
                            "face {instance} refers to vertex {c}, but the file has {vertex_count} vertices (indices start at 0)"
                        )));
                    }
                    idx.push(c as u32);
                }
                for k in 1..idx.len() - 1 {
                    mesh.indices.push([idx[0], idx[k], idx[k + 1]]);
                }
                for (g, out) in fgroups.iter().zip(&mut fvalues) {
                    let v = attribute(g, &values, &el.props);
                    out.extend(std::iter::repeat_n(v, idx.len() - 2));
                }
            }
        }
    }
    if mesh.indices.is_empty() {
        return Err(SceneFileError::file(file, "the PLY file has no faces"));
    }
    let named = |groups: Vec<Group>, values: Vec<Vec<Vec3>>| {
        groups.into_iter().map(|g| g.name).zip(values).collect()
    };
    let attributes = MeshAttributes {
        vertex: named(vgroups, vvalues),
        face: named(fgroups, fvalues),
    };
    Ok((mesh, attributes))
}

/// The value of attribute `g` in one element instance's `values`: integer fields
/// normalised to [0, 1] and decoded from sRGB (Mitsuba's PLY reader), one field spread
/// over the three channels.
fn attribute(g: &Group, values: &[f64], props: &[Property]) -> Vec3 {
    let field = |k: usize| {
        let v = values[k];
        let max = match props[k].ty {
            Scalar::I8 => i8::MAX as f64,
            Scalar::U8 => u8::MAX as f64,
            Scalar::I16 => i16::MAX as f64,
            Scalar::U16 => u16::MAX as f64,
            Scalar::I32 => i32::MAX as f64,
            Scalar::U32 => u32::MAX as f64,
            Scalar::F32 | Scalar::F64 => return v as f32,
        };
        crate::image_io::srgb_to_linear((v / max) as f32)
    };
    match g.props[..] {
        [a, b, c] => Vec3::new(field(a), field(b), field(c)),
        [a] => Vec3::splat(field(a)),
        _ => unreachable!("attributes have 1 or 3 fields"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(format: &str, nv: usize, nf: usize) -> String {
        format!(
            "ply\nformat {format} 1.0\ncomment made by hand\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n"
        )
    }

    #[test]
    fn ascii_quad() {
        let s = header("ascii", 4, 1) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let m = read_ply(s.as_bytes(), "a.ply").unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.positions[2], Vec3::new(1.0, 1.0, 0.0));
    }

    #[test]
    fn both_endiannesses_agree() {
        let pts = [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]];
        for (fmt, big) in [("binary_little_endian", false), ("binary_big_endian", true)] {
            let mut b = header(fmt, 3, 1).into_bytes();
            for p in pts {
                for c in p {
                    b.extend(if big {
                        c.to_be_bytes()
                    } else {
                        c.to_le_bytes()
                    });
                }
            }
            b.push(3);
            for i in [0i32, 1, 2] {
                b.extend(if big {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
            let m = read_ply(&b, "b.ply").unwrap();
            assert_eq!(m.positions[2], Vec3::new(0.0, 1.0, 0.5), "{fmt}");
            assert_eq!(m.indices, vec![[0, 1, 2]]);
            // Truncation names the byte and the element.
            let e = read_ply(&b[..b.len() - 2], "b.ply").unwrap_err();
            assert!(e.to_string().contains("face 0 of 1"), "{e}");
        }
    }

    #[test]
    fn an_element_without_properties_is_skipped_whatever_its_count() {
        // The fuzzer's hang: 2^64 - 1 instances of nothing were walked one by one.
        let s = header("ascii", 3, 1).replace(
            "element face",
            "element junk 18446744073709551615\nelement face",
        ) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        let m = read_ply(s.as_bytes(), "j.ply").unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2]]);
    }
}
