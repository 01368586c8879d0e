//! `rrt_control._native`, the compiled half of the Python package `rrt_control` (the other
//! half, `python/rrt_control/__init__.py`, adds the `Planner` base class and `Comparison`).
//!
//! Everything is the Rust library's own code path: [`problem::load`] is `rrt_control::load`,
//! `Problem.plan` the trial of `rrt-control run`, `Problem.reference` the rows of
//! `rrt-control reference`, [`compare::compare`] the pipeline of `rrt-control compare` (with
//! Python planners registered as plug-ins, [`python_planner`]), so the numbers are the CLI's.
//! Long work runs with the GIL released; a panic becomes a `RuntimeError`.
//!
//! - [`convert`]: numpy arrays in and out;
//! - [`errors`]: `ProblemError`, Rust errors and panics as Python exceptions;
//! - [`problem`]: `load`, `Problem` (propagate, extend, is_valid, plan, reference);
//! - [`plan`](mod@plan): `Plan`;
//! - [`tree`]: `Tree`, the search tree of a Python planner;
//! - [`python_planner`]: a Python planner behind the framework's `Planner` trait;
//! - [`compare`]: the comparison, interruptible by Ctrl-C.

pub mod compare;
pub mod convert;
pub mod errors;
pub mod plan;
pub mod problem;
pub mod python_planner;
pub mod tree;

use pyo3::prelude::*;

/// The compiled module `rrt_control._native`.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The interpreter owns SIGINT (KeyboardInterrupt): the report folder must not install the
    // CLI's handler, which would exit the process.
    rrt_control::cancel::leave_signals_to_host();
    m.add("ProblemError", m.py().get_type::<errors::ProblemError>())?;
    m.add_class::<problem::Problem>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<tree::Tree>()?;
    m.add_function(wrap_pyfunction!(problem::load, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
