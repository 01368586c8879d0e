//! Optimal-control references for rrt-control: the rulers the planners are measured with.
//!
//! - [`solve_pmp`]: Pontryagin for the oscillator family x'' + w^2 x = u (w = 0: the double
//!   integrator), minimum control energy over a fixed horizon T; the Gramian closed form when
//!   no control bound is active, shooting on the costate when one is.
//! - [`solve_linear_pmp`]: the same for any linear system x' = A x + B u (the Gramian by
//!   the matrix exponential, exact hit or goal ball); an active control bound is the status
//!   [`Status::ControlBoundActive`], not a number.
//! - [`PontryaginReference`]: which of the two a system has (every system, by a blanket
//!   implementation: the oscillator's closed form, the Gramian for any other linear system,
//!   none for a nonlinear one).
//! - [`solve_qp`]: Clarabel on the exact zero-order-hold discretisation with the problem's dt
//!   and N steps, for any linear system: box on u, optional box on every x_k, terminal
//!   equality or the goal ball as a second-order cone.
//! - [`best_horizon`]: min over N <= N_max of J*_QP(N), by branch and bound on the closed-form
//!   unconstrained optimum with QP checks; [`QpCache`] holds J*_QP(N) per N.
//! - [`minimise_over_horizon`]: the free final time, min over T of rho T + E(T) for any
//!   fixed-horizon energy E (e.g. [`solve_pmp`]'s): a coarse grid, then golden section.
//!
//! With the problem's time weight rho (J = ∫ (rho + 1/2 Σ r_i u_i^2) dt) every cost above
//! includes the time part rho T (a constant per horizon, reported as `time_cost`), so the
//! references compare with the planners' path costs and the best horizon is interior.
//! - [`global_optimum`]: among obstacles, the certified global optimum of the same QP with
//!   the obstacles imposed at every checked instant (branch and bound on Clarabel, a certified
//!   lower bound and an incumbent kept apart); [`restricted_optimum`] the best path of one
//!   [`FaceAssignment`] (a planner's class, [`face_assignment`]); [`global_best_horizon`]
//!   brackets the minimum over a range of N; [`local_from_relaxation`] the local trap (where
//!   pushing the obstacle-free optimum out through the nearest faces ends).
//! - [`solve_scp`]: sequential convex programming for any system (nonlinear included) on the
//!   problem's own integrator: a local optimum from a [`WarmStart`] (a planner's controls to
//!   polish, or the naive zero controls); on a linear system with the `exact` integrator it
//!   reproduces [`solve_qp`]; [`solve_scp_among_obstacles`] the same among obstacles, in the
//!   class of a planner's path (a best known cost, not a bound).
//!
//! Every result carries a [`Status`]; an infeasible problem is a status, never an error.
//! [`ReferenceError`] is for bad input only. Results are serde-serialisable.
//!
//! ```no_run
//! # use std::path::Path;
//! use reference::{QpCache, QpOptions, Terminal};
//! let def = ocp::load_problem(Path::new("problems/oscillator.toml")).unwrap();
//! let ocp::AnyProblem::Oscillator(p) = &def.problem else {
//!     panic!("not an oscillator problem")
//! };
//! let ball = Terminal::goal_ball(p.goal_tol);
//! // Pontryagin over the paper's 18 steps, with u(t), x(t) sampled densely.
//! let pmp = reference::solve_pmp(p, 18.0 * p.dt, ball).unwrap();
//! // The QP at N = 18 (box on u and on every x_k), and the best N <= max_iter.
//! let qp = reference::solve_qp(p, 18, ball, QpOptions::default()).unwrap();
//! let best = reference::best_horizon(p, p.max_iter(), ball, QpOptions::default()).unwrap();
//! println!("{:?} {:?} {:?} at N = {:?}", pmp.cost, qp.cost, best.cost, best.best_steps);
//! // J*_QP(N) at each trial's own N, each N solved once.
//! let mut cache = QpCache::new(p, ball, QpOptions::default());
//! let j18 = cache.get(18).unwrap().cost;
//! # let _ = j18;
//! ```

pub mod costate_control;
pub mod deadline;
pub mod discretize;
pub mod error;
pub mod free_time;
pub mod global;
pub mod horizon;
pub mod linear_costate_control;
pub mod linear_gramian;
pub mod linear_pontryagin;
pub mod min_energy;
pub mod oscillator_closed_form;
pub mod pontryagin;
pub mod pontryagin_reference;
pub mod qp;
pub mod scp;
pub mod scp_obstacles;
pub mod shooting;
pub mod status;
pub mod terminal;

/// Most steps N of one QP, a best-horizon search (N <= N_max) and a Pontryagin horizon
/// (T / dt): the range `ocp` allows for a linear system's t_max / dt
/// ([`ocp::limits::MAX_QP_HORIZON_STEPS`]; one QP of that size takes about a second).
/// Checked before anything is allocated.
pub const MAX_STEPS: usize = ocp::limits::MAX_QP_HORIZON_STEPS;

/// Most steps N of one SCP solve: each of its up to [`ScpOptions::max_iterations`]
/// iterations solves a convex subproblem of N steps (pendulum, N = 40: 86 iterations in
/// 0.9 s), so beyond this a solve would run for hours. The planners' paths on the shipped
/// nonlinear problems have 40 to 120 steps.
pub const MAX_SCP_STEPS: usize = 5000;

/// `n` steps, or [`ReferenceError::TooManySteps`] beyond [`MAX_STEPS`].
pub fn check_steps(n: f64) -> Result<usize, ReferenceError> {
    check_steps_against(n, MAX_STEPS, "MAX_STEPS")
}

fn check_steps_against(n: f64, max: usize, limit: &'static str) -> Result<usize, ReferenceError> {
    if n.is_nan() || n > max as f64 {
        return Err(ReferenceError::TooManySteps {
            steps: n,
            max,
            limit,
        });
    }
    Ok(n.max(0.0) as usize)
}

/// `n` steps, or [`ReferenceError::TooManySteps`] beyond [`MAX_SCP_STEPS`].
pub fn check_scp_steps(n: f64) -> Result<usize, ReferenceError> {
    check_steps_against(n, MAX_SCP_STEPS, "MAX_SCP_STEPS")
}

pub use discretize::{JacobianSource, Linearizer};
pub use error::ReferenceError;
pub use free_time::{FreeTimeOptimum, FreeTimeOptions, minimise_over_horizon};
pub use global::{
    FACE_MARGIN, FaceAssignment, GlobalBestHorizon, GlobalSettings, GlobalSolution, GlobalStatus,
    HeldFace, HorizonBracket, LOCAL_TRAP_ROUNDS, LocalTrap, face_assignment, global_best_horizon,
    global_best_horizon_given, global_optimum, local_from_relaxation, restricted_optimum,
};
pub use horizon::{
    BestHorizon, HorizonCheck, HorizonSearch, MAX_BEST_HORIZON_QPS, QpCache, best_horizon,
    best_horizon_with, unconstrained_costs,
};
pub use linear_pontryagin::{solve_linear_pmp, solve_linear_pmp_with};
pub use pontryagin::{
    PmpLaw, PmpMethod, PmpOptions, PmpSample, PmpSolution, solve_pmp, solve_pmp_with,
};
pub use pontryagin_reference::PontryaginReference;
pub use qp::{Formulation, QpOptions, QpSolution, solve_qp};
pub use scp::{ScpOptions, ScpSolution, ScpStep, WarmStart, WarmStartKind, solve_scp};
pub use scp_obstacles::{ObstacleScpOptions, ObstacleScpSolution, solve_scp_among_obstacles};
pub use status::Status;
pub use terminal::Terminal;
