//! The body of a PLY file: its scalar types, its three formats, and the reader of one
//! value at a time that names the element, the instance and the property in its errors
//! (the line and column in ASCII files, the byte offset in binary ones).

use crate::error::{Position, SceneFileError};

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    pub(crate) fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Format {
    Ascii,
    Little,
    Big,
}

pub(crate) struct Ctx<'a> {
    pub(crate) element: &'a str,
    pub(crate) instance: usize,
    pub(crate) count: usize,
    pub(crate) property: &'a str,
}

pub(crate) struct Body<'a> {
    pub(crate) bytes: &'a [u8],
    pub(crate) pos: usize,
    pub(crate) format: Format,
    /// Offset of the body in the file.
    pub(crate) base: usize,
    /// Current ASCII line and column.
    pub(crate) line: usize,
    pub(crate) col: usize,
    pub(crate) file: &'a str,
}

impl Body<'_> {
    pub(crate) fn error(&self, ctx: &Ctx<'_>, msg: String) -> SceneFileError {
        let what = if ctx.property.is_empty() {
            format!("{} {} of {}", ctx.element, ctx.instance, ctx.count)
        } else {
            format!(
                "{} {} of {}, property '{}'",
                ctx.element, ctx.instance, ctx.count, ctx.property
            )
        };
        match self.format {
            Format::Ascii => SceneFileError::at(
                self.file,
                Position {
                    line: self.line,
                    column: self.col,
                },
                format!("{msg} ({what})"),
            ),
            _ => SceneFileError::file(
                self.file,
                format!("byte {}: {msg} ({what})", self.base + self.pos),
            ),
        }
    }

    pub(crate) fn scalar(&mut self, ty: Scalar, ctx: &Ctx<'_>) -> Result<f64, SceneFileError> {
        if self.format == Format::Ascii {
            return self.ascii(ty, ctx);
        }
        let n = ty.size();
        if self.pos + n > self.bytes.len() {
            return Err(self.error(
                ctx,
                format!(
                    "unexpected end of file: the body is truncated ({} bytes, {} more needed)",
                    self.bytes.len(),
                    self.pos + n - self.bytes.len()
                ),
            ));
        }
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(&self.bytes[self.pos..self.pos + n]);
        if self.format == Format::Big {
            b[..n].reverse();
        }
        self.pos += n;
        Ok(match ty {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(b),
        })
    }

    pub(crate) fn ascii(&mut self, ty: Scalar, ctx: &Ctx<'_>) -> Result<f64, SceneFileError> {
        // Skip whitespace, counting lines.
        while let Some(&c) = self.bytes.get(self.pos) {
            if c == b'\n' {
                self.line += 1;
                self.col = 1;
            } else if c.is_ascii_whitespace() {
                self.col += 1;
            } else {
                break;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|c| !c.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self.error(
                ctx,
                "unexpected end of file: expected a number (truncated file?)".into(),
            ));
        }
        let tok = String::from_utf8_lossy(&self.bytes[start..self.pos]).into_owned();
        let parsed = match ty {
            Scalar::F32 | Scalar::F64 => tok.parse::<f64>().ok(),
            _ => tok.parse::<i64>().ok().map(|v| v as f64),
        };
        let Some(v) = parsed else {
            return Err(self.error(
                ctx,
                format!(
                    "'{tok}' is not a {}",
                    if matches!(ty, Scalar::F32 | Scalar::F64) {
                        "number"
                    } else {
                        "whole number"
                    }
                ),
            ));
        };
        self.col += tok.chars().count();
        Ok(v)
    }
}
