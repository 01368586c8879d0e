//! A planner written in Python, run by the framework's executor like a built-in one.
//!
//! The Python object has a `name`, `start(problem, x0) -> search` and
//! `step(search, rng) -> None | ("improved", node) | "exhausted"`; the search is an
//! `rrt_control.Tree` or any object whose `tree` attribute is one. [`PyPlannerPlugin`]
//! registers it (algorithm `python:<name>`) so the comparison builds it for the problem's
//! dimensions; [`PyPlanner`] implements [`Planner`]: each step takes the GIL, calls `step`
//! with a `numpy.random.Generator` seeded from the trial's own random stream, copies the nodes
//! the step added into the framework's tree (reporting each to the observer, so the recording
//! draws them) and turns the answer into a [`Step`].
//!
//! An exception raised by the planner (or a malformed answer) ends the trial; the first one
//! is kept in the [`ErrorSlot`] with its traceback, and, in a comparison, a stop is requested
//! ([`rrt_control::cancel`]) so no report is written; the caller raises it.

use std::sync::{Arc, Mutex};

use nalgebra::SVector;
use ocp::{Problem, System};
use planners::rand::RngCore;
use planners::{
    ChaCha8Rng, Counters, DynPlanner, Iteration, Observer, Outcome, PlanError, Planner,
    PlannerEvent, PlannerPlugin, Solution, Step, Termination,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

use crate::convert::vector;
use crate::tree::Tree;

/// The first exception a Python planner raised, kept for the caller to raise.
#[derive(Default)]
pub struct ErrorSlot {
    first: Mutex<Option<PyErr>>,
    /// Whether an error also stops the comparison running the planner.
    stop_comparison: bool,
}

impl ErrorSlot {
    /// A slot; `stop_comparison`: an error requests a stop of the running comparison.
    pub fn new(stop_comparison: bool) -> Arc<Self> {
        Arc::new(Self {
            first: Mutex::new(None),
            stop_comparison,
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<PyErr>> {
        self.first.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Keep `e` unless an earlier error is kept.
    pub fn put(&self, e: PyErr) {
        let mut first = self.lock();
        if first.is_none() {
            *first = Some(e);
        }
        if self.stop_comparison {
            rrt_control::cancel::request_stop();
        }
    }

    /// Whether an error is kept.
    pub fn is_set(&self) -> bool {
        self.lock().is_some()
    }

    /// The kept error, if any.
    pub fn take(&self) -> Option<PyErr> {
        self.lock().take()
    }
}

/// `[planners.NAME]` keys of a Python planner beyond the common ones: none.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoSettings {}

/// A Python planner as a registry plug-in (algorithm `python:<name>`).
pub struct PyPlannerPlugin {
    algorithm: String,
    planner: Py<PyAny>,
    problem: Py<PyAny>,
    errors: Arc<ErrorSlot>,
}

impl PyPlannerPlugin {
    /// The plug-in of `planner`; `problem` is the `rrt_control.Problem` its `start` receives.
    pub fn new(name: &str, planner: Py<PyAny>, problem: Py<PyAny>, errors: Arc<ErrorSlot>) -> Self {
        Self {
            algorithm: algorithm_name(name),
            planner,
            problem,
            errors,
        }
    }
}

/// The registry's algorithm name of the Python planner `name`.
pub fn algorithm_name(name: &str) -> String {
    format!("python:{name}")
}

impl PlannerPlugin for PyPlannerPlugin {
    type Settings = NoSettings;

    fn algorithm(&self) -> &str {
        &self.algorithm
    }

    fn build<const NX: usize, const NU: usize, S: System<NX, NU> + 'static>(
        &self,
        problem: &Problem<NX, NU, S>,
        _settings: &NoSettings,
    ) -> Result<Box<dyn DynPlanner<NX, NU>>, PlanError> {
        let (planner, problem_obj) =
            Python::attach(|py| (self.planner.clone_ref(py), self.problem.clone_ref(py)));
        Ok(Box::new(PyPlanner::<NX, NU> {
            planner,
            problem: problem_obj,
            goal: problem.goal,
            goal_tol: problem.goal_tol,
            errors: self.errors.clone(),
        }))
    }
}

/// A Python planner built for a problem of NX states and NU controls.
pub struct PyPlanner<const NX: usize, const NU: usize> {
    planner: Py<PyAny>,
    problem: Py<PyAny>,
    goal: SVector<f64, NX>,
    goal_tol: f64,
    errors: Arc<ErrorSlot>,
}

impl<const NX: usize, const NU: usize> PyPlanner<NX, NU> {
    /// The planner `planner` for `problem` (whose `rrt_control.Problem` is `problem_obj`).
    pub fn new<S: System<NX, NU>>(
        planner: Py<PyAny>,
        problem_obj: Py<PyAny>,
        problem: &Problem<NX, NU, S>,
        errors: Arc<ErrorSlot>,
    ) -> Self {
        Self {
            planner,
            problem: problem_obj,
            goal: problem.goal,
            goal_tol: problem.goal_tol,
            errors,
        }
    }
}

/// One run of a Python planner.
pub struct PySearch<const NX: usize, const NU: usize> {
    /// What `start` returned.
    search: Option<Py<PyAny>>,
    /// Its tree.
    tree_obj: Option<Py<Tree>>,
    /// The framework's copy of the tree, nodes `0..synced` of `tree_obj`.
    tree: planners::Tree<NX, NU>,
    /// The run's `numpy.random.Generator`, made at the first step.
    rng: Option<Py<PyAny>>,
    /// The run failed (its error is in the slot).
    failed: bool,
}

impl<const NX: usize, const NU: usize> PyPlanner<NX, NU> {
    fn start_py(&self, py: Python<'_>, x0: &SVector<f64, NX>) -> PyResult<(Py<PyAny>, Py<Tree>)> {
        let x = vector(py, x0.as_slice())?;
        let search = self
            .planner
            .bind(py)
            .call_method1("start", (self.problem.bind(py), x))?;
        let tree = match search.cast::<Tree>() {
            Ok(t) => t.clone(),
            Err(_) => {
                let attr = search.getattr("tree").map_err(|_| {
                    PyTypeError::new_err(
                        "start() must return an rrt_control.Tree, or an object whose `tree` \
                         attribute is one",
                    )
                })?;
                attr.cast_into::<Tree>().map_err(|_| {
                    PyTypeError::new_err(
                        "the `tree` attribute of the search is not an rrt_control.Tree",
                    )
                })?
            }
        };
        {
            let t = tree.borrow();
            if t.nx != NX || t.len() != 1 || t.state_slice(0) != x0.as_slice() {
                return Err(PyValueError::new_err(format!(
                    "start() must return a new tree rooted at x0 = {:?} (got {} nodes of {} \
                     states, root {:?})",
                    x0.as_slice(),
                    t.len(),
                    t.nx,
                    t.state_slice(0)
                )));
            }
        }
        Ok((search.unbind(), tree.unbind()))
    }

    /// Copy the nodes the step added into the framework's tree, reporting each.
    fn sync<O: Observer<NX, NU> + ?Sized>(
        search: &mut PySearch<NX, NU>,
        tree: &Tree,
        iteration: usize,
        observer: &mut O,
    ) -> PyResult<()> {
        if tree.len() > search.tree.len() && tree.nu != Some(NU) {
            return Err(PyValueError::new_err(format!(
                "the tree's controls have {} entries; the problem has {NU} controls",
                tree.nu.unwrap_or(0)
            )));
        }
        for i in search.tree.len()..tree.len() {
            let x = SVector::<f64, NX>::from_column_slice(tree.state_slice(i));
            let u = SVector::<f64, NU>::from_column_slice(&tree.control_vec(i));
            let parent = tree.parents[i] as usize;
            let index = search.tree.add_child(parent, x, tree.costs[i], u);
            observer.observe(&PlannerEvent::NodeAdded {
                iteration,
                index,
                node: search.tree.node(index),
                parent: search.tree.node(parent),
            });
        }
        Ok(())
    }

    /// The planner's answer as a step.
    fn answer(
        &self,
        answer: &Bound<'_, PyAny>,
        tree: &planners::Tree<NX, NU>,
        best_cost: f64,
    ) -> PyResult<Step> {
        if answer.is_none() {
            return Ok(Step::Continue);
        }
        if let Ok(s) = answer.cast::<PyString>()
            && s.to_str()? == "exhausted"
        {
            return Ok(Step::Exhausted);
        }
        let bad = || {
            PyValueError::new_err(format!(
                "step() must return None, (\"improved\", node) or \"exhausted\" (got {})",
                answer
                    .repr()
                    .map_or_else(|_| "?".to_string(), |r| r.to_string())
            ))
        };
        let t = answer.cast::<PyTuple>().map_err(|_| bad())?;
        if t.len() != 2 || t.get_item(0)?.extract::<String>().ok().as_deref() != Some("improved") {
            return Err(bad());
        }
        let node: usize = t.get_item(1)?.extract().map_err(|_| bad())?;
        if node >= tree.len() {
            return Err(PyValueError::new_err(format!(
                "step() returned (\"improved\", {node}) but the tree has {} nodes",
                tree.len()
            )));
        }
        let n = tree.node(node);
        if (n.x - self.goal).norm_squared() > self.goal_tol * self.goal_tol {
            return Err(PyValueError::new_err(format!(
                "step() returned (\"improved\", {node}) but node {node} at {:?} is not in the goal ball",
                n.x.as_slice()
            )));
        }
        if n.cost >= best_cost {
            return Err(PyValueError::new_err(format!(
                "step() returned (\"improved\", {node}) but its cost {} is not below the best so far, {best_cost}",
                n.cost
            )));
        }
        Ok(Step::Improved {
            node,
            connected_steps: 0,
        })
    }
}

impl<const NX: usize, const NU: usize> Planner<NX, NU> for PyPlanner<NX, NU> {
    type Search = PySearch<NX, NU>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        let mut search = PySearch {
            search: None,
            tree_obj: None,
            tree: planners::Tree::with_root(*x0, termination.node_capacity().min(1 << 16)),
            rng: None,
            failed: self.errors.is_set(),
        };
        if search.failed {
            return search;
        }
        Python::attach(|py| match self.start_py(py, x0) {
            Ok((s, t)) => {
                search.search = Some(s);
                search.tree_obj = Some(t);
            }
            Err(e) => {
                search.failed = true;
                self.errors.put(e);
            }
        });
        search
    }

    fn tree(search: &Self::Search) -> &planners::Tree<NX, NU> {
        &search.tree
    }

    fn step<O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut Self::Search,
        rng: &mut ChaCha8Rng,
        iteration: Iteration,
        observer: &mut O,
    ) -> Step {
        if search.failed || self.errors.is_set() || rrt_control::cancel::stop_requested() {
            return Step::Exhausted;
        }
        let seed = search.rng.is_none().then(|| rng.next_u64());
        let result = Python::attach(|py| -> PyResult<Step> {
            if let Some(seed) = seed {
                let g = py
                    .import("numpy.random")?
                    .call_method1("default_rng", (seed,))?;
                search.rng = Some(g.unbind());
            }
            let (Some(s), Some(t), Some(g)) = (&search.search, &search.tree_obj, &search.rng)
            else {
                return Ok(Step::Exhausted);
            };
            let answer = self
                .planner
                .bind(py)
                .call_method1("step", (s.bind(py), g.bind(py)))?;
            let t = t.clone_ref(py);
            let tree = t.bind(py).borrow();
            Self::sync(search, &tree, iteration.index, observer)?;
            self.answer(&answer, &search.tree, iteration.best_cost)
        });
        match result {
            Ok(step) => step,
            Err(e) => {
                search.failed = true;
                self.errors.put(e);
                Step::Exhausted
            }
        }
    }

    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        // Drop the Python objects with the GIL held.
        Python::attach(|_py| {
            drop(search.search);
            drop(search.tree_obj);
            drop(search.rng);
        });
        Outcome {
            tree: search.tree,
            best,
            counters: Counters::default(),
        }
    }
}
