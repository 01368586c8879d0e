//! `rrt_control._native.compare`: the comparison of the CLI (`rrt-control compare`), with
//! some of the file's planners and any Python planners added, interruptible by Ctrl-C.
//!
//! The comparison runs on a thread of its own with the GIL released (its trials in parallel
//! on rayon's pool, as in the CLI); the calling thread wakes every few milliseconds to let
//! Python look at its signals (`Python::check_signals`: Python's own SIGINT handler only sets
//! a flag for the main thread). On `KeyboardInterrupt` a stop is requested
//! ([`rrt_control::cancel`]): trials not started are skipped, the comparison returns before
//! it swaps its report in (the previous report stays whole), and the exception is raised.
//! A Python planner's exception ends the comparison the same way and is raised as it was
//! raised, traceback included.

use std::path::PathBuf;
use std::time::Duration;

use planners::Registry;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rrt_control::compare::{CompareOptions, compare as run_compare};

use crate::errors::{ProblemError, no_panic_anyhow, spec_error, to_py};
use crate::problem::{Problem, planner_name, settings_table};
use crate::python_planner::{ErrorSlot, PyPlannerPlugin};

/// How often the waiting thread lets Python handle its signals.
const SIGNAL_POLL: Duration = Duration::from_millis(5);

/// Run `work` on a new thread with the GIL released, handling Python's signals meanwhile:
/// `Err` is the exception a signal handler raised (the work was asked to stop and has
/// returned); `Ok` the work's own result.
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> anyhow::Result<T> + Send,
) -> PyResult<anyhow::Result<T>> {
    std::thread::scope(|scope| {
        let handle = scope.spawn(move || no_panic_anyhow(work));
        let mut signal: Option<PyErr> = None;
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(SIGNAL_POLL));
            if signal.is_none()
                && let Err(e) = py.check_signals()
            {
                rrt_control::cancel::request_stop();
                signal = Some(e);
            }
        }
        let result = handle.join().map_err(|_| {
            PyRuntimeError::new_err("internal error: the comparison thread panicked")
        })?;
        match signal {
            Some(e) => Err(e),
            None => Ok(result),
        }
    })
}

/// The comparison of `name_or_path` (see `rrt_control.compare`); returns the report folder.
#[pyfunction]
#[pyo3(signature = (name_or_path, out = None, trials = None, rrd = true, planners = None, extra_planners = Vec::new()))]
pub fn compare(
    py: Python<'_>,
    name_or_path: &str,
    out: Option<PathBuf>,
    trials: Option<u32>,
    rrd: bool,
    planners: Option<Vec<String>>,
    extra_planners: Vec<Bound<'_, PyAny>>,
) -> PyResult<String> {
    rrt_control::cancel::clear();
    let arg = name_or_path.to_string();
    let shipped = Registry::shipped();
    let mut def = py
        .detach(|| no_panic_anyhow(|| rrt_control::load(&arg, &shipped)))
        .map_err(|e| ProblemError::new_err(format!("{e:#}")))?;
    if let Some(names) = &planners {
        rrt_control::planner_selection::keep_planners(&mut def, names).map_err(spec_error)?;
    }
    // What a Python planner's start() receives: the problem as the file has it.
    let problem_obj = Py::new(py, Problem::new(def.clone()))?.into_any();
    let errors = ErrorSlot::new(true);
    let mut registry = Registry::shipped();
    for planner in &extra_planners {
        let name = planner_name(planner)?;
        let table = settings_table(planner, &name)?;
        let experiments: Option<Vec<String>> = match planner.getattr("experiments") {
            Ok(e) if !e.is_none() => Some(e.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "planner `{name}`: `experiments` must be a list of experiment names or None"
                ))
            })?),
            _ => None,
        };
        rrt_control::planner_selection::add_planner(&mut def, &name, table, experiments.as_deref())
            .map_err(spec_error)?;
        registry
            .register(PyPlannerPlugin::new(
                &name,
                planner.clone().unbind(),
                problem_obj.clone_ref(py),
                errors.clone(),
            ))
            .map_err(|e| ProblemError::new_err(format!("planner `{name}`: {e}")))?;
    }
    rrt_control::roster::check_all(&def, &registry).map_err(spec_error)?;
    let out_dir = out.unwrap_or_else(|| PathBuf::from("reports").join(&def.name));
    let options = CompareOptions {
        out_dir: out_dir.clone(),
        trials,
        rrd,
        progress: false,
        command: format!("rrt_control.compare({name_or_path:?})"),
        budget: rrt_control::budget::Budget::default(),
    };
    let outcome = run_interruptible(py, || run_compare(&def, &registry, &options));
    rrt_control::cancel::clear();
    let outcome = outcome?;
    if let Some(e) = errors.take() {
        return Err(e);
    }
    let outcome = outcome.map_err(to_py)?;
    Ok(outcome.out_dir.display().to_string())
}
