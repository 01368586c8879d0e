//! The Clarabel reference: the problem on the exact zero-order-hold discretisation.
//!
//! With A_d = e^{A dt}, B_d = ∫_0^dt e^{As} ds B (from [`ocp::integrator::ZeroOrderHold`]) and
//! the exact cost of a control held constant over a step, dt/2 Σ_i r_i u_i^2:
//!
//! minimise Σ_k dt/2 u_k^T diag(r) u_k  (+ rho N dt, a constant per N with a time weight rho)
//! subject to x_{k+1} = A_d x_k + B_d u_k, x_N = x_goal (zero cone) or
//! ||x_N - x_goal|| <= tol (second-order cone), u_min <= u_k <= u_max and, optionally,
//! state_min <= x_k <= state_max for k = 1..N (nonnegative cone) — the planner's own checks:
//! the tree discards a child whose state leaves the box, and the root is not checked.
//!
//! Two formulations ([`Formulation`]): condensed (the controls are the only variables, the
//! final state is x_N = A_d^N x_0 + Σ A_d^{N-1-k} B_d u_k) when no state box is imposed or
//! the screened box is inactive, sparse (controls and states, the dynamics as equality rows,
//! a banded KKT system) when the box is active. Works for any linear system via
//! [`ocp::System::linear_form`].
//!
//! With the time-energy cost J = ∫ (rho + 1/2 Σ r_i u_i^2) dt the time part rho N dt does not
//! depend on the controls: the program is the same, and [`QpSolution::cost`] adds the constant
//! ([`QpSolution::time_cost`]), so it compares with a planner's path cost of N steps.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::SVector;
use ocp::integrator::ZeroOrderHold;
use ocp::{Problem, System};
use serde::{Deserialize, Serialize};

use crate::error::ReferenceError;
use crate::status::Status;
use crate::terminal::Terminal;

/// Options of the QP reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QpOptions {
    /// Constrain every x_k (k = 1..N) to the problem's state box.
    pub state_box: bool,
}

impl Default for QpOptions {
    /// The planner's constraints: the state box is on.
    fn default() -> Self {
        Self { state_box: true }
    }
}

/// Clarabel's accuracy targets (gap and feasibility), tighter than its 1e-8 default.
pub const QP_TOLERANCE: f64 = 1e-9;

/// The QP reference's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QpSolution<const NX: usize, const NU: usize> {
    /// Outcome.
    pub status: Status,
    /// Clarabel's own status (of the last solve), verbatim.
    pub solver_status: String,
    /// How the QP was posed (see [`solve_qp`]).
    pub formulation: Formulation,
    /// Clarabel solves: 1, or 2 when the screened state box turned out active.
    pub solves: u32,
    /// Number of steps N.
    pub n_steps: usize,
    /// Step dt.
    pub dt: f64,
    /// Terminal condition.
    pub terminal: Terminal,
    /// Whether the state box was imposed.
    pub state_box: bool,
    /// J* = Σ dt/2 u_k^T diag(r) u_k + rho N dt of the returned controls, when solved.
    pub cost: Option<f64>,
    /// The time part of the cost, rho N dt (0 without a time weight): a constant per N.
    pub time_cost: f64,
    /// u_0..u_{N-1} (empty unless solved).
    pub controls: Vec<SVector<f64, NU>>,
    /// x_0..x_N (empty unless solved).
    pub states: Vec<SVector<f64, NX>>,
    /// max_k max_i |u_k,i| (0 unless solved).
    pub max_abs_control: f64,
    /// ||x_N - x_goal||, when solved.
    pub terminal_error: Option<f64>,
    /// max_k ||x_{k+1} - A_d x_k - B_d u_k||_∞, when solved.
    pub dynamics_residual: Option<f64>,
    /// Clarabel's solve time (setup and iterations, summed over the solves), seconds.
    pub solve_time: f64,
    /// Wall time including the assembly of the matrices, seconds.
    pub wall_time: f64,
    /// Interior-point iterations (summed over the solves).
    pub iterations: u32,
}

/// How the QP was posed to Clarabel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// Controls only (states eliminated through the dynamics): no state box; exact when the
    /// state box is off, or when its optimum turned out to satisfy the box.
    Condensed,
    /// Controls and states as variables, dynamics as equality rows: with the state box.
    Sparse,
}

/// The QP optimum over `n_steps` steps of the problem's dt.
///
/// With the state box on, the box is screened first: the condensed QP without it (small and
/// fast) is solved, and if its states satisfy the box to solver tolerance it is the optimum
/// of the full problem too (the optimum of a relaxation that is feasible is optimal); if it
/// is infeasible, so is the full problem. Otherwise the sparse QP with the box is solved.
pub fn solve_qp<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    options: QpOptions,
) -> Result<QpSolution<NX, NU>, ReferenceError> {
    let started = Instant::now();
    let data = QpData::new(problem, n_steps, terminal)?;
    let relaxed = run(&condensed_program(problem, &data, n_steps, terminal))?;
    let mut out = QpSolution::from_run(problem, &data, n_steps, terminal, options, &relaxed, |x| {
        let controls = unpack_controls::<NU>(x, n_steps, |k, i| k * NU + i);
        let states = rollout(problem, &data, &controls);
        (controls, states)
    });
    out.formulation = Formulation::Condensed;
    let box_holds = |sol: &QpSolution<NX, NU>| {
        let b = &problem.state_box;
        sol.states.iter().skip(1).all(|x| {
            (0..NX).all(|i| {
                x[i] <= b.max[i] + QP_TOLERANCE * (1.0 + b.max[i].abs())
                    && x[i] >= b.min[i] - QP_TOLERANCE * (1.0 + b.min[i].abs())
            })
        })
    };
    if options.state_box
        && !(out.status.is_infeasible() || out.status.is_solved() && box_holds(&out))
    {
        let layout = SparseLayout::<NX, NU> { n: n_steps };
        let full = run(&sparse_program(problem, &data, n_steps, terminal, &layout))?;
        let (time, iterations) = (out.solve_time, out.iterations);
        out = QpSolution::from_run(problem, &data, n_steps, terminal, options, &full, |x| {
            let controls = unpack_controls::<NU>(x, n_steps, |k, i| layout.u(k, i));
            let states = std::iter::once(problem.x0)
                .chain((1..=n_steps).map(|k| SVector::from_fn(|i, _| x[layout.x(k, i)])))
                .collect();
            (controls, states)
        });
        out.formulation = Formulation::Sparse;
        out.solves = 2;
        out.solve_time += time;
        out.iterations += iterations;
    }
    out.wall_time = started.elapsed().as_secs_f64();
    Ok(out)
}

impl<const NX: usize, const NU: usize> QpSolution<NX, NU> {
    /// The result of one Clarabel run; `unpack` turns the primal vector into (u, x).
    #[allow(clippy::type_complexity)]
    fn from_run<S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        data: &QpData<NX, NU>,
        n: usize,
        terminal: Terminal,
        options: QpOptions,
        run: &ClarabelRun,
        unpack: impl FnOnce(&[f64]) -> (Vec<SVector<f64, NU>>, Vec<SVector<f64, NX>>),
    ) -> Self {
        let status = map_status(run.status);
        let mut out = Self {
            status,
            solver_status: format!("{:?}", run.status),
            formulation: Formulation::Condensed,
            solves: 1,
            n_steps: n,
            dt: data.dt,
            terminal,
            state_box: options.state_box,
            cost: None,
            time_cost: data.time_cost(n),
            controls: Vec::new(),
            states: Vec::new(),
            max_abs_control: 0.0,
            terminal_error: None,
            dynamics_residual: None,
            solve_time: run.solve_time,
            wall_time: 0.0,
            iterations: run.iterations,
        };
        if status.is_solved() {
            let (controls, states) = unpack(&run.x);
            let (ad, bd) = (data.zoh.ad, data.zoh.bd);
            let energy: f64 = controls
                .iter()
                .map(|u: &SVector<f64, NU>| 0.5 * data.dt * u.component_mul(u).dot(&data.weights))
                .sum();
            out.cost = Some(energy + out.time_cost);
            out.max_abs_control = controls.iter().map(|u| u.amax()).fold(0.0, f64::max);
            out.terminal_error = Some((states[n] - problem.goal).norm());
            out.dynamics_residual = Some(
                (0..n)
                    .map(|k| (states[k + 1] - ad * states[k] - bd * controls[k]).amax())
                    .fold(0.0, f64::max),
            );
            out.controls = controls;
            out.states = states;
        }
        out
    }
}

fn unpack_controls<const NU: usize>(
    x: &[f64],
    n: usize,
    index: impl Fn(usize, usize) -> usize,
) -> Vec<SVector<f64, NU>> {
    (0..n)
        .map(|k| SVector::from_fn(|i, _| x[index(k, i)]))
        .collect()
}

/// x_0..x_N from x_0 under the exact zero-order hold.
fn rollout<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    data: &QpData<NX, NU>,
    controls: &[SVector<f64, NU>],
) -> Vec<SVector<f64, NX>> {
    let mut states = Vec::with_capacity(controls.len() + 1);
    let mut x = problem.x0;
    states.push(x);
    for u in controls {
        x = data.zoh.ad * x + data.zoh.bd * u;
        states.push(x);
    }
    states
}

/// A conic program in Clarabel's form: min 1/2 z^T P z + q^T z, A z + s = b, s in cones.
pub(crate) struct Program {
    pub(crate) p: CscMatrix<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) a: CscMatrix<f64>,
    pub(crate) b: Vec<f64>,
    pub(crate) cones: Vec<SupportedConeT<f64>>,
}

/// Rows of A (as triplets) and b, appended cone by cone.
#[derive(Default)]
pub(crate) struct Rows {
    pub(crate) i: Vec<usize>,
    pub(crate) j: Vec<usize>,
    pub(crate) v: Vec<f64>,
    pub(crate) b: Vec<f64>,
}

impl Rows {
    /// Append a row with entries (column, value) and right-hand side `rhs`.
    pub(crate) fn push(&mut self, entries: impl IntoIterator<Item = (usize, f64)>, rhs: f64) {
        let r = self.b.len();
        for (c, v) in entries {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(c);
                self.v.push(v);
            }
        }
        self.b.push(rhs);
    }

    pub(crate) fn len(&self) -> usize {
        self.b.len()
    }
}

/// The exact per-step cost dt/2 r_i u_i^2 as a diagonal P over `n_vars` variables.
fn cost_matrix<const NX: usize, const NU: usize>(
    data: &QpData<NX, NU>,
    n_vars: usize,
    n: usize,
    u_index: impl Fn(usize, usize) -> usize,
) -> CscMatrix<f64> {
    let idx: Vec<usize> = (0..n)
        .flat_map(|k| (0..NU).map(move |i| (k, i)))
        .map(|(k, i)| u_index(k, i))
        .collect();
    let vals = (0..n)
        .flat_map(|_| (0..NU).map(|i| data.dt * data.weights[i]))
        .collect();
    CscMatrix::new_from_triplets(n_vars, n_vars, idx.clone(), idx, vals)
}

/// u_min <= u_k <= u_max as nonnegative rows.
fn control_box_rows<const NX: usize, const NU: usize, S: System<NX, NU>>(
    rows: &mut Rows,
    problem: &Problem<NX, NU, S>,
    n: usize,
    u_index: impl Fn(usize, usize) -> usize,
) {
    let (umin, umax) = (problem.control_box.min, problem.control_box.max);
    for k in 0..n {
        for i in 0..NU {
            rows.push([(u_index(k, i), 1.0)], umax[i]);
            rows.push([(u_index(k, i), -1.0)], -umin[i]);
        }
    }
}

/// The controls-only program: x_N = A_d^N x_0 + Σ_k A_d^{N-1-k} B_d u_k.
fn condensed_program<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    data: &QpData<NX, NU>,
    n: usize,
    terminal: Terminal,
) -> Program {
    let u = |k: usize, i: usize| k * NU + i;
    let n_vars = n * NU;
    // M_k = A_d^{N-1-k} B_d, and the free final state A_d^N x_0.
    let mut m = vec![data.zoh.bd; n];
    for k in (0..n.saturating_sub(1)).rev() {
        m[k] = data.zoh.ad * m[k + 1];
    }
    let mut free = problem.x0;
    for _ in 0..n {
        free = data.zoh.ad * free;
    }
    let terminal_row = |rows: &mut Rows, i: usize, sign: f64, rhs: f64| {
        rows.push(
            (0..n)
                .flat_map(|k| (0..NU).map(move |j| (k, j)))
                .map(|(k, j)| (u(k, j), sign * m[k][(i, j)])),
            rhs,
        );
    };
    let mut rows = Rows::default();
    let mut cones = Vec::new();
    if terminal == Terminal::Exact {
        for i in 0..NX {
            terminal_row(&mut rows, i, 1.0, problem.goal[i] - free[i]);
        }
        cones.push(ZeroConeT(NX));
    }
    control_box_rows(&mut rows, problem, n, u);
    cones.push(NonnegativeConeT(2 * n * NU));
    if let Terminal::Ball { tol } = terminal {
        // s = (tol, x_N - x_goal) = b - A u with A = (0, -M), b = (tol, A_d^N x_0 - x_goal).
        rows.push([], tol);
        for i in 0..NX {
            terminal_row(&mut rows, i, -1.0, free[i] - problem.goal[i]);
        }
        cones.push(SecondOrderConeT(NX + 1));
    }
    Program {
        p: cost_matrix(data, n_vars, n, u),
        q: vec![0.0; n_vars],
        a: CscMatrix::new_from_triplets(rows.len(), n_vars, rows.i, rows.j, rows.v),
        b: rows.b,
        cones,
    }
}

/// Variable indices of the sparse program: z = (u_0..u_{N-1}, x_1..x_N).
#[derive(Debug, Clone, Copy)]
struct SparseLayout<const NX: usize, const NU: usize> {
    n: usize,
}

impl<const NX: usize, const NU: usize> SparseLayout<NX, NU> {
    fn u(&self, k: usize, i: usize) -> usize {
        k * NU + i
    }
    /// k = 1..=N.
    fn x(&self, k: usize, i: usize) -> usize {
        self.n * NU + (k - 1) * NX + i
    }
    fn len(&self) -> usize {
        self.n * (NU + NX)
    }
}

/// The rows of the sparse program before its goal ball, in the layout of [`SparseLayout`]:
/// the dynamics x_{k+1} - A_d x_k - B_d u_k = 0 (b = A_d x_0 for k = 0) and, for an exact
/// terminal, x_N = x_goal as the zero cone; the control box and the state box on x_1..x_N as
/// the nonnegative cone. Returns the rows and the number of zero-cone rows. Shared by
/// [`solve_qp`] and the obstacle programs of [`crate::global`].
pub(crate) fn sparse_rows<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    data: &QpData<NX, NU>,
    n: usize,
    terminal: Terminal,
) -> (Rows, usize) {
    let layout = SparseLayout::<NX, NU> { n };
    let (ad, bd) = (data.zoh.ad, data.zoh.bd);
    let mut rows = Rows::default();
    let ax0 = ad * problem.x0;
    for k in 0..n {
        for i in 0..NX {
            let state = (k > 0)
                .then(|| (0..NX).map(move |j| (layout.x(k, j), -ad[(i, j)])))
                .into_iter()
                .flatten();
            let control = (0..NU).map(|j| (layout.u(k, j), -bd[(i, j)]));
            rows.push(
                std::iter::once((layout.x(k + 1, i), 1.0))
                    .chain(state)
                    .chain(control),
                if k == 0 { ax0[i] } else { 0.0 },
            );
        }
    }
    if terminal == Terminal::Exact {
        for i in 0..NX {
            rows.push([(layout.x(n, i), 1.0)], problem.goal[i]);
        }
    }
    let n_zero = rows.len();
    control_box_rows(&mut rows, problem, n, |k, i| layout.u(k, i));
    let (xmin, xmax) = (problem.state_box.min, problem.state_box.max);
    for k in 1..=n {
        for i in 0..NX {
            rows.push([(layout.x(k, i), 1.0)], xmax[i]);
            rows.push([(layout.x(k, i), -1.0)], -xmin[i]);
        }
    }
    (rows, n_zero)
}

/// The exact per-step cost as P over the sparse program's variables.
pub(crate) fn sparse_cost_matrix<const NX: usize, const NU: usize>(
    data: &QpData<NX, NU>,
    n: usize,
) -> CscMatrix<f64> {
    let layout = SparseLayout::<NX, NU> { n };
    cost_matrix(data, layout.len(), n, |k, i| layout.u(k, i))
}

/// The program with states: dynamics rows, terminal, control box, state box.
fn sparse_program<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    data: &QpData<NX, NU>,
    n: usize,
    terminal: Terminal,
    layout: &SparseLayout<NX, NU>,
) -> Program {
    let (mut rows, n_zero) = sparse_rows(problem, data, n, terminal);
    let mut cones = vec![ZeroConeT(n_zero), NonnegativeConeT(rows.len() - n_zero)];
    if let Terminal::Ball { tol } = terminal {
        // s = (tol, x_N - x_goal) = b - A z with A's rows (0, -I on x_N).
        rows.push([], tol);
        for i in 0..NX {
            rows.push([(layout.x(n, i), -1.0)], -problem.goal[i]);
        }
        cones.push(SecondOrderConeT(NX + 1));
    }
    Program {
        p: sparse_cost_matrix(data, n),
        q: vec![0.0; layout.len()],
        a: CscMatrix::new_from_triplets(rows.len(), layout.len(), rows.i, rows.j, rows.v),
        b: rows.b,
        cones,
    }
}

/// What one Clarabel solve returned.
pub(crate) struct ClarabelRun {
    pub(crate) status: SolverStatus,
    pub(crate) x: Vec<f64>,
    pub(crate) solve_time: f64,
    pub(crate) iterations: u32,
}

pub(crate) fn run(program: &Program) -> Result<ClarabelRun, ReferenceError> {
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: QP_TOLERANCE,
        tol_gap_rel: QP_TOLERANCE,
        tol_feas: QP_TOLERANCE,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(
        &program.p,
        &program.q,
        &program.a,
        &program.b,
        &program.cones,
        settings,
    )
    .map_err(|e| ReferenceError::Solver(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    Ok(ClarabelRun {
        status: sol.status,
        x: sol.x.clone(),
        solve_time: sol.solve_time,
        iterations: sol.iterations,
    })
}

/// The discretised data shared by the QP and the horizon search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct QpData<const NX: usize, const NU: usize> {
    pub zoh: ZeroOrderHold<NX, NU>,
    pub weights: SVector<f64, NU>,
    /// The time weight rho (0: energy only).
    pub time_weight: f64,
    pub dt: f64,
}

impl<const NX: usize, const NU: usize> QpData<NX, NU> {
    /// Validate the problem and discretise it.
    pub fn new<S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        n_steps: usize,
        terminal: Terminal,
    ) -> Result<Self, ReferenceError> {
        if n_steps == 0 {
            return Err(ReferenceError::ZeroSteps);
        }
        crate::check_steps(n_steps as f64)?;
        terminal.validate()?;
        let lin = problem
            .system
            .linear_form()
            .ok_or(ReferenceError::NotLinear(problem.system.name()))?;
        let weights = *problem.cost.energy_weights();
        let time_weight = problem.cost.time_weight();
        let dt = problem.dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ReferenceError::BadProblem("dt must be finite and > 0"));
        }
        if !weights.iter().all(|w| w.is_finite() && *w > 0.0) {
            return Err(ReferenceError::BadProblem(
                "cost weights must be finite and > 0",
            ));
        }
        if !(time_weight.is_finite() && time_weight >= 0.0) {
            return Err(ReferenceError::BadProblem(
                "the time weight must be finite and >= 0",
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !(finite(problem.x0.as_slice())
            && finite(problem.goal.as_slice())
            && finite(problem.control_box.min.as_slice())
            && finite(problem.control_box.max.as_slice())
            && finite(problem.state_box.min.as_slice())
            && finite(problem.state_box.max.as_slice())
            && finite(lin.a.as_slice())
            && finite(lin.b.as_slice()))
        {
            return Err(ReferenceError::BadProblem(
                "x0, goal, bounds and the linear form must be finite",
            ));
        }
        Ok(Self {
            zoh: ZeroOrderHold::new(&lin.a, &lin.b, dt),
            weights,
            time_weight,
            dt,
        })
    }

    /// rho N dt: the time part of the cost of N steps (0.0 without a time weight).
    pub fn time_cost(&self, n_steps: usize) -> f64 {
        self.time_weight * (n_steps as f64 * self.dt)
    }
}

pub(crate) fn map_status(s: SolverStatus) -> Status {
    match s {
        SolverStatus::Solved => Status::Solved,
        SolverStatus::AlmostSolved => Status::SolvedInaccurate,
        SolverStatus::PrimalInfeasible => Status::Infeasible,
        SolverStatus::AlmostPrimalInfeasible => Status::InfeasibleInaccurate,
        // The cost is bounded below by 0: dual infeasibility can only be numerical.
        SolverStatus::DualInfeasible
        | SolverStatus::AlmostDualInfeasible
        | SolverStatus::NumericalError
        | SolverStatus::InsufficientProgress => Status::NumericalError,
        SolverStatus::Unsolved
        | SolverStatus::MaxIterations
        | SolverStatus::MaxTime
        | SolverStatus::CallbackTerminated => Status::NotConverged,
    }
}
