//! The input columns of `weft bsdf eval` and `weft bsdf pdf` (weave spec 8.4): the six
//! direction columns, optionally followed by `u,v` (the point model of a woven fabric)
//! and then by `dudx,dvdx,dudy,dvdy` (the filtered model). The header says which; every
//! row must have its columns.

use weft_bsdf::Vec3;
use weft_bsdf::weave::Footprint;

use crate::bsdf::direction::{normalise, parse_number};

/// Every column a row may have, in order.
const ALL: [&str; 12] = [
    "wi_x", "wi_y", "wi_z", "wo_x", "wo_y", "wo_z", "u", "v", "dudx", "dvdx", "dudy", "dvdy",
];

/// Which of the optional columns an input has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Columns {
    /// The six direction columns only: the far field, as without a weave.
    Directions,
    /// Then `u,v`: the point model at (u, v).
    Point,
    /// Then `u,v,dudx,dvdx,dudy,dvdy`: the model filtered over that footprint.
    Filtered,
}

impl Columns {
    /// How many columns a row has.
    pub fn count(self) -> usize {
        match self {
            Columns::Directions => 6,
            Columns::Point => 8,
            Columns::Filtered => 12,
        }
    }

    /// The column names.
    pub fn names(self) -> &'static [&'static str] {
        &ALL[..self.count()]
    }

    /// The header line, without its line end.
    pub fn header(self) -> String {
        self.names().join(",")
    }

    /// The columns a header line (without its line end) names, or what is wrong with it.
    pub fn from_header(line: &[u8]) -> Result<Columns, String> {
        let names: Vec<&[u8]> = fields(line).collect();
        for columns in [Columns::Directions, Columns::Point, Columns::Filtered] {
            if names
                .iter()
                .copied()
                .eq(columns.names().iter().map(|n| n.as_bytes()))
            {
                return Ok(columns);
            }
        }
        let derivatives = &ALL[8..];
        if names.len() == 10
            && names[..6]
                .iter()
                .copied()
                .eq(ALL[..6].iter().map(|n| n.as_bytes()))
            && names[6..]
                .iter()
                .copied()
                .eq(derivatives.iter().map(|n| n.as_bytes()))
        {
            return Err(format!(
                "the derivative columns {} need the columns u,v before them (weave spec 8.4)",
                derivatives.join(",")
            ));
        }
        Err(format!(
            "expected the header {} (optionally followed by u,v and then {}), got '{}'",
            Columns::Directions.header(),
            derivatives.join(","),
            String::from_utf8_lossy(line).trim()
        ))
    }
}

/// The comma-separated fields of a line, trimmed.
pub fn fields(line: &[u8]) -> impl Iterator<Item = &[u8]> + Clone {
    line.split(|&b| b == b',').map(<[u8]>::trim_ascii)
}

/// One input row: the normalised directions and, with `u,v`, the footprint.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// Towards the light.
    pub wi: Vec3,
    /// Towards the viewer.
    pub wo: Vec3,
    /// (u, v) and the derivatives, all 0 without the derivative columns (the point
    /// model); `None` without `u,v` (the far field).
    pub footprint: Option<Footprint>,
}

/// A row (without its line end) as `columns` says: finite numbers, two non-zero
/// vectors; errors name the column.
pub fn parse_row(line: &[u8], columns: Columns) -> Result<Row, String> {
    let count = fields(line).count();
    if count != columns.count() {
        return Err(format!(
            "expected {} columns ({}), got {count}",
            columns.count(),
            columns.header()
        ));
    }
    let mut x = [0.0f64; 12];
    for (k, field) in fields(line).enumerate() {
        let text = std::str::from_utf8(field).unwrap_or("");
        let value = match std::str::from_utf8(field) {
            Ok(text) => parse_number(text),
            Err(_) => Err(format!(
                "'{}' is not a number",
                String::from_utf8_lossy(field)
            )),
        };
        x[k] = value.map_err(|problem| format!("column {} ({}): {problem}", k + 1, ALL[k]))?;
        // The derivatives are f32 in the model: one that overflows it is refused, not
        // turned into infinity.
        if k >= 8 && !(x[k] as f32).is_finite() {
            return Err(format!(
                "column {} ({}): '{text}' is beyond the range of a 32-bit float (about 3.4e38)",
                k + 1,
                ALL[k]
            ));
        }
    }
    let wi = normalise([x[0], x[1], x[2]]).ok_or("wi is the zero vector; expected a direction")?;
    let wo = normalise([x[3], x[4], x[5]]).ok_or("wo is the zero vector; expected a direction")?;
    let footprint = match columns {
        Columns::Directions => None,
        Columns::Point => Some(Footprint::point(x[6], x[7])),
        Columns::Filtered => Some(Footprint {
            duv: Some([x[8], x[9], x[10], x[11]].map(|d| d as f32)),
            ..Footprint::point(x[6], x[7])
        }),
    };
    Ok(Row { wi, wo, footprint })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(line: &str) -> Result<Columns, String> {
        Columns::from_header(line.as_bytes())
    }

    fn row(line: &str, columns: Columns) -> Result<Row, String> {
        parse_row(line.as_bytes(), columns)
    }

    #[test]
    fn headers_name_the_columns() {
        assert_eq!(
            header("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z"),
            Ok(Columns::Directions)
        );
        assert_eq!(
            header("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v"),
            Ok(Columns::Point)
        );
        assert_eq!(
            header("wi_x, wi_y,wi_z,wo_x,wo_y,wo_z,u,v,dudx,dvdx,dudy,dvdy"),
            Ok(Columns::Filtered)
        );
        let e = header("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,dudx,dvdx,dudy,dvdy").unwrap_err();
        assert!(e.contains("need the columns u,v"), "{e}");
        let e = header("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,v,u").unwrap_err();
        assert!(e.starts_with("expected the header wi_x,"), "{e}");
        assert!(
            e.contains("(optionally followed by u,v and then dudx,dvdx,dudy,dvdy)"),
            "{e}"
        );
        assert!(
            e.ends_with("got 'wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,v,u'"),
            "{e}"
        );
    }

    #[test]
    fn rows_have_their_columns() {
        let r = row("0,0,2,0,0,1,0.25,-3.5", Columns::Point).unwrap();
        let fp = r.footprint.unwrap();
        assert_eq!((fp.u, fp.v, fp.duv), (0.25, -3.5, Some([0.0; 4])));
        assert_eq!((r.wi.z, r.wo.z), (1.0, 1.0));
        let r = row("0,0,1,0,0,1,1,2,0.5,0,0,-0.25", Columns::Filtered).unwrap();
        assert_eq!(r.footprint.unwrap().duv, Some([0.5, 0.0, 0.0, -0.25]));
        assert!(
            row("0,0,1,0,0,1", Columns::Directions)
                .unwrap()
                .footprint
                .is_none()
        );
        let e = row("0,0,1,0,0,1,1", Columns::Point).unwrap_err();
        assert_eq!(
            e,
            "expected 8 columns (wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,u,v), got 7"
        );
        let e = row("0,0,1,0,0,1,nan,0", Columns::Point).unwrap_err();
        assert!(e.starts_with("column 7 (u): 'nan' is not finite"), "{e}");
        let e = row("0,0,1,0,0,1,0,0,0,1e39,0,0", Columns::Filtered).unwrap_err();
        assert!(e.starts_with("column 10 (dvdx): '1e39' is beyond"), "{e}");
        let e = row("0,0,1,0,0,1,0,0,0,0,x,0", Columns::Filtered).unwrap_err();
        assert_eq!(e, "column 11 (dudy): 'x' is not a number");
    }
}
