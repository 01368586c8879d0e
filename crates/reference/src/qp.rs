//! The Clarabel reference: the problem on the exact zero-order-hold discretisation.
//!
//! Decision variables z = (u_0..u_{N-1}, x_1..x_N) (x_0 is the start). With
//! A_d = e^{A dt}, B_d = ∫_0^dt e^{As} ds B (from [`ocp::integrator::ZeroOrderHold`]) and the
//! exact cost of a control held constant over a step, dt/2 Σ_i r_i u_i^2:
//!
//! minimise Σ_k dt/2 u_k^T diag(r) u_k
//! subject to x_{k+1} = A_d x_k + B_d u_k (zero cone), x_N = x_goal (zero cone) or
//! ||x_N - x_goal|| <= tol (second-order cone), u_min <= u_k <= u_max and, optionally,
//! state_min <= x_k <= state_max for k = 1..N (nonnegative cone) — the planner's own checks:
//! the tree discards a child whose state leaves the box, and the root is not checked.
//!
//! Works for any linear system via [`ocp::System::linear_form`]. The KKT system is sparse
//! (banded), so N = 1000 solves in milliseconds.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::SVector;
use ocp::integrator::ZeroOrderHold;
use ocp::{Problem, RunningCost, System};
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QpSolution<const NX: usize, const NU: usize> {
    /// Outcome.
    pub status: Status,
    /// Clarabel's own status, verbatim.
    pub solver_status: String,
    /// Number of steps N.
    pub n_steps: usize,
    /// Step dt.
    pub dt: f64,
    /// Terminal condition.
    pub terminal: Terminal,
    /// Whether the state box was imposed.
    pub state_box: bool,
    /// J* = Σ dt/2 u_k^T diag(r) u_k of the returned controls, when solved.
    pub cost: Option<f64>,
    /// u_0..u_{N-1} (empty unless solved).
    pub controls: Vec<SVector<f64, NU>>,
    /// x_0..x_N (empty unless solved).
    pub states: Vec<SVector<f64, NX>>,
    /// max_k max_i |u_k,i| (0 unless solved).
    pub max_abs_control: f64,
    /// ||x_N - x_goal|| (NaN unless solved).
    pub terminal_error: f64,
    /// max_k ||x_{k+1} - A_d x_k - B_d u_k||_∞ (NaN unless solved).
    pub dynamics_residual: f64,
    /// Clarabel's solve time (setup and iterations), seconds.
    pub solve_time: f64,
    /// Wall time including the assembly of the matrices, seconds.
    pub wall_time: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// The QP optimum over `n_steps` steps of the problem's dt.
pub fn solve_qp<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    options: QpOptions,
) -> Result<QpSolution<NX, NU>, ReferenceError> {
    let started = Instant::now();
    let data = QpData::new(problem, n_steps, terminal)?;
    let n = n_steps;
    let nu_vars = n * NU;
    let n_vars = nu_vars + n * NX;
    let u_var = |k: usize, i: usize| k * NU + i;
    let x_var = |k: usize, i: usize| nu_vars + (k - 1) * NX + i; // k = 1..=N

    // P: the exact per-step cost dt/2 r_i u_i^2 on the controls (diagonal, so upper triangular).
    let p = CscMatrix::new_from_triplets(
        n_vars,
        n_vars,
        (0..nu_vars).collect(),
        (0..nu_vars).collect(),
        (0..nu_vars)
            .map(|v| data.dt * data.weights[v % NU])
            .collect(),
    );
    let q = vec![0.0; n_vars];

    let mut rows = Vec::new();
    let mut cols = Vec::new();
    let mut vals = Vec::new();
    let mut b = Vec::new();
    let mut push = |r: usize, c: usize, v: f64| {
        if v != 0.0 {
            rows.push(r);
            cols.push(c);
            vals.push(v);
        }
    };
    let (ad, bd) = (data.zoh.ad, data.zoh.bd);
    // Zero cone: dynamics x_{k+1} - A_d x_k - B_d u_k = 0 (b = A_d x_0 for k = 0).
    let ax0 = ad * problem.x0;
    for k in 0..n {
        for i in 0..NX {
            let r = b.len();
            push(r, x_var(k + 1, i), 1.0);
            if k > 0 {
                for j in 0..NX {
                    push(r, x_var(k, j), -ad[(i, j)]);
                }
            }
            for j in 0..NU {
                push(r, u_var(k, j), -bd[(i, j)]);
            }
            b.push(if k == 0 { ax0[i] } else { 0.0 });
        }
    }
    if terminal == Terminal::Exact {
        for i in 0..NX {
            let r = b.len();
            push(r, x_var(n, i), 1.0);
            b.push(problem.goal[i]);
        }
    }
    let n_zero = b.len();
    // Nonnegative cone: u_k <= u_max, -u_k <= -u_min, and the state box.
    let (umin, umax) = (problem.control_box.min, problem.control_box.max);
    for k in 0..n {
        for i in 0..NU {
            let r = b.len();
            push(r, u_var(k, i), 1.0);
            b.push(umax[i]);
            let r = b.len();
            push(r, u_var(k, i), -1.0);
            b.push(-umin[i]);
        }
    }
    if options.state_box {
        let (xmin, xmax) = (problem.state_box.min, problem.state_box.max);
        for k in 1..=n {
            for i in 0..NX {
                let r = b.len();
                push(r, x_var(k, i), 1.0);
                b.push(xmax[i]);
                let r = b.len();
                push(r, x_var(k, i), -1.0);
                b.push(-xmin[i]);
            }
        }
    }
    let n_nonneg = b.len() - n_zero;
    // Second-order cone (tol, x_N - x_goal): s = b - A z with A's rows (0, -I on x_N).
    let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(n_zero), NonnegativeConeT(n_nonneg)];
    if let Terminal::Ball { tol } = terminal {
        b.push(tol);
        for i in 0..NX {
            let r = b.len();
            push(r, x_var(n, i), -1.0);
            b.push(-problem.goal[i]);
        }
        cones.push(SecondOrderConeT(NX + 1));
    }
    let a = CscMatrix::new_from_triplets(b.len(), n_vars, rows, cols, vals);

    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: QP_TOLERANCE,
        tol_gap_rel: QP_TOLERANCE,
        tol_feas: QP_TOLERANCE,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| ReferenceError::Solver(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    let status = map_status(sol.status);

    let mut out = QpSolution {
        status,
        solver_status: format!("{:?}", sol.status),
        n_steps: n,
        dt: data.dt,
        terminal,
        state_box: options.state_box,
        cost: None,
        controls: Vec::new(),
        states: Vec::new(),
        max_abs_control: 0.0,
        terminal_error: f64::NAN,
        dynamics_residual: f64::NAN,
        solve_time: sol.solve_time,
        wall_time: 0.0,
        iterations: sol.iterations,
    };
    if status.is_solved() {
        out.controls = (0..n)
            .map(|k| SVector::from_fn(|i, _| sol.x[u_var(k, i)]))
            .collect();
        out.states = std::iter::once(problem.x0)
            .chain((1..=n).map(|k| SVector::from_fn(|i, _| sol.x[x_var(k, i)])))
            .collect();
        out.cost = Some(
            out.controls
                .iter()
                .map(|u: &SVector<f64, NU>| 0.5 * data.dt * u.component_mul(u).dot(&data.weights))
                .sum(),
        );
        out.max_abs_control = out.controls.iter().map(|u| u.amax()).fold(0.0, f64::max);
        out.terminal_error = (out.states[n] - problem.goal).norm();
        out.dynamics_residual = (0..n)
            .map(|k| (out.states[k + 1] - ad * out.states[k] - bd * out.controls[k]).amax())
            .fold(0.0, f64::max);
    }
    out.wall_time = started.elapsed().as_secs_f64();
    Ok(out)
}

/// The discretised data shared by the QP and the horizon search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct QpData<const NX: usize, const NU: usize> {
    pub zoh: ZeroOrderHold<NX, NU>,
    pub weights: SVector<f64, NU>,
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
        terminal.validate()?;
        let lin = problem
            .system
            .linear_form()
            .ok_or(ReferenceError::NotLinear(problem.system.name()))?;
        let weights = match problem.cost {
            RunningCost::ControlEnergy { weights } => weights,
        };
        let dt = problem.dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ReferenceError::BadProblem("dt must be finite and > 0"));
        }
        if !weights.iter().all(|w| w.is_finite() && *w > 0.0) {
            return Err(ReferenceError::BadProblem(
                "cost weights must be finite and > 0",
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
            dt,
        })
    }
}

fn map_status(s: SolverStatus) -> Status {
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
