//! Mitsuba's `serialized` mesh files: one or more triangle meshes, each a little-endian
//! header (`u16` 0x041C, `u16` version 3 or 4) followed by a zlib stream holding the
//! flags, (version 4) a NUL-terminated name, the vertex and triangle counts (`u64`), the
//! positions, optional normals, uvs and colours (f32 or f64 by the flags) and the `u32`
//! triangle indices. The file ends with the offset of each mesh (`u64` in version 4, `u32`
//! in version 3) and the mesh count (`u32`), so `shape_index` can seek to its mesh.
//!
//! As Mitsuba 3 does, the vertex colours are skipped and the file's face-normals flag is
//! ignored (the shape's `face_normals` property decides).

use std::io::Read;

use glam::{Vec2, Vec3};
use weft_render::Mesh;

use crate::error::SceneFileError;

const MAGIC: u16 = 0x041C;
const HAS_NORMALS: u32 = 0x0001;
const HAS_UVS: u32 = 0x0002;
const HAS_COLORS: u32 = 0x0008;
const DOUBLE: u32 = 0x2000;

type R<T> = Result<T, SceneFileError>;

/// Read mesh `index` of the serialized file `bytes`; `name` names the file in messages.
pub fn read_serialized(bytes: &[u8], name: &str, index: usize) -> R<Mesh> {
    let err = |m: String| SceneFileError::file(name, m);
    let version = header(bytes, 0).map_err(err)?;
    let start = if index == 0 {
        0
    } else {
        mesh_offset(bytes, version, index).map_err(err)?
    };
    // Every mesh has its own header; the offset table points at it.
    header(bytes, start).map_err(|m| err(format!("mesh {index}: {m}")))?;
    let mut data = Vec::new();
    flate2::read::ZlibDecoder::new(&bytes[start + 4..])
        .read_to_end(&mut data)
        .map_err(|e| err(format!("mesh {index}: the zlib stream is corrupt: {e}")))?;
    parse_mesh(&data, version).map_err(|m| err(format!("mesh {index}: {m}")))
}

/// The version of the header at `at`.
fn header(bytes: &[u8], at: usize) -> Result<u16, String> {
    let h = bytes
        .get(at..at + 4)
        .ok_or_else(|| format!("the file ends before the header at byte {at}"))?;
    let magic = u16::from_le_bytes([h[0], h[1]]);
    let version = u16::from_le_bytes([h[2], h[3]]);
    if magic != MAGIC {
        return Err(format!(
            "not a Mitsuba serialized mesh (identifier 0x{magic:04X} at byte {at}, expected 0x041C)"
        ));
    }
    if version != 3 && version != 4 {
        return Err(format!(
            "unsupported serialized version {version} (weft reads versions 3 and 4)"
        ));
    }
    Ok(version)
}

/// The byte offset of mesh `index` from the table at the end of the file.
fn mesh_offset(bytes: &[u8], version: u16, index: usize) -> Result<usize, String> {
    let n = bytes.len();
    let count = n
        .checked_sub(4)
        .map(|at| u32::from_le_bytes(bytes[at..].try_into().expect("4 bytes")) as usize)
        .ok_or("the file is too short for its mesh count")?;
    if index >= count {
        return Err(format!(
            "shape_index {index} is out of range: the file holds {count} mesh(es), 0 ..= {}",
            count.saturating_sub(1)
        ));
    }
    let width = if version == 4 { 8 } else { 4 };
    let at = (count - index)
        .checked_mul(width)
        .and_then(|t| n.checked_sub(4 + t))
        .ok_or("the file is too short for its table of mesh offsets")?;
    let offset = if width == 8 {
        u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes")) as usize
    } else {
        u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize
    };
    if offset >= n {
        return Err(format!(
            "the offset of mesh {index} ({offset}) lies past the end of the file ({n} bytes)"
        ));
    }
    Ok(offset)
}

/// A reader over the decompressed data of one mesh.
struct Cursor<'d> {
    data: &'d [u8],
    at: usize,
}

impl<'d> Cursor<'d> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'d [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or_else(|| {
                format!(
                    "the data ends inside the {what} (needs {n} bytes at {}, has {})",
                    self.at,
                    self.data.len()
                )
            })?;
        let s = &self.data[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4"),
        ))
    }

    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().expect("8"),
        ))
    }

    /// `count` floats in single or double precision, as f32.
    fn floats(&mut self, count: usize, double: bool, what: &str) -> Result<Vec<f32>, String> {
        let size = if double { 8 } else { 4 };
        let raw = self.take(count.checked_mul(size).ok_or("counts overflow")?, what)?;
        Ok(if double {
            raw.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8")) as f32)
                .collect()
        } else {
            raw.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4")))
                .collect()
        })
    }
}

fn parse_mesh(data: &[u8], version: u16) -> Result<Mesh, String> {
    let mut c = Cursor { data, at: 0 };
    let flags = c.u32("flags")?;
    if version == 4 {
        let len = data[c.at..]
            .iter()
            .position(|&b| b == 0)
            .ok_or("the mesh name is not NUL-terminated")?;
        c.take(len + 1, "mesh name")?;
    }
    let vertices = c.u64("vertex count")?;
    let triangles = c.u64("triangle count")?;
    // Counts the data cannot hold are rejected before anything is allocated.
    let rest = (data.len() - c.at) as u64;
    if vertices.saturating_mul(12) > rest || triangles.saturating_mul(12) > rest {
        return Err(format!(
            "{vertices} vertices and {triangles} triangles do not fit in the {rest} bytes left"
        ));
    }
    let (nv, nt) = (vertices as usize, triangles as usize);
    let double = flags & DOUBLE != 0;
    let vec3s = |v: Vec<f32>| -> Vec<Vec3> {
        v.chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect()
    };
    let positions = vec3s(c.floats(3 * nv, double, "positions")?);
    let normals = if flags & HAS_NORMALS != 0 {
        vec3s(c.floats(3 * nv, double, "normals")?)
    } else {
        Vec::new()
    };
    let uvs = if flags & HAS_UVS != 0 {
        c.floats(2 * nv, double, "texture coordinates")?
            .chunks_exact(2)
            .map(|t| Vec2::new(t[0], t[1]))
            .collect()
    } else {
        Vec::new()
    };
    if flags & HAS_COLORS != 0 {
        c.floats(3 * nv, double, "vertex colours")?;
    }
    let raw = c.take(nt * 12, "triangle indices")?;
    let mut indices = Vec::with_capacity(nt);
    for t in raw.chunks_exact(12) {
        let i = |k: usize| u32::from_le_bytes(t[4 * k..4 * k + 4].try_into().expect("4"));
        let tri = [i(0), i(1), i(2)];
        if let Some(bad) = tri.iter().find(|&&v| v as usize >= nv) {
            return Err(format!(
                "triangle {} uses vertex {bad}, but the mesh has {nv} vertices",
                indices.len()
            ));
        }
        indices.push(tri);
    }
    Ok(Mesh {
        positions,
        normals,
        uvs,
        indices,
    })
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use super::*;

    /// One mesh to write: flags, positions, uvs, triangles.
    type TestMesh = (u32, Vec<[f64; 3]>, Vec<[f32; 2]>, Vec<[u32; 3]>);

    /// A serialized file of the meshes `meshes`, written by hand from the format
    /// description.
    fn file(version: u16, meshes: &[TestMesh]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut offsets = Vec::new();
        for (flags, pos, uvs, tris) in meshes {
            offsets.push(out.len() as u64);
            out.extend_from_slice(&MAGIC.to_le_bytes());
            out.extend_from_slice(&version.to_le_bytes());
            let mut raw = Vec::new();
            raw.extend_from_slice(&flags.to_le_bytes());
            if version == 4 {
                raw.extend_from_slice(b"part\0");
            }
            raw.extend_from_slice(&(pos.len() as u64).to_le_bytes());
            raw.extend_from_slice(&(tris.len() as u64).to_le_bytes());
            for p in pos {
                for x in p {
                    if flags & DOUBLE != 0 {
                        raw.extend_from_slice(&x.to_le_bytes());
                    } else {
                        raw.extend_from_slice(&(*x as f32).to_le_bytes());
                    }
                }
            }
            for t in uvs {
                for x in t {
                    if flags & DOUBLE != 0 {
                        raw.extend_from_slice(&(*x as f64).to_le_bytes());
                    } else {
                        raw.extend_from_slice(&x.to_le_bytes());
                    }
                }
            }
            for t in tris {
                for i in t {
                    raw.extend_from_slice(&i.to_le_bytes());
                }
            }
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
            z.write_all(&raw).unwrap();
            out.extend_from_slice(&z.finish().unwrap());
        }
        for o in &offsets {
            if version == 4 {
                out.extend_from_slice(&o.to_le_bytes());
            } else {
                out.extend_from_slice(&(*o as u32).to_le_bytes());
            }
        }
        out.extend_from_slice(&(meshes.len() as u32).to_le_bytes());
        out
    }

    fn two_meshes(version: u16) -> Vec<u8> {
        let tri = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let quad = vec![
            [0.0, 0.0, 2.0],
            [1.0, 0.0, 2.0],
            [1.0, 1.0, 2.0],
            [0.0, 1.0, 2.0],
        ];
        let quad_uvs = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        file(
            version,
            &[
                (0x1000, tri, vec![], vec![[0, 1, 2]]),
                (0x2000 | HAS_UVS, quad, quad_uvs, vec![[0, 1, 2], [0, 2, 3]]),
            ],
        )
    }

    #[test]
    fn every_mesh_of_versions_3_and_4_is_found_by_its_index() {
        for version in [3, 4] {
            let bytes = two_meshes(version);
            let a = read_serialized(&bytes, "t.serialized", 0).unwrap();
            assert_eq!(a.positions.len(), 3);
            assert_eq!(a.indices, vec![[0, 1, 2]]);
            assert!(a.uvs.is_empty() && a.normals.is_empty());
            let b = read_serialized(&bytes, "t.serialized", 1).unwrap();
            assert_eq!(b.positions[2], Vec3::new(1.0, 1.0, 2.0));
            assert_eq!(b.uvs[3], Vec2::new(0.0, 1.0));
            assert_eq!(b.indices.len(), 2);
        }
    }

    #[test]
    fn bad_files_are_errors_naming_the_problem() {
        let bytes = two_meshes(4);
        let e = read_serialized(&bytes, "t.serialized", 2).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let e = read_serialized(b"PK\x03\x04", "t.serialized", 0).unwrap_err();
        assert!(
            e.to_string().contains("not a Mitsuba serialized mesh"),
            "{e}"
        );
        let mut cut = bytes.clone();
        cut.truncate(30);
        assert!(read_serialized(&cut, "t.serialized", 0).is_err());
        let bad_index = file(4, &[(0x1000, vec![[0.0; 3]; 3], vec![], vec![[0, 1, 3]])]);
        let e = read_serialized(&bad_index, "t.serialized", 0).unwrap_err();
        assert!(e.to_string().contains("uses vertex 3"), "{e}");
    }
}
