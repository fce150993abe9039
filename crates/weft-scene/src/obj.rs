//! Wavefront OBJ reader: `v`, `vt`, `vn` and `f` (polygons fan-triangulated; `i`, `i/j`,
//! `i//k`, `i/j/k` and negative, relative indices), every object and group merged into
//! one mesh. Materials, lines, points, smoothing groups and free-form geometry are
//! ignored. Every problem names the line and column of the offending token.

use std::collections::HashMap;

use glam::{Vec2, Vec3};
use weft_render::Mesh;

use crate::error::{Position, SceneFileError};

/// What an OBJ file gave besides the mesh.
#[derive(Debug, Default)]
pub struct ObjInfo {
    /// Warnings (partially given normals or uvs, which are then dropped).
    pub warnings: Vec<String>,
}

/// Parse OBJ bytes; `file` names the file in errors.
pub fn read_obj(bytes: &[u8], file: &str) -> Result<(Mesh, ObjInfo), SceneFileError> {
    // A UTF-8 byte order mark (written by some Windows editors) is not part of the first line.
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let text = String::from_utf8_lossy(bytes);
    let mut positions: Vec<Vec3> = Vec::new();
    let mut uvs: Vec<Vec2> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    // Distinct (v, vt, vn) corners become mesh vertices.
    let mut corners: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut corner_list: Vec<(u32, u32, u32)> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    let (mut with_uv, mut without_uv, mut with_n, mut without_n) = (0usize, 0usize, 0usize, 0usize);

    for (li, raw_line) in text.split('\n').enumerate() {
        let line_no = li + 1;
        let line = raw_line.strip_suffix('\r').unwrap_or(raw_line);
        let line = line.split('#').next().unwrap_or("");
        let mut tokens = Tokens::new(line);
        let Some((_, keyword)) = tokens.next() else {
            continue;
        };
        let at = |col: usize| Position {
            line: line_no,
            column: col,
        };
        let err = |col: usize, msg: String| SceneFileError::at(file, at(col), msg);
        match keyword {
            "v" | "vn" => {
                let mut c = [0f32; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    *slot = number(&mut tokens, line, file, line_no, keyword, k)?;
                }
                if keyword == "v" {
                    positions.push(Vec3::from(c));
                } else {
                    normals.push(Vec3::from(c));
                }
            }
            "vt" => {
                let u = number(&mut tokens, line, file, line_no, keyword, 0)?;
                // v is optional in the format (1D textures).
                let v = match tokens.peek() {
                    Some(_) => number(&mut tokens, line, file, line_no, keyword, 1)?,
                    None => 0.0,
                };
                uvs.push(Vec2::new(u, v));
            }
            "f" => {
                let mut face: Vec<u32> = Vec::new();
                while let Some((col, tok)) = tokens.next() {
                    let mut parts = tok.split('/');
                    let resolve = |s: Option<&str>,
                                   count: usize,
                                   what: &str|
                     -> Result<u32, SceneFileError> {
                        match s {
                            None | Some("") => Ok(u32::MAX),
                            Some(s) => {
                                let i: i64 = s.parse().map_err(|_| {
                                    err(col, format!("face corner '{tok}': '{s}' is not an index; expected v, v/vt, v//vn or v/vt/vn"))
                                })?;
                                let r = if i > 0 { i - 1 } else { count as i64 + i };
                                if i == 0 || r < 0 || r >= count as i64 {
                                    return Err(err(
                                        col,
                                        format!(
                                            "face corner '{tok}': {what} index {i} is out of range (the file has {count} {what} so far; indices start at 1)"
                                        ),
                                    ));
                                }
                                Ok(r as u32)
                            }
                        }
                    };
                    let v = resolve(parts.next(), positions.len(), "v")?;
                    if v == u32::MAX {
                        return Err(err(col, format!("face corner '{tok}' has no vertex index")));
                    }
                    let vt = resolve(parts.next(), uvs.len(), "vt")?;
                    let vn = resolve(parts.next(), normals.len(), "vn")?;
                    if parts.next().is_some() {
                        return Err(err(
                            col,
                            format!("face corner '{tok}' has more than three indices"),
                        ));
                    }
                    if vt == u32::MAX {
                        without_uv += 1
                    } else {
                        with_uv += 1
                    }
                    if vn == u32::MAX {
                        without_n += 1
                    } else {
                        with_n += 1
                    }
                    let key = (v, vt, vn);
                    let id = *corners.entry(key).or_insert_with(|| {
                        corner_list.push(key);
                        corner_list.len() as u32 - 1
                    });
                    face.push(id);
                }
                if face.len() < 3 {
                    return Err(err(
                        1,
                        format!("a face needs at least 3 corners, found {}", face.len()),
                    ));
                }
                for k in 1..face.len() - 1 {
                    indices.push([face[0], face[k], face[k + 1]]);
                }
            }
            // Grouping, materials and the rest do not change the geometry weft uses.
            _ => {}
        }
    }
    if indices.is_empty() {
        return Err(SceneFileError::file(file, "the OBJ file has no faces"));
    }
    let mut info = ObjInfo::default();
    let use_uv = with_uv > 0 && without_uv == 0;
    let use_n = with_n > 0 && without_n == 0;
    if with_uv > 0 && without_uv > 0 {
        info.warnings.push(format!(
            "{file}: {without_uv} of {} face corners have no texture coordinates; all are ignored",
            with_uv + without_uv
        ));
    }
    if with_n > 0 && without_n > 0 {
        info.warnings.push(format!(
            "{file}: {without_n} of {} face corners have no normal; normals are computed instead",
            with_n + without_n
        ));
    }
    let mut mesh = Mesh::default();
    for &(v, vt, vn) in &corner_list {
        mesh.positions.push(positions[v as usize]);
        if use_uv {
            mesh.uvs.push(uvs[vt as usize]);
        }
        if use_n {
            mesh.normals.push(normals[vn as usize]);
        }
    }
    mesh.indices = indices;
    Ok((mesh, info))
}

fn number(
    tokens: &mut Tokens<'_>,
    line: &str,
    file: &str,
    line_no: usize,
    keyword: &str,
    k: usize,
) -> Result<f32, SceneFileError> {
    let names = ["x", "y", "z"];
    let what = if keyword == "vt" {
        ["u", "v", "w"][k]
    } else {
        names[k]
    };
    match tokens.next() {
        None => Err(SceneFileError::at(
            file,
            Position {
                line: line_no,
                column: line.chars().count() + 1,
            },
            format!("'{keyword}' line ends early: expected the {what} coordinate"),
        )),
        Some((col, tok)) => match tok.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(SceneFileError::at(
                file,
                Position {
                    line: line_no,
                    column: col,
                },
                format!("'{keyword}' {what} coordinate '{tok}' is not finite"),
            )),
            Err(_) => Err(SceneFileError::at(
                file,
                Position {
                    line: line_no,
                    column: col,
                },
                format!("'{keyword}' {what} coordinate '{tok}' is not a number"),
            )),
        },
    }
}

/// Whitespace-separated tokens with their 1-based character columns.
struct Tokens<'a> {
    rest: std::iter::Peekable<std::str::CharIndices<'a>>,
    line: &'a str,
    /// Characters consumed so far, so a token's column costs nothing to find (counting
    /// the characters before each token made a long face line quadratic: 65,535 corners
    /// took minutes).
    consumed: usize,
}

impl<'a> Tokens<'a> {
    fn new(line: &'a str) -> Tokens<'a> {
        Tokens {
            rest: line.char_indices().peekable(),
            line,
            consumed: 0,
        }
    }

    fn skip_space(&mut self) {
        while let Some(&(_, c)) = self.rest.peek() {
            if c.is_whitespace() {
                self.rest.next();
                self.consumed += 1;
            } else {
                break;
            }
        }
    }

    fn peek(&mut self) -> Option<()> {
        self.skip_space();
        self.rest.peek().map(|_| ())
    }

    fn next(&mut self) -> Option<(usize, &'a str)> {
        self.skip_space();
        let &(start, _) = self.rest.peek()?;
        let col = self.consumed + 1;
        let mut end = self.line.len();
        while let Some(&(i, c)) = self.rest.peek() {
            if c.is_whitespace() {
                end = i;
                break;
            }
            self.rest.next();
            self.consumed += 1;
        }
        Some((col, &self.line[start..end]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_order_mark_does_not_hide_the_first_line() {
        // Editors on Windows write a UTF-8 BOM; it used to glue onto the first keyword, so
        // the first vertex was dropped and every index after it shifted.
        let obj = "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let (m, _) = read_obj(obj.as_bytes(), "bom.obj").unwrap();
        assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(m.indices, vec![[0, 1, 2]]);
    }

    #[test]
    fn quad_with_uvs_and_normals() {
        let obj = "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
        let (m, info) = read_obj(obj.as_bytes(), "q.obj").unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.uvs[2], Vec2::new(1.0, 1.0));
        assert_eq!(m.normals, vec![Vec3::Z; 4]);
        assert!(info.warnings.is_empty());
    }

    #[test]
    fn negative_indices_count_back() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n";
        let (m, _) = read_obj(obj.as_bytes(), "n.obj").unwrap();
        assert_eq!(m.positions[2], Vec3::new(0.0, 1.0, 0.0));
        assert!(m.normals.is_empty() && m.uvs.is_empty());
    }

    #[test]
    fn errors_name_the_token() {
        let e = read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "x.obj").unwrap_err();
        assert_eq!((e.line(), e.column()), (Some(4), Some(7)), "{e}");
        let e = read_obj(b"v 0 0 0\nv 1 nan 0\n", "x.obj").unwrap_err();
        assert_eq!((e.line(), e.column()), (Some(2), Some(5)), "{e}");
        let e = read_obj(b"v 0 0\n", "x.obj").unwrap_err();
        assert_eq!((e.line(), e.column()), (Some(1), Some(6)), "{e}");
    }

    #[test]
    fn a_polygon_of_65535_corners_is_fanned() {
        // A regular polygon on the unit circle as one face line of about 500 KB; the
        // reader used to spend time quadratic in the line length finding columns.
        let n = 65_535;
        let mut obj = String::new();
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            obj += &format!("v {} {} 0\n", a.cos(), a.sin());
        }
        obj += "f";
        for k in 1..=n {
            obj += &format!(" {k}");
        }
        obj += "\n";
        let (m, _) = read_obj(obj.as_bytes(), "big.obj").unwrap();
        assert_eq!(m.indices.len(), n - 2);
        assert_eq!(m.indices[0], [0, 1, 2]);
        assert_eq!(m.indices[n - 3], [0, n as u32 - 2, n as u32 - 1]);
        // A bad last corner of the long line is reported at its column.
        let bad = format!("{}f{} 0\n", obj, " 1".repeat(n));
        let e = read_obj(bad.as_bytes(), "big.obj").unwrap_err();
        assert_eq!(
            (e.line(), e.column()),
            (Some(n + 2), Some(2 * n + 3)),
            "{e}"
        );
    }

    #[test]
    fn columns_count_characters_not_bytes() {
        // U+3000 (ideographic space, three bytes) is whitespace: the bad index 9 is at
        // character 7.
        let e = read_obj(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf\u{3000}1 2 9\n".as_bytes(),
            "x.obj",
        )
        .unwrap_err();
        assert_eq!((e.line(), e.column()), (Some(4), Some(7)), "{e}");
    }
}
