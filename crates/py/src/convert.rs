//! numpy arrays in and out: every vector and matrix is float64; a vector read from Python is
//! checked against the length it must have, with the argument named in the error.
//!
//! Through numpy's own functions (`numpy.frombuffer` over a `bytearray`: one copy, a writable
//! array), not the `numpy` crate: that crate turns on the `default` features of
//! `num-complex` and `num-integer`, which Rerun's `arrow` also depends on, so the extension
//! would build its own copy of Rerun instead of reusing the CLI's.

use nalgebra::SVector;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyByteArray, PyFloat, PyList, PyTuple};

static FROMBUFFER: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

fn from_bytes<'py>(
    py: Python<'py>,
    bytes: &[u8],
    dtype: &str,
    shape: Option<(usize, usize)>,
) -> PyResult<Bound<'py, PyAny>> {
    let frombuffer = FROMBUFFER.import(py, "numpy", "frombuffer")?;
    let a = frombuffer.call1((PyByteArray::new(py, bytes), dtype))?;
    match shape {
        Some((r, c)) => a.call_method1("reshape", ((r, c),)),
        None => Ok(a),
    }
}

fn le_bytes<T: Copy, const W: usize>(values: &[T], to: impl Fn(T) -> [u8; W]) -> Vec<u8> {
    values.iter().flat_map(|&v| to(v)).collect()
}

/// A 1-D float64 array of `values`.
pub fn vector<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    from_bytes(py, &le_bytes(values, f64::to_le_bytes), "<f8", None)
}

/// A 1-D int64 array of `values`.
pub fn int_vector<'py>(py: Python<'py>, values: &[i64]) -> PyResult<Bound<'py, PyAny>> {
    from_bytes(py, &le_bytes(values, i64::to_le_bytes), "<i8", None)
}

/// An (n, width) float64 array of the rows of `flat` (n = flat.len() / width).
pub fn matrix<'py>(py: Python<'py>, flat: &[f64], width: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = flat.len().checked_div(width).unwrap_or(0);
    from_bytes(
        py,
        &le_bytes(flat, f64::to_le_bytes),
        "<f8",
        Some((rows, width)),
    )
}

/// An (n, N) float64 array of fixed-size vectors.
pub fn svectors<'py, const N: usize>(
    py: Python<'py>,
    v: &[SVector<f64, N>],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    matrix(py, &flat, N)
}

/// A 1-D float64 array of the entries of a fixed-size vector.
pub fn svector_out<'py, const N: usize>(
    py: Python<'py>,
    x: &SVector<f64, N>,
) -> PyResult<Bound<'py, PyAny>> {
    vector(py, x.as_slice())
}

/// The values of `obj` (a 1-D array, list or tuple of numbers) as float64, `what` naming it
/// in errors.
pub fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    // Lists and tuples of Python floats: no numpy round trip.
    if (obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>())
        && let Ok(v) = obj.extract::<Vec<f64>>()
    {
        return Ok(v);
    }
    if obj.is_instance_of::<PyFloat>() {
        return Err(PyValueError::new_err(format!(
            "{what}: must be a vector (1-D), got a number"
        )));
    }
    let py = obj.py();
    let asarray = ASARRAY.import(py, "numpy", "asarray")?;
    let a = asarray
        .call1((obj, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let ndim: usize = a.getattr("ndim")?.extract()?;
    if ndim != 1 {
        let shape = a.getattr("shape")?.repr()?.to_string();
        return Err(PyValueError::new_err(format!(
            "{what}: must be a vector (1-D), got an array of shape {shape}"
        )));
    }
    a.call_method0("tolist")?.extract::<Vec<f64>>()
}

/// `obj` as an N-vector of finite numbers.
pub fn svector<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SVector<f64, N>> {
    let v = floats(obj, what)?;
    if v.len() != N {
        return Err(PyValueError::new_err(format!(
            "{what}: must have {N} entries, got {}",
            v.len()
        )));
    }
    if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}: every entry must be finite (got {bad})"
        )));
    }
    Ok(SVector::from_column_slice(&v))
}
