//! The extension's functions for Monte Carlo studies (`ambrotor.sweep`): paths of a rotor file
//! expanded ([`crate::overrides::expand`]), overrides applied, and one sample run
//! ([`crate::sample::run`]) returning a plain `dict` of its figures (no JSON in between).

use crate::errors::input_error;
use crate::overrides::{apply, expand, Scalar};
use crate::sample::{run, Cell, Request};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use pyo3::IntoPyObjectExt;

fn scalar(v: &Bound<'_, PyAny>) -> PyResult<Scalar> {
    if v.is_instance_of::<PyBool>() {
        Ok(Scalar::Bool(v.extract()?))
    } else if v.is_instance_of::<PyInt>() {
        Ok(Scalar::Int(v.extract()?))
    } else if v.is_instance_of::<PyString>() {
        Ok(Scalar::Str(v.extract()?))
    } else if v.is_instance_of::<PyFloat>() || v.hasattr("__float__")? {
        Ok(Scalar::Float(v.extract()?))
    } else {
        Err(input_error(
            format!(
                "an override value must be a number, a boolean or a string, not {}",
                v.get_type().name()?
            ),
            "Override",
        ))
    }
}

fn overrides(list: &[(String, Bound<'_, PyAny>)]) -> PyResult<Vec<(String, Scalar)>> {
    list.iter()
        .map(|(p, v)| Ok((p.clone(), scalar(v)?)))
        .collect()
}

fn scalar_object(py: Python<'_>, v: &Scalar) -> PyResult<PyObject> {
    match v {
        Scalar::Float(f) => f.into_py_any(py),
        Scalar::Int(i) => i.into_py_any(py),
        Scalar::Bool(b) => b.into_py_any(py),
        Scalar::Str(s) => s.into_py_any(py),
    }
}

/// The concrete paths `path` matches in the rotor file text: a list of
/// `(path, label, value in the file or None)`; `*` gives one per entry, labelled by its name.
#[pyfunction]
#[pyo3(signature = (text, path, name = "<string>"))]
fn expand_path(
    py: Python<'_>,
    text: &str,
    path: &str,
    name: &str,
) -> PyResult<Vec<(String, String, PyObject)>> {
    expand(text, name, path)
        .map_err(|e| input_error(e, "Override"))?
        .into_iter()
        .map(|e| {
            let v = match &e.value {
                Some(v) => scalar_object(py, v)?,
                None => py.None(),
            };
            Ok((e.path, e.label, v))
        })
        .collect()
}

/// The rotor file text with the overrides `[(path, value)]` applied (the text a sample runs).
#[pyfunction]
#[pyo3(signature = (text, overrides, name = "<string>"))]
fn apply_overrides(
    text: &str,
    overrides: Vec<(String, Bound<'_, PyAny>)>,
    name: &str,
) -> PyResult<String> {
    let o = self::overrides(&overrides)?;
    apply(text, name, &o).map_err(|e| input_error(e, "Override"))
}

/// One sample: the rotor file text with `overrides` applied, validated (a bad value raises
/// `RotorFileError` naming `name`, the line and the key), the `analyses` run for the
/// `controllers` over `speeds_hz`; a `dict` of figures (module `sample`).
#[pyfunction]
#[pyo3(signature = (text, overrides, analyses, controllers, speeds_hz, name = "<string>"))]
fn run_sample<'py>(
    py: Python<'py>,
    text: &str,
    overrides: Vec<(String, Bound<'py, PyAny>)>,
    analyses: Vec<String>,
    controllers: Vec<String>,
    speeds_hz: Vec<f64>,
    name: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let o = self::overrides(&overrides)?;
    let req = Request {
        analyses,
        controllers: crate::controller_kinds(&controllers)?,
        speeds_hz,
    };
    req.check().map_err(|e| input_error(e, "Request"))?;
    let row = py.allow_threads(|| run(text, name, &o, &req))?;
    let d = PyDict::new(py);
    for (k, v) in row {
        match v {
            Cell::Float(f) => d.set_item(k, f)?,
            Cell::Int(i) => d.set_item(k, i)?,
            Cell::Bool(b) => d.set_item(k, b)?,
            Cell::Str(s) => d.set_item(k, s)?,
            Cell::None => d.set_item(k, py.None())?,
        }
    }
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(expand_path, m)?)?;
    m.add_function(wrap_pyfunction!(apply_overrides, m)?)?;
    m.add_function(wrap_pyfunction!(run_sample, m)?)?;
    Ok(())
}
