//! Arrays crossing the boundary: rows of f64 read from the bytes of a C-contiguous numpy
//! array, checked (finite, non-zero) and normalised the way the command line normalises,
//! and f32 results written back as bytes.
//!
//! The Python side (`weft/_arrays.py`) checks dtypes and shapes and hands over
//! `float64` bytes; this side checks the values, so no array reaches the model
//! unchecked and an error names the argument and the row.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use weft_bsdf::Vec3;

/// `bytes` as `n` rows of `width` f64, or an error naming `name` if the length is wrong.
pub fn rows(name: &str, bytes: &[u8], width: usize) -> PyResult<Vec<f64>> {
    let row_bytes = width * 8;
    if bytes.len() % row_bytes != 0 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected rows of {width} float64 values, got {} bytes",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|b| f64::from_ne_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
        .collect())
}

/// Rows of three numbers as unit vectors: each row finite and non-zero, normalised in f64
/// and rounded to f32 (as `weft bsdf eval` reads its CSV).
pub fn directions(name: &str, bytes: &[u8]) -> PyResult<Vec<Vec3>> {
    let values = rows(name, bytes, 3)?;
    values
        .chunks_exact(3)
        .enumerate()
        .map(|(row, v)| {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "{name}: row {row} ({}, {}, {}) is not finite",
                    v[0], v[1], v[2]
                )));
            }
            normalise([v[0], v[1], v[2]]).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "{name}: row {row} is the zero vector; expected a direction"
                ))
            })
        })
        .collect()
}

/// Rows of `width` numbers in [0, 1), as f32.
pub fn unit_numbers(name: &str, bytes: &[u8], width: usize) -> PyResult<Vec<f32>> {
    let values = rows(name, bytes, width)?;
    values
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            let x32 = x as f32;
            if (0.0..1.0).contains(&x32) {
                Ok(x32)
            } else {
                Err(PyValueError::new_err(format!(
                    "{name}: row {} holds {x}; expected numbers in [0, 1)",
                    k / width
                )))
            }
        })
        .collect()
}

/// `v / |v|` in f64, rounded to f32: weft-core's rule, the one the command line's CSV
/// reader uses, so a direction given here and there is the same f32 vector.
pub use weft_bsdf::normalize_f64 as normalise;

/// f32 values as native-endian bytes, for `numpy.frombuffer`.
pub fn to_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|x| x.to_ne_bytes()).collect()
}
