//! `rrt_control.Tree`: the search tree a Python planner grows (state, control, accumulated
//! cost and parent of every node, in insertion order), copied into the framework's own tree
//! after every step so it rebuilds paths, records the tree and reports it like a built-in
//! planner's.

use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;

use crate::convert::{floats, int_vector, matrix, vector};

/// A search tree rooted at `x0` (cost 0). Nodes are only ever added: a parent always
/// precedes its children, and index 0 is the root.
///
/// `add(parent, state, control, cost)` appends a node and returns its index;
/// `state(i)`, `control(i)`, `cost(i)`, `parent(i)` read one back; `nearest(x)` is the node
/// nearest x (Euclidean, on the state); `states`, `controls`, `costs`, `parents` are the
/// whole tree as arrays (`parents[0] == -1`).
#[pyclass(module = "rrt_control")]
pub struct Tree {
    pub(crate) nx: usize,
    /// Controls per node, fixed by the first `add` (`None` until then).
    pub(crate) nu: Option<usize>,
    pub(crate) states: Vec<f64>,
    pub(crate) controls: Vec<f64>,
    pub(crate) costs: Vec<f64>,
    pub(crate) parents: Vec<i64>,
}

impl Tree {
    pub(crate) fn len(&self) -> usize {
        self.costs.len()
    }

    fn check_index(&self, i: isize) -> PyResult<usize> {
        let n = self.len();
        let j = if i < 0 { i + n as isize } else { i };
        if j < 0 || j as usize >= n {
            return Err(PyIndexError::new_err(format!(
                "node {i} is not in the tree of {n} nodes"
            )));
        }
        Ok(j as usize)
    }

    /// The state of node `i` (in range).
    pub(crate) fn state_slice(&self, i: usize) -> &[f64] {
        &self.states[i * self.nx..(i + 1) * self.nx]
    }

    /// The control of node `i` (in range; zeros for the root).
    pub(crate) fn control_vec(&self, i: usize) -> Vec<f64> {
        match self.nu {
            Some(nu) if i > 0 => self.controls[(i - 1) * nu..i * nu].to_vec(),
            Some(nu) => vec![0.0; nu],
            None => Vec::new(),
        }
    }
}

#[pymethods]
impl Tree {
    /// A tree holding the root `x0` only (cost 0).
    #[new]
    fn new(x0: &Bound<'_, PyAny>) -> PyResult<Self> {
        let x0 = floats(x0, "x0")?;
        if x0.is_empty() || x0.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(
                "x0: must be a non-empty vector of finite numbers",
            ));
        }
        Ok(Self {
            nx: x0.len(),
            nu: None,
            states: x0,
            controls: Vec::new(),
            costs: vec![0.0],
            parents: vec![-1],
        })
    }

    fn __len__(&self) -> usize {
        self.len()
    }

    fn __repr__(&self) -> String {
        format!("Tree({} nodes, {} states)", self.len(), self.nx)
    }

    /// Append a child of `parent` reached with `control`, at accumulated cost `cost`;
    /// returns its index.
    fn add(
        &mut self,
        parent: isize,
        state: &Bound<'_, PyAny>,
        control: &Bound<'_, PyAny>,
        cost: f64,
    ) -> PyResult<usize> {
        let parent = self.check_index(parent)?;
        let x = floats(state, "state")?;
        if x.len() != self.nx {
            return Err(PyValueError::new_err(format!(
                "state: must have {} entries (the root's), got {}",
                self.nx,
                x.len()
            )));
        }
        let u = floats(control, "control")?;
        match self.nu {
            Some(nu) if nu != u.len() => {
                return Err(PyValueError::new_err(format!(
                    "control: must have {nu} entries (as the first one added), got {}",
                    u.len()
                )));
            }
            _ if u.is_empty() => {
                return Err(PyValueError::new_err("control: must not be empty"));
            }
            _ => {}
        }
        if !cost.is_finite() || x.iter().chain(&u).any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(
                "state, control and cost must be finite numbers",
            ));
        }
        self.nu = Some(u.len());
        self.states.extend_from_slice(&x);
        self.controls.extend_from_slice(&u);
        self.costs.push(cost);
        self.parents.push(parent as i64);
        Ok(self.len() - 1)
    }

    /// The state of node `i`.
    fn state<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyAny>> {
        let i = self.check_index(i)?;
        vector(py, self.state_slice(i))
    }

    /// The control that reached node `i` (zeros for the root, empty before the first add).
    fn control<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyAny>> {
        let i = self.check_index(i)?;
        vector(py, &self.control_vec(i))
    }

    /// The accumulated cost of node `i`.
    fn cost(&self, i: isize) -> PyResult<f64> {
        Ok(self.costs[self.check_index(i)?])
    }

    /// The parent of node `i` (-1 for the root).
    fn parent(&self, i: isize) -> PyResult<i64> {
        Ok(self.parents[self.check_index(i)?])
    }

    /// The node nearest `x` (Euclidean distance on the state; a linear scan).
    fn nearest(&self, x: &Bound<'_, PyAny>) -> PyResult<usize> {
        let x = floats(x, "x")?;
        if x.len() != self.nx {
            return Err(PyValueError::new_err(format!(
                "x: must have {} entries, got {}",
                self.nx,
                x.len()
            )));
        }
        let mut best = (f64::INFINITY, 0);
        for (i, s) in self.states.chunks_exact(self.nx).enumerate() {
            let d: f64 = s.iter().zip(&x).map(|(a, b)| (a - b) * (a - b)).sum();
            if d < best.0 {
                best = (d, i);
            }
        }
        Ok(best.1)
    }

    /// Every node's state, shape (len, nx).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix(py, &self.states, self.nx)
    }

    /// Every node's control, shape (len, nu) (the root's row is zeros).
    #[getter]
    fn controls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let nu = self.nu.unwrap_or(0);
        let mut flat = vec![0.0; nu];
        flat.extend_from_slice(&self.controls);
        matrix(py, &flat, nu)
    }

    /// Every node's accumulated cost, shape (len,).
    #[getter]
    fn costs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        vector(py, &self.costs)
    }

    /// Every node's parent, shape (len,), int64, -1 for the root.
    #[getter]
    fn parents<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        int_vector(py, &self.parents)
    }
}
