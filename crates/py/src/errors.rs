//! Rust errors and panics as Python exceptions: a bad problem file (or planner table) is a
//! `ProblemError` (a `ValueError`) with the CLI's message (file, key, reason); any other
//! failure of the library a `RuntimeError` with its chain of causes; a panic never crosses
//! into Python as an abort.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    rrt_control,
    ProblemError,
    PyValueError,
    "A problem file, or a planner table, that does not load: the message names the file, the key and the reason, as the CLI's does."
);

/// Whether `e` (or a cause of it) is a problem-file error.
fn is_problem_error(e: &anyhow::Error) -> bool {
    e.chain()
        .any(|c| c.downcast_ref::<ocp::SpecError>().is_some())
}

/// `e` as a Python exception: `ProblemError` for a bad file, else `RuntimeError`.
pub fn to_py(e: anyhow::Error) -> PyErr {
    let message = format!("{e:#}");
    if is_problem_error(&e) {
        ProblemError::new_err(message)
    } else {
        PyRuntimeError::new_err(message)
    }
}

/// A problem-file error as `ProblemError`.
pub fn spec_error(e: ocp::SpecError) -> PyErr {
    ProblemError::new_err(e.to_string())
}

/// Run `f`, turning a panic into a `RuntimeError` naming it an internal error.
pub fn no_panic<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in rrt_control (please report it): {what}"
            )))
        }
    }
}

/// Run `f`, turning a panic into an `anyhow` error (for work done with the GIL released).
pub fn no_panic_anyhow<T>(f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(anyhow::anyhow!(
                "internal error in rrt_control (please report it): {what}"
            ))
        }
    }
}
