//! The named attributes Mitsuba 3 makes of a PLY element's other properties, for the
//! `mesh_attribute` texture: `r g b` (or `red green blue`, with an optional alpha) become
//! `{element}_color`; runs of properties sharing a prefix with one-letter postfixes in one
//! of the sequences `x y z w`, `r g b a`, `0 1 2 3`, `1 2 3 4` become
//! `{element}_{prefix}` (`{element}_{prefix}_color` for `r g b a`), kept with 1 or 3
//! fields. Integer fields are normalised to [0, 1] and decoded from sRGB, as Mitsuba's
//! PLY reader converts them. Properties that fit no group are not attributes.

use glam::Vec3;

/// The attributes of one mesh: per vertex, and per triangle (a polygon's value repeated
/// for each triangle of its fan).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshAttributes {
    /// `vertex_*` attributes, one value per vertex.
    pub vertex: Vec<(String, Vec<Vec3>)>,
    /// `face_*` attributes, one value per triangle.
    pub face: Vec<(String, Vec<Vec3>)>,
}

impl MeshAttributes {
    /// The names of every attribute, for messages.
    pub fn names(&self) -> Vec<&str> {
        self.vertex
            .iter()
            .chain(&self.face)
            .map(|(n, _)| n.as_str())
            .collect()
    }
}

/// An attribute of an element: its name and the indices of its properties (1 or 3; a
/// colour's alpha is dropped).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Group {
    pub name: String,
    pub props: Vec<usize>,
}

/// The postfix sequences, by position in the attribute (Mitsuba's table).
const POSTFIXES: [&[u8; 4]; 4] = [b"xr01", b"yg12", b"zb23", b"wa34"];

/// The attributes of element `element` (`vertex` or `face`) whose properties are
/// `names` (None for one that is not a scalar or is reserved: a position, normal, uv or
/// the index list).
pub(crate) fn groups(element: &str, names: &[Option<&str>]) -> Vec<Group> {
    let mut out = Vec::new();
    let find = |n: &str| names.iter().position(|x| *x == Some(n));
    let colour = match (find("r"), find("g"), find("b")) {
        (Some(r), Some(g), Some(b)) => Some([r, g, b]),
        _ => match (find("red"), find("green"), find("blue")) {
            (Some(r), Some(g), Some(b)) => Some([r, g, b]),
            _ => None,
        },
    };
    if let Some(c) = colour {
        out.push(Group {
            name: format!("{element}_color"),
            props: c.to_vec(),
        });
    }
    let colour_names = ["r", "g", "b", "a", "red", "green", "blue", "alpha"];
    // The run being read: prefix, postfix sequence, properties.
    let mut run: Option<(String, usize, Vec<usize>)> = None;
    let mut seen: Vec<String> = Vec::new();
    let flush = |run: &mut Option<(String, usize, Vec<usize>)>,
                 out: &mut Vec<Group>,
                 seen: &mut Vec<String>| {
        if let Some((prefix, seq, props)) = run.take() {
            if props.len() == 1 || props.len() == 3 {
                let colour = if seq == 1 { "_color" } else { "" };
                out.push(Group {
                    name: format!("{element}_{prefix}{colour}"),
                    props,
                });
            }
            seen.push(prefix);
        }
    };
    for (i, name) in names.iter().enumerate() {
        let Some(name) = name.filter(|n| !colour_names.contains(n)) else {
            flush(&mut run, &mut out, &mut seen);
            continue;
        };
        let Some((prefix, postfix)) = name.rsplit_once('_') else {
            flush(&mut run, &mut out, &mut seen);
            continue;
        };
        let &[c] = postfix.as_bytes() else {
            flush(&mut run, &mut out, &mut seen);
            continue;
        };
        if run.as_ref().is_some_and(|(p, _, _)| p != prefix) {
            flush(&mut run, &mut out, &mut seen);
        }
        match &mut run {
            Some((_, seq, props)) => {
                if props.len() < 4 && POSTFIXES[props.len()][*seq] == c {
                    props.push(i);
                } else {
                    // A broken sequence: the attribute is dropped.
                    let prefix = prefix.to_owned();
                    run = None;
                    seen.push(prefix);
                }
            }
            None if seen.iter().any(|p| p == prefix) => {}
            None => {
                if let Some(seq) = POSTFIXES[0].iter().position(|&x| x == c) {
                    run = Some((prefix.to_owned(), seq, vec![i]));
                }
            }
        }
    }
    flush(&mut run, &mut out, &mut seen);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(g: &[Group]) -> Vec<(&str, Vec<usize>)> {
        g.iter()
            .map(|g| (g.name.as_str(), g.props.clone()))
            .collect()
    }

    #[test]
    fn groups_follow_mitsubas_naming() {
        // x y z reserved; color_0..2 is vertex_color; rgb under a prefix gets _color;
        // a lone property without postfix and a 2-field run are not attributes.
        let props = [
            None,
            None,
            None,
            Some("color_0"),
            Some("color_1"),
            Some("color_2"),
            Some("albedo_r"),
            Some("albedo_g"),
            Some("albedo_b"),
            Some("temperature"),
            Some("uv2_x"),
            Some("uv2_y"),
            Some("w_1"),
        ];
        assert_eq!(
            names(&groups("vertex", &props)),
            vec![
                ("vertex_color", vec![3, 4, 5]),
                ("vertex_albedo_color", vec![6, 7, 8]),
                ("vertex_w", vec![12]),
            ]
        );
        let bare = [Some("red"), Some("green"), Some("blue"), Some("alpha")];
        assert_eq!(
            names(&groups("face", &bare)),
            vec![("face_color", vec![0, 1, 2])]
        );
    }
}
