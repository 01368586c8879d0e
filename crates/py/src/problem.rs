//! `rrt_control.load` and `rrt_control.Problem`: a problem file, loaded and validated by the
//! library as the CLI loads it; one step of its integrator; its validity rule; a plan with any
//! of its planners (or a Python one); its references.

use std::any::Any;
use std::sync::{Arc, OnceLock};

use ocp::{Problem as TypedProblem, ProblemDefinition, System, with_problem};
use planners::{DynPlanner, PlannerEntry, Registry, Stepper};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rrt_control::experiment::{TrialSetup, record_polished, run_trial};
use rrt_control::references::{ReferenceRequest, Solvers, reference_rows};

use crate::convert::{svector, vector};
use crate::errors::{ProblemError, no_panic, no_panic_anyhow, spec_error, to_py};
use crate::plan::Plan;
use crate::python_planner::{ErrorSlot, PyPlanner};

/// Load a problem: `name_or_path` is a file name in problems/ (`"oscillator"`) or a path.
/// A file that does not load raises `ProblemError` with the CLI's message (file, key, reason).
#[pyfunction]
pub fn load(py: Python<'_>, name_or_path: &str) -> PyResult<Problem> {
    let arg = name_or_path.to_string();
    let def = py
        .detach(move || no_panic_anyhow(|| rrt_control::load(&arg, &Registry::shipped())))
        .map_err(|e| ProblemError::new_err(format!("{e:#}")))?;
    Ok(Problem::new(def))
}

/// A loaded problem file (see the module docs of `rrt_control`).
#[pyclass(module = "rrt_control", frozen)]
pub struct Problem {
    pub(crate) def: Arc<ProblemDefinition>,
    /// The stepper of the typed problem (a `Stepper<NX, NU, S>`), built at first use.
    stepper: OnceLock<Box<dyn Any + Send + Sync>>,
}

impl Problem {
    pub(crate) fn new(def: ProblemDefinition) -> Self {
        Self {
            def: Arc::new(def),
            stepper: OnceLock::new(),
        }
    }

    fn stepper<const NX: usize, const NU: usize, S: System<NX, NU> + 'static>(
        &self,
        p: &TypedProblem<NX, NU, S>,
    ) -> PyResult<&Stepper<NX, NU, S>> {
        if self.stepper.get().is_none() {
            let s = Stepper::new(p).map_err(|e| PyValueError::new_err(e.to_string()))?;
            let _ = self.stepper.set(Box::new(s));
        }
        self.stepper
            .get()
            .and_then(|b| b.downcast_ref::<Stepper<NX, NU, S>>())
            .ok_or_else(|| PyTypeError::new_err("internal error: stepper of another problem type"))
    }
}

/// The termination keys of a Python planner's `settings` dict as a planner table.
pub fn settings_table(planner: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    table.insert(
        "algorithm".into(),
        toml::Value::String(crate::python_planner::algorithm_name(name)),
    );
    let Ok(settings) = planner.getattr("settings") else {
        return Ok(table);
    };
    if settings.is_none() {
        return Ok(table);
    }
    let dict = settings.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!("planner `{name}`: `settings` must be a dict"))
    })?;
    for (k, v) in dict.iter() {
        let key: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!("planner `{name}`: settings keys must be strings"))
        })?;
        let value = if let Ok(b) = v.cast::<pyo3::types::PyBool>() {
            toml::Value::Boolean(b.is_true())
        } else if let Ok(i) = v.extract::<i64>() {
            toml::Value::Integer(i)
        } else if let Ok(f) = v.extract::<f64>() {
            toml::Value::Float(f)
        } else if let Ok(s) = v.extract::<String>() {
            toml::Value::String(s)
        } else {
            return Err(PyTypeError::new_err(format!(
                "planner `{name}`: settings[{key:?}] must be a bool, int, float or str"
            )));
        };
        table.insert(key, value);
    }
    Ok(table)
}

/// A Python planner's `name`, checked.
pub fn planner_name(planner: &Bound<'_, PyAny>) -> PyResult<String> {
    let name: String = planner
        .getattr("name")
        .and_then(|n| n.extract())
        .map_err(|_| PyTypeError::new_err("a planner must have a `name` (a str)"))?;
    if !rrt_control::planner_selection::is_planner_name(&name) {
        return Err(PyValueError::new_err(format!(
            "planner name {name:?}: 1 to 64 letters, digits, `-`, `_` or `.`"
        )));
    }
    Ok(name)
}

/// What `plan` runs: a planner of the file or a Python one.
enum Chosen {
    File(String),
    Python(String, Py<PyAny>),
}

#[pymethods]
impl Problem {
    /// The problem's name.
    #[getter]
    fn name(&self) -> &str {
        &self.def.name
    }

    /// The file it was read from.
    #[getter]
    fn file(&self) -> String {
        self.def.file.display().to_string()
    }

    /// The state coordinates' names.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.def
            .problem
            .state_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// The controls' names (`u` for one control, else `u1`, `u2`, ...).
    #[getter]
    fn control_names(&self) -> Vec<String> {
        match self.def.problem.control_dim() {
            1 => vec!["u".into()],
            n => (1..=n).map(|i| format!("u{i}")).collect(),
        }
    }

    /// The step dt (s).
    #[getter]
    fn dt(&self) -> f64 {
        with_problem!(&self.def.problem, p => p.dt)
    }

    /// The longest horizon t_max (s); max_iter = floor(t_max / dt).
    #[getter]
    fn t_max(&self) -> f64 {
        with_problem!(&self.def.problem, p => p.t_max)
    }

    /// The start state.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => vector(py, p.x0.as_slice()))
    }

    /// The goal state.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => vector(py, p.goal.as_slice()))
    }

    /// The goal ball's radius.
    #[getter]
    fn goal_tol(&self) -> f64 {
        with_problem!(&self.def.problem, p => p.goal_tol)
    }

    /// The state box's lower corner.
    #[getter]
    fn state_min<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => vector(py, p.state_box.min.as_slice()))
    }

    /// The state box's upper corner.
    #[getter]
    fn state_max<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => vector(py, p.state_box.max.as_slice()))
    }

    /// The control box's lower corner.
    #[getter]
    fn u_min<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => vector(py, p.control_box.min.as_slice()))
    }

    /// The control box's upper corner.
    #[getter]
    fn u_max<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => vector(py, p.control_box.max.as_slice()))
    }

    /// The names of the file's planners (`[planners.NAME]`), in order.
    #[getter]
    fn planners(&self) -> Vec<String> {
        self.def.spec.planners.keys().cloned().collect()
    }

    /// The names of the file's experiments, in order.
    #[getter]
    fn experiments(&self) -> Vec<String> {
        self.def.spec.experiments.keys().cloned().collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem({:?}, file {:?})",
            self.def.name,
            self.def.file.display().to_string()
        )
    }

    /// One step of dt from `x` under the constant control `u`, with the file's integrator.
    /// Raises ValueError when the integration fails.
    fn propagate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        with_problem!(&self.def.problem, p => {
            let stepper = self.stepper(p)?;
            let (xn, _) = stepper
                .propagator()
                .step(&svector(x, "x")?, 0.0, &svector(u, "u")?)
                .map_err(|e| PyValueError::new_err(format!("the integration failed: {e:?}")))?;
            vector(py, xn.as_slice())
        })
    }

    /// One tree edge as the built-in planners take it: (x_next, cost + the step's running
    /// cost) from (x, cost) under `u`, or None when the child is discarded (the integration
    /// failed, x_next left the state box, or a checked state of the step collides).
    #[pyo3(signature = (x, u, cost = 0.0))]
    fn extend<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        cost: f64,
    ) -> PyResult<Option<(Bound<'py, PyAny>, f64)>> {
        with_problem!(&self.def.problem, p => {
            let stepper = self.stepper(p)?;
            match stepper.step(&svector(x, "x")?, cost, &svector(u, "u")?) {
                Ok((xn, s)) => Ok(Some((vector(py, xn.as_slice())?, s))),
                Err(_) => Ok(None),
            }
        })
    }

    /// Whether `x` is a valid state: inside the state box and outside every obstacle.
    fn is_valid(&self, x: &Bound<'_, PyAny>) -> PyResult<bool> {
        with_problem!(&self.def.problem, p => {
            let x = svector(x, "x")?;
            Ok(p.state_box.contains(&x) && !p.obstacles.collides(&x))
        })
    }

    /// Plan once with `planner` (a name of `planners`, or an `rrt_control.Planner`), seeded
    /// with `seed`: the numbers of `rrt-control run --planner NAME --seed SEED`.
    /// `iterations` replaces the planner's max_iter, `x0` the start.
    #[pyo3(signature = (planner, seed = 0, iterations = None, x0 = None))]
    fn plan(
        slf: &Bound<'_, Self>,
        planner: &Bound<'_, PyAny>,
        seed: u64,
        iterations: Option<usize>,
        x0: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Plan> {
        let py = slf.py();
        let this = slf.get();
        let def = this.def.clone();
        let chosen = if let Ok(name) = planner.extract::<String>() {
            Chosen::File(name)
        } else {
            Chosen::Python(planner_name(planner)?, planner.clone().unbind())
        };
        let table = match &chosen {
            Chosen::File(name) => def.spec.planners.get(name).cloned().ok_or_else(|| {
                PyValueError::new_err(format!(
                    "no planner `{name}` in {} (known: {})",
                    def.file.display(),
                    def.spec
                        .planners
                        .keys()
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?,
            Chosen::Python(name, obj) => settings_table(obj.bind(py), name)?,
        };
        let name = match &chosen {
            Chosen::File(n) | Chosen::Python(n, _) => n.clone(),
        };
        let max_iter = with_problem!(&def.problem, p => p.max_iter());
        let mut entry = PlannerEntry::parse(&table, max_iter)
            .map_err(|e| spec_error(rrt_control::roster::settings_error(&def.file, &name, e)))?;
        if matches!(chosen, Chosen::Python(..)) {
            // A Python planner has no settings of its own beyond the common keys.
            planners::registry::deserialize_settings::<crate::python_planner::NoSettings>(
                &entry.settings,
            )
            .map_err(|e| spec_error(rrt_control::roster::settings_error(&def.file, &name, e)))?;
        }
        if let Some(n) = iterations {
            if n == 0 || n > planners::executor::MAX_ITERATIONS {
                return Err(PyValueError::new_err(format!(
                    "iterations: must be in 1..={} (got {n})",
                    planners::executor::MAX_ITERATIONS
                )));
            }
            entry.termination.max_iter = n;
        }
        let errors = ErrorSlot::new(false);
        let problem_obj = slf.clone().into_any().unbind();
        with_problem!(&def.problem, p => {
            let start = match x0 {
                Some(x) => {
                    let x = svector(x, "x0")?;
                    if !p.state_box.contains(&x) || p.obstacles.collides(&x) {
                        return Err(PyValueError::new_err(format!(
                            "x0 = {:?} is not a valid state (outside the state box or inside an obstacle)",
                            x.as_slice()
                        )));
                    }
                    x
                }
                None => p.x0,
            };
            let built: Box<dyn DynPlanner<_, _>> = match &chosen {
                Chosen::File(_) => Registry::shipped()
                    .build(&entry, &def.problem)
                    .map_err(|e| spec_error(rrt_control::roster::settings_error(&def.file, &name, e)))?
                    .downcast()
                    .ok_or_else(|| PyTypeError::new_err("internal error: planner of another problem type"))?,
                Chosen::Python(_, obj) => Box::new(PyPlanner::new(
                    obj.clone_ref(py),
                    problem_obj.clone_ref(py),
                    p,
                    errors.clone(),
                )),
            };
            let setup = TrialSetup { trial: 0, seed, start };
            let termination = entry.termination;
            let polish = entry.polish;
            let (result, record) = py.detach(|| {
                no_panic_anyhow(|| {
                    let (result, seconds) = run_trial(built.as_ref(), &termination, &setup);
                    let rec = record_polished(p, "run", &name, polish, &setup, &result, seconds);
                    Ok((result, rec))
                })
            })
            .map_err(to_py)?;
            if let Some(e) = errors.take() {
                return Err(e);
            }
            no_panic(|| Plan::new(py, &result, &record, p.dt))
        })
    }

    /// The optimal references at `horizon` (s) and/or the best horizon, as the rows of
    /// `rrt-control reference --json` (solver, status, steps, horizon, cost, lower_bound,
    /// max_abs_control, solve_seconds) plus each trajectory (`times`, `states`, `controls`
    /// arrays, None when the solver gives none). `terminal`: "exact" (x(T) = goal, the CLI's
    /// default) or "ball" (the goal ball); `solver`: "pmp", "qp", "scp" or "all".
    #[pyo3(signature = (horizon = None, terminal = "exact", solver = "all", best_horizon = false))]
    fn reference<'py>(
        &self,
        py: Python<'py>,
        horizon: Option<f64>,
        terminal: &str,
        solver: &str,
        best_horizon: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        let ball = match terminal {
            "exact" => false,
            "ball" => true,
            other => {
                return Err(PyValueError::new_err(format!(
                    "terminal: \"exact\" or \"ball\" (got {other:?})"
                )));
            }
        };
        let solvers = Solvers::from_name(solver).ok_or_else(|| {
            PyValueError::new_err(format!(
                "solver: \"pmp\", \"qp\", \"scp\" or \"all\" (got {solver:?})"
            ))
        })?;
        if horizon.is_none() && !best_horizon {
            return Err(PyValueError::new_err(
                "give a horizon (s), or best_horizon=True",
            ));
        }
        let request = ReferenceRequest {
            horizon,
            ball,
            solvers,
            best_horizon,
        };
        let def = self.def.clone();
        let rows = py
            .detach(|| {
                no_panic_anyhow(
                    || with_problem!(&def.problem, p => reference_rows(&def, p, &request)),
                )
            })
            .map_err(to_py)?;
        let nx = self.def.problem.state_names().len();
        let nu = self.def.problem.control_dim();
        let list = PyList::empty(py);
        for r in &rows {
            let d = crate::plan::json_to_py(py, r)?;
            let t = r.trajectory.as_ref();
            let flat = |rows: &[Vec<f64>]| rows.iter().flatten().copied().collect::<Vec<f64>>();
            d.set_item("times", t.map(|t| vector(py, &t.times)).transpose()?)?;
            d.set_item(
                "states",
                t.map(|t| crate::convert::matrix(py, &flat(&t.states), nx))
                    .transpose()?,
            )?;
            d.set_item(
                "controls",
                t.map(|t| crate::convert::matrix(py, &flat(&t.controls), nu))
                    .transpose()?,
            )?;
            list.append(d)?;
        }
        Ok(list)
    }
}
