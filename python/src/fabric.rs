//! `weft._weft.Fabric` and `weft._weft.Cloth`: the model objects behind the Python
//! classes of `weft/__init__.py`, with their constructors, their parameters as a dict,
//! and the kernels of `model` taking and returning bytes of C-contiguous arrays.

use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use weft_bsdf::{Cloth, Fabric, FabricParams, Rgb, ThreadParams};

use crate::arrays::{directions, rows, to_bytes, unit_numbers};
use crate::model::{self, Model};

/// A validated fabric (`weft_bsdf::Fabric`), evaluated in its local frame (u, v, n).
#[pyclass(frozen, name = "Fabric", module = "weft._weft")]
pub struct PyFabric {
    pub fabric: Fabric,
}

/// A two-sided cloth (`weft_bsdf::Cloth`), evaluated in the shading frame.
#[pyclass(frozen, name = "Cloth", module = "weft._weft")]
pub struct PyCloth {
    pub cloth: Cloth,
}

fn invalid(error: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// Builds the fabric, or a `ValueError` naming the invalid parameter.
pub fn build(params: FabricParams) -> PyResult<Fabric> {
    Fabric::new(params).map_err(invalid)
}

#[pymethods]
impl PyFabric {
    /// The preset `key` (see `presets()`).
    #[staticmethod]
    fn preset(key: &str) -> PyResult<PyFabric> {
        let params = weft_bsdf::preset(key).map_err(invalid)?;
        Ok(PyFabric {
            fabric: build(params)?,
        })
    }

    /// The fabric file at `path` (TOML, docs/fabric-format.md).
    #[staticmethod]
    fn from_file(path: &str) -> PyResult<PyFabric> {
        if !std::path::Path::new(path).is_file() {
            return Err(PyFileNotFoundError::new_err(format!(
                "fabric file {path} does not exist"
            )));
        }
        let params = weft_fabric::load(path).map_err(invalid)?;
        Ok(PyFabric {
            fabric: build(params)?,
        })
    }

    /// A fabric file's text; `name` names it in errors.
    #[staticmethod]
    fn from_toml(text: &str, name: &str) -> PyResult<PyFabric> {
        let params = weft_fabric::parse(text, name).map_err(invalid)?;
        Ok(PyFabric {
            fabric: build(params)?,
        })
    }

    /// The parameters as a dict (angles in degrees, colours as RGB tuples).
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, self.fabric.params())
    }

    /// The fabric as a fabric file.
    fn to_toml(&self) -> String {
        weft_fabric::to_toml(self.fabric.params())
    }

    /// F for rows of `wi` and `wo` (float64 bytes, 3 a row); float32 bytes, 3 a row.
    fn eval<'py>(&self, py: Python<'py>, wi: &[u8], wo: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        eval(py, &self.fabric, wi, wo, None)
    }

    /// f = F / wi.z for rows of `wi` and `wo`.
    fn eval_conventional<'py>(
        &self,
        py: Python<'py>,
        wi: &[u8],
        wo: &[u8],
    ) -> PyResult<Bound<'py, PyBytes>> {
        let (wi, wo) = pair(wi, "wi", wo, "wo")?;
        let out = py.detach(|| model::eval_conventional(&self.fabric, &wi, &wo));
        Ok(PyBytes::new(py, &to_bytes(&out)))
    }

    /// The sampling density for rows of `wo` and `wi`; float32 bytes, 1 a row.
    fn pdf<'py>(&self, py: Python<'py>, wo: &[u8], wi: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        pdf(py, &self.fabric, wo, wi)
    }

    /// Samples for rows of `wo` and `u` (3 numbers a row); 7 float32 a row.
    fn sample<'py>(&self, py: Python<'py>, wo: &[u8], u: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        sample(py, &self.fabric, wo, u)
    }

    /// The directional albedo and its error for rows of `wo`; 6 float32 a row.
    fn albedo<'py>(
        &self,
        py: Python<'py>,
        wo: &[u8],
        n_cos: u32,
        n_phi: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        if !(2..=1 << 16).contains(&n_cos) || !(2..=1 << 16).contains(&n_phi) {
            return Err(PyValueError::new_err(format!(
                "resolution: expected two integers from 2 to 65536, got ({n_cos}, {n_phi})"
            )));
        }
        let wo = directions("wo", wo)?;
        let out = py.detach(|| model::albedo(&self.fabric, &wo, (n_cos, n_phi)));
        Ok(PyBytes::new(py, &to_bytes(&out)))
    }
}

#[pymethods]
impl PyCloth {
    /// The fabric seen from the side the normal points to.
    #[getter]
    fn front(&self) -> PyFabric {
        PyFabric {
            fabric: self.cloth.front.clone(),
        }
    }

    /// The fabric seen from the other side.
    #[getter]
    fn back(&self) -> PyFabric {
        PyFabric {
            fabric: self.cloth.back.clone(),
        }
    }

    /// The rotation of the thread frame about the normal, degrees.
    #[getter]
    fn rotation(&self) -> f32 {
        self.cloth.rotation.to_degrees()
    }

    /// A cloth: `front` seen from the side the normal points to, `back` (default: the
    /// front) from the other, the thread frame turned `rotation` degrees about n.
    #[new]
    #[pyo3(signature = (front, back = None, rotation = 0.0))]
    fn new(front: &PyFabric, back: Option<&PyFabric>, rotation: f64) -> PyResult<PyCloth> {
        if !(rotation.is_finite() && (-360.0..=360.0).contains(&rotation)) {
            return Err(PyValueError::new_err(format!(
                "rotation: expected degrees in [-360, 360], got {rotation}"
            )));
        }
        Ok(PyCloth {
            cloth: Cloth {
                front: front.fabric.clone(),
                back: back.unwrap_or(front).fabric.clone(),
                rotation: (rotation as f32).to_radians(),
            },
        })
    }

    /// F for rows of `wi` and `wo` in the shading frame; `albedo`, when given, is 6
    /// float64 a row (the warp's RGB, then the weft's) replacing the facing fabric's.
    #[pyo3(signature = (wi, wo, albedo = None))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        wi: &[u8],
        wo: &[u8],
        albedo: Option<&[u8]>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        eval(py, &self.cloth, wi, wo, albedo)
    }

    /// The sampling density for rows of `wo` and `wi`.
    fn pdf<'py>(&self, py: Python<'py>, wo: &[u8], wi: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        pdf(py, &self.cloth, wo, wi)
    }

    /// Samples for rows of `wo` and `u` (3 numbers a row); 7 float32 a row.
    fn sample<'py>(&self, py: Python<'py>, wo: &[u8], u: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        sample(py, &self.cloth, wo, u)
    }
}

/// Two direction arrays of the same length.
fn pair(
    a: &[u8],
    a_name: &str,
    b: &[u8],
    b_name: &str,
) -> PyResult<(Vec<weft_bsdf::Vec3>, Vec<weft_bsdf::Vec3>)> {
    let (a, b) = (directions(a_name, a)?, directions(b_name, b)?);
    if a.len() != b.len() {
        return Err(PyValueError::new_err(format!(
            "{a_name} has {} rows but {b_name} has {}; expected the same number",
            a.len(),
            b.len()
        )));
    }
    Ok((a, b))
}

fn eval<'py>(
    py: Python<'py>,
    m: &impl Model,
    wi: &[u8],
    wo: &[u8],
    albedo: Option<&[u8]>,
) -> PyResult<Bound<'py, PyBytes>> {
    let (wi, wo) = pair(wi, "wi", wo, "wo")?;
    let albedo = match albedo {
        Some(bytes) => {
            let a = rows("albedo", bytes, 6)?;
            if a.len() != 6 * wi.len() {
                return Err(PyValueError::new_err(format!(
                    "albedo has {} rows but wi has {}; expected the same number",
                    a.len() / 6,
                    wi.len()
                )));
            }
            if let Some(k) = a.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(PyValueError::new_err(format!(
                    "albedo: row {} holds {}; expected finite values >= 0",
                    k / 6,
                    a[k]
                )));
            }
            Some(a.iter().map(|&x| x as f32).collect::<Vec<f32>>())
        }
        None => None,
    };
    let out = py.detach(|| model::eval(m, &wi, &wo, albedo.as_deref()));
    Ok(PyBytes::new(py, &to_bytes(&out)))
}

fn pdf<'py>(
    py: Python<'py>,
    m: &impl Model,
    wo: &[u8],
    wi: &[u8],
) -> PyResult<Bound<'py, PyBytes>> {
    let (wo, wi) = pair(wo, "wo", wi, "wi")?;
    let out = py.detach(|| model::pdf(m, &wo, &wi));
    Ok(PyBytes::new(py, &to_bytes(&out)))
}

fn sample<'py>(
    py: Python<'py>,
    m: &impl Model,
    wo: &[u8],
    u: &[u8],
) -> PyResult<Bound<'py, PyBytes>> {
    let wo = directions("wo", wo)?;
    let u = unit_numbers("u", u, 3)?;
    if u.len() != 3 * wo.len() {
        return Err(PyValueError::new_err(format!(
            "wo has {} rows but u has {}; expected the same number",
            wo.len(),
            u.len() / 3
        )));
    }
    let out = py.detach(|| model::sample(m, &wo, &u));
    Ok(PyBytes::new(py, &to_bytes(&out)))
}

/// An f32 as the Python float of its shortest decimal (0.1f32 -> 0.1, not 0.100000001).
fn float(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

fn rgb_tuple(c: Rgb) -> (f64, f64, f64) {
    (float(c.x), float(c.y), float(c.z))
}

fn thread_dict<'py>(py: Python<'py>, t: &ThreadParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("eta", float(t.eta))?;
    d.set_item("albedo", rgb_tuple(t.albedo))?;
    d.set_item("kd", float(t.kd))?;
    d.set_item("gamma_s", float(t.gamma_s))?;
    d.set_item("gamma_v", float(t.gamma_v))?;
    d.set_item("coverage", float(t.coverage))?;
    d.set_item(
        "offsets",
        PyList::new(py, t.offsets.iter().map(|&x| float(x)))?,
    )?;
    match &t.lengths {
        Some(l) => d.set_item("lengths", PyList::new(py, l.iter().map(|&x| float(x)))?)?,
        None => d.set_item("lengths", py.None())?,
    }
    Ok(d)
}

/// The parameters as a dict with the keys of the fabric file format.
fn params_dict<'py>(py: Python<'py>, p: &FabricParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("quadrature", p.quadrature.to_string())?;
    d.set_item("tangent_samples", p.tangent_samples)?;
    d.set_item("fresnel", p.fresnel.to_string())?;
    d.set_item("gap", rgb_tuple(p.gap))?;
    for (t, name) in p.threads.iter().zip(weft_bsdf::SET_NAMES) {
        d.set_item(name, thread_dict(py, t)?)?;
    }
    Ok(d)
}
