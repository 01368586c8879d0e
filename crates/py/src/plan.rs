//! `rrt_control.Plan`: one plan's outcome (the numbers of `rrt-control run --json`) with the
//! best path and the whole tree as numpy arrays.

use planners::PlanResult;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{int_vector, svectors, vector};
use rrt_control::experiment::TrialRecord;

/// The outcome of `Problem.plan`: the best path (`path_states` (N+1, nx), `path_controls`
/// (N, nu), `path_times` (N+1,)), the tree (`tree_states` (n, nx), `tree_controls` (n, nu),
/// the root's row zeros, `tree_parents` (n,) int64 with -1 for the root, `tree_costs` (n,)),
/// the anytime curve (`anytime`: a dict of arrays `iterations`, `seconds`, `costs`, one
/// entry per improvement) and the record `rrt-control run --json` prints (`record`).
#[pyclass(module = "rrt_control", frozen, get_all)]
pub struct Plan {
    /// The planner's name.
    pub planner: String,
    /// The seed.
    pub seed: u64,
    /// Whether a path reached the goal ball.
    pub solved: bool,
    /// The best path's cost (None without a path).
    pub cost: Option<f64>,
    /// The best path's steps N (None without a path).
    pub steps: Option<usize>,
    /// Iterations run.
    pub iterations: usize,
    /// 1-based iteration of the first solution.
    pub first_iteration: Option<usize>,
    /// Cost of the first solution.
    pub first_cost: Option<f64>,
    /// Why the plan stopped (`max-iterations`, `first-solution`, ...).
    pub stop_reason: String,
    /// Wall time of the plan (s).
    pub seconds: f64,
    /// x_0..x_N of the best path, shape (N+1, nx) (0 rows without a path).
    pub path_states: Py<PyAny>,
    /// u_0..u_{N-1}, shape (N, nu).
    pub path_controls: Py<PyAny>,
    /// k dt for k = 0..N, shape (N+1,).
    pub path_times: Py<PyAny>,
    /// Every node's state, shape (n, nx).
    pub tree_states: Py<PyAny>,
    /// Every node's parent, shape (n,), int64, -1 for the root.
    pub tree_parents: Py<PyAny>,
    /// The control that reached each node, shape (n, nu) (zeros for the root).
    pub tree_controls: Py<PyAny>,
    /// Every node's accumulated cost, shape (n,).
    pub tree_costs: Py<PyAny>,
    /// The anytime curve: `iterations` (int64), `seconds`, `costs`, one entry per improvement.
    pub anytime: Py<PyDict>,
    /// The polished path's figures (`solver`, `status`, `cost`, `raw_cost`, `accepted`,
    /// `rejected_because`), for a planner with `polish = true`; else None.
    pub polished: Option<Py<PyAny>>,
    /// The record of `rrt-control run --json` (experiment "run", trial 0).
    pub record: Py<PyAny>,
}

#[pymethods]
impl Plan {
    fn __repr__(&self) -> String {
        match (self.cost, self.steps) {
            (Some(c), Some(n)) => format!(
                "Plan({}, seed {}: J = {c:.4} in {n} steps, {} iterations)",
                self.planner, self.seed, self.iterations
            ),
            _ => format!(
                "Plan({}, seed {}: no path in {} iterations)",
                self.planner, self.seed, self.iterations
            ),
        }
    }
}

/// A JSON-serialisable value as the Python object `json.loads` makes of it.
pub fn json_to_py<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

impl Plan {
    /// The plan of `result` (its record `record`, step `dt`).
    pub fn new<const NX: usize, const NU: usize>(
        py: Python<'_>,
        result: &PlanResult<NX, NU>,
        record: &TrialRecord,
        dt: f64,
    ) -> PyResult<Self> {
        let best = result.best.as_ref();
        let nodes = result.tree.nodes();
        let (path_states, path_controls, n) = match best {
            Some(b) => (
                svectors(py, &b.states)?,
                svectors(py, &b.controls)?,
                b.states.len(),
            ),
            None => (svectors::<NX>(py, &[])?, svectors::<NU>(py, &[])?, 0),
        };
        let anytime = PyDict::new(py);
        anytime.set_item(
            "iterations",
            int_vector(
                py,
                &result
                    .history
                    .iter()
                    .map(|h| h.iteration as i64)
                    .collect::<Vec<_>>(),
            )?,
        )?;
        anytime.set_item(
            "seconds",
            vector(
                py,
                &result.history.iter().map(|h| h.seconds).collect::<Vec<_>>(),
            )?,
        )?;
        anytime.set_item(
            "costs",
            vector(
                py,
                &result.history.iter().map(|h| h.cost).collect::<Vec<_>>(),
            )?,
        )?;
        let xs: Vec<_> = nodes.iter().map(|n| n.x).collect();
        let us: Vec<_> = nodes.iter().map(|n| n.control).collect();
        let rec = json_to_py(py, record)?;
        // The record as `run --json` prints it: `stop_reason` by name.
        rec.set_item(
            "stop_reason",
            rrt_control::compare::stop_reason_name(result.stop_reason),
        )?;
        let polished = match &record.polished {
            Some(p) => {
                let d = json_to_py(py, p)?;
                Some(d.unbind())
            }
            None => None,
        };
        Ok(Self {
            planner: record.planner.clone(),
            seed: record.seed,
            solved: best.is_some(),
            cost: best.map(|b| b.cost),
            steps: best.map(|b| b.steps),
            iterations: result.iterations,
            first_iteration: result.first.as_ref().map(|f| f.iteration),
            first_cost: result.first.as_ref().map(|f| f.cost),
            stop_reason: rrt_control::compare::stop_reason_name(result.stop_reason).into(),
            seconds: record.seconds,
            path_states: path_states.unbind(),
            path_controls: path_controls.unbind(),
            path_times: vector(py, &(0..n).map(|k| k as f64 * dt).collect::<Vec<_>>())?.unbind(),
            tree_states: svectors(py, &xs)?.unbind(),
            tree_parents: int_vector(
                py,
                &nodes
                    .iter()
                    .map(|n| n.parent().map_or(-1, |p| p as i64))
                    .collect::<Vec<_>>(),
            )?
            .unbind(),
            tree_controls: svectors(py, &us)?.unbind(),
            tree_costs: vector(py, &nodes.iter().map(|n| n.cost).collect::<Vec<_>>())?.unbind(),
            anytime: anytime.unbind(),
            polished,
            record: rec.unbind(),
        })
    }
}
