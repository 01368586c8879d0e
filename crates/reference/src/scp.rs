//! Sequential convex programming (SCP): a local optimal-control reference for any system.
//!
//! Minimises the control energy J = Σ_k dt/2 u_k^T diag(r) u_k (plus the constant rho N dt with
//! a time weight rho: J = ∫ (rho + 1/2 Σ r_i u_i^2) dt) of N steps of the problem's
//! own integrator (the one-step map F the planners integrate) subject to the control box,
//! the state box on x_1..x_N and the terminal condition, starting from a [`WarmStart`].
//!
//! Each iteration linearises F along the current trajectory — the nominal states are the
//! propagator rollout of the current controls ū, and (A_k, B_k) are the discrete Jacobians
//! of [`crate::discretize`] — and solves one convex program with Clarabel:
//!
//! minimise   Σ_k dt/2 u_k^T diag(r) u_k + w (t + Σ_{k,i} σ_{k,i}) + w_ν Σ_k ||ν_k||_1
//! subject to x_{k+1} = A_k x_k + B_k u_k + c_k + ν_k,  c_k = x̄_{k+1} - A_k x̄_k - B_k ū_k,
//!            x_0 = the start (a constant, not a variable),
//!            u_min <= u_k <= u_max,  ||u_k - ū_k||_∞ <= Δ (the trust region),
//!            x_min - σ_k <= x_k <= x_max + σ_k,  σ_k >= 0    (k = 1..N, the soft state box),
//!            ||x_N - x_goal||_2 <= tol + t,  t >= 0           (second-order cone; tol = 0
//!                                                              for [`Terminal::Exact`]).
//!
//! **The state box and the terminal condition are soft** (an exact L1 / Euclidean penalty
//! with weight w, initially [`ScpOptions::penalty`]): the convex program is then always
//! feasible, and its objective is exactly the first-order model of the nonlinear merit below,
//! so the ratio test compares like with like. For w above the constraints' multipliers the minimisers of
//! the penalised and of the hard-constrained problem coincide (exact penalty), which is why
//! SCP reproduces [`crate::solve_qp`] on linear systems. Should SCP converge to an infeasible
//! point, w is multiplied by 10 (up to [`ScpOptions::max_penalty`]) and the iteration goes on,
//! in case w was below the multipliers. The virtual controls ν_k (L1 weight
//! w_ν = [`ScpOptions::virtual_penalty_ratio`] w) keep the linearised dynamics satisfiable
//! whatever the data; they are a safeguard only, and the step's largest |ν| is recorded
//! ([`ScpStep::max_virtual`]; 0 to solver precision in every test).
//!
//! The nonlinear merit of controls u is computed on their re-simulation with the problem's
//! propagator: φ(u) = J(u) + w (max(0, ||x_N - x_goal|| - tol) + Σ_{k>=1,i} box violation).
//! A step is accepted by the ratio ρ = (φ(ū) - φ(u*)) / (φ̂(ū) - φ̂*) of the actual to the
//! predicted reduction (φ̂ the convex objective; φ̂(ū) = φ(ū) up to the quadrature of J):
//! ρ < 0.1 rejects and shrinks Δ by 4, ρ < 0.25 accepts and halves Δ, ρ > 0.75 accepts and
//! doubles Δ (up to the widest control range). A rejected step gets one second-order
//! correction first ([`ScpOptions::second_order_correction`]): the same subproblem with
//! c_k re-evaluated at the rejected controls, accepted if it passes the test (the exact
//! penalty's Maratos effect otherwise rejects good steps near an active terminal
//! constraint). SCP stops when the predicted reduction is
//! below `optimality_tol` (1 + |φ|) or the step is below `step_tol` (1 + |ū|_∞) inside the
//! trust region: [`Status::Solved`] when the final controls re-simulate feasibly (terminal
//! within tol + `feasibility_tol`, box violated by at most `feasibility_tol`),
//! [`Status::LocallyInfeasible`] when not (after the penalty raises). At a fixed w accepted
//! steps never increase φ, φ = J on feasible controls, and the best feasible iterate is
//! kept, so from a feasible warm start the returned cost never exceeds the warm start's.
//!
//! The subproblem carries no curvature of the dynamics, so near a nonlinear optimum SCP
//! converges linearly (tens to a hundred iterations on a pendulum swing-up; see
//! BENCHMARKS.md); on the oscillator it takes 2–5.
//!
//! For a linear system with the `exact` integrator the Jacobians are the exact zero-order
//! hold, the model is exact (ρ = 1) and SCP converges to the QP optimum from any warm start.
//! For nonlinear systems it finds a local optimum, which depends on the warm start.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{NonnegativeConeT, SecondOrderConeT, ZeroConeT};
use nalgebra::{SMatrix, SVector};
use ocp::obstacles::Face;
use ocp::{CollisionChecker, Problem, Propagator, System};
use serde::{Deserialize, Serialize};

use crate::discretize::{JacobianSource, Linearizer};
use crate::error::ReferenceError;
use crate::qp::{Program, Rows, map_status, run};
use crate::status::Status;
use crate::terminal::Terminal;

/// Where SCP starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmStart<const NX: usize, const NU: usize> {
    /// Given controls u_0..u_{N-1} (exactly `n_steps` of them), e.g. a planner's best path:
    /// SCP then polishes that path to the nearest local optimum. Controls outside the control
    /// box are clipped into it.
    Controls(Vec<SVector<f64, NU>>),
    /// Zero controls (the point of the control box nearest to 0 if the box excludes 0): the
    /// free motion from the start, which SCP bends towards the goal. Where the linearisation
    /// along the free motion is not controllable (the unicycle at rest cannot move sideways
    /// to first order) SCP stops there, [`Status::LocallyInfeasible`]; such systems need
    /// [`WarmStart::Controls`] (any non-degenerate controls do).
    Naive,
}

impl<const NX: usize, const NU: usize> WarmStart<NX, NU> {
    /// Which kind of warm start this is.
    pub fn kind(&self) -> WarmStartKind {
        match self {
            Self::Controls(_) => WarmStartKind::Controls,
            Self::Naive => WarmStartKind::Naive,
        }
    }
}

/// The kind of a [`WarmStart`], as recorded in an [`ScpSolution`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmStartKind {
    /// [`WarmStart::Controls`].
    Controls,
    /// [`WarmStart::Naive`].
    Naive,
}

impl WarmStartKind {
    /// The name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Controls => "controls",
            Self::Naive => "naive",
        }
    }
}

/// Options of [`solve_scp`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScpOptions {
    /// Maximum number of SCP iterations (one convex subproblem each, two when the step is
    /// second-order corrected). Default 2000: near a nonlinear optimum SCP converges
    /// linearly, and the cart-pole swing-up polished from a planner's path needs about 850.
    pub max_iterations: usize,
    /// Initial exact-penalty weight w on the terminal excess and the state-box violation
    /// (> 0; must exceed the constraints' multipliers for the penalty to be exact).
    pub penalty: f64,
    /// When SCP converges to an infeasible point, w is multiplied by 10 while it stays at
    /// most this (>= `penalty`); only then is the result [`Status::LocallyInfeasible`].
    pub max_penalty: f64,
    /// L1 weight of the virtual controls as a multiple of w (>= 1).
    pub virtual_penalty_ratio: f64,
    /// Initial trust-region radius Δ_0, as a fraction of the widest control range
    /// max_i (u_max,i - u_min,i).
    pub trust_region: f64,
    /// SCP stops without convergence when Δ falls below this fraction of the widest range.
    pub min_trust_region: f64,
    /// Convergence: predicted merit reduction <= optimality_tol (1 + |φ|).
    pub optimality_tol: f64,
    /// Convergence: ||u* - ū||_∞ <= step_tol (1 + ||ū||_∞) with the trust region inactive.
    pub step_tol: f64,
    /// Feasibility of the re-simulated controls: terminal distance <= tol + this, state-box
    /// violation <= this.
    pub feasibility_tol: f64,
    /// Impose the state box on x_1..x_N (as [`crate::QpOptions::state_box`]).
    pub state_box: bool,
    /// The continuous Jacobians of the linearisation.
    pub jacobians: JacobianSource,
    /// RK4 sub-steps of the variational equations per dt with the `dopri5` integrator (the
    /// `rk4` integrator uses its own sub-steps, `exact` the exact zero-order hold).
    pub dopri5_substeps: u32,
    /// When a step is rejected, re-solve the subproblem once with the affine terms c_k
    /// re-evaluated at the rejected controls (a second-order correction against the Maratos
    /// effect of the exact penalty) and accept that step if it passes the ratio test.
    pub second_order_correction: bool,
}

impl Default for ScpOptions {
    fn default() -> Self {
        Self {
            max_iterations: 2000,
            penalty: 1e2,
            max_penalty: 1e6,
            virtual_penalty_ratio: 10.0,
            trust_region: 0.25,
            min_trust_region: 1e-10,
            optimality_tol: 1e-9,
            step_tol: 1e-8,
            feasibility_tol: 1e-6,
            state_box: true,
            jacobians: JacobianSource::Analytic,
            dopri5_substeps: 16,
            second_order_correction: true,
        }
    }
}

/// One SCP iteration (one convex subproblem).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScpStep {
    /// Merit φ(ū) of the iterate the subproblem was built at.
    pub merit: f64,
    /// The penalty weight w of φ and of the subproblem.
    pub penalty: f64,
    /// Trust-region radius Δ of the subproblem.
    pub trust_region: f64,
    /// Clarabel's status of the subproblem, verbatim.
    pub solver_status: String,
    /// Predicted reduction φ̂(ū) - φ̂* (NaN when the subproblem failed).
    pub predicted: f64,
    /// Actual reduction φ(ū) - φ(u*) (NaN when the subproblem or the re-simulation failed).
    pub actual: f64,
    /// ρ = actual / predicted (NaN when not computed).
    pub rho: f64,
    /// ||u* - ū||_∞.
    pub step: f64,
    /// max_k ||ν_k||_∞ of the subproblem's solution.
    pub max_virtual: f64,
    /// Whether u* became the new iterate.
    pub accepted: bool,
    /// Whether the accepted step is the second-order correction (see
    /// [`ScpOptions::second_order_correction`]).
    pub corrected: bool,
}

/// The result of [`solve_scp`]. Controls, states and costs are always those of the returned
/// iterate (a local method always has one); `feasible` and `status` say what they are worth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScpSolution<const NX: usize, const NU: usize> {
    /// [`Status::Solved`]: converged and feasible; [`Status::LocallyInfeasible`]: converged
    /// with the constraints violated; [`Status::NotConverged`]: the iteration limit or a
    /// collapsed trust region (the best feasible iterate is returned if there is one);
    /// [`Status::NumericalError`]: Clarabel failed repeatedly.
    pub status: Status,
    /// Whether the SCP iteration met its convergence test.
    pub converged: bool,
    /// Whether the returned controls re-simulate feasibly (within `feasibility_tol`).
    pub feasible: bool,
    /// Number of steps N.
    pub n_steps: usize,
    /// Step dt.
    pub dt: f64,
    /// Terminal condition.
    pub terminal: Terminal,
    /// Whether the state box was imposed.
    pub state_box: bool,
    /// J of the returned controls, re-simulated with the problem's propagator (its s_N; with a
    /// time weight it includes [`ScpSolution::time_cost`]).
    pub cost: f64,
    /// The time part of the cost, rho N dt (0 without a time weight): a constant per N.
    pub time_cost: f64,
    /// u_0..u_{N-1}.
    pub controls: Vec<SVector<f64, NU>>,
    /// x_0..x_N: the propagator rollout of `controls`.
    pub states: Vec<SVector<f64, NX>>,
    /// ||x_N - x_goal||.
    pub terminal_distance: f64,
    /// max_{k>=1,i} violation of the state box by x_k (0 inside; 0 when the box is off).
    pub max_state_violation: f64,
    /// max_k max_i |u_k,i|.
    pub max_abs_control: f64,
    /// SCP iterations (= `history.len()`; a second-order correction solves a second
    /// subproblem within its iteration).
    pub iterations: usize,
    /// φ of the current iterate: \[0\] the warm start, \[i\] after iteration i (with the
    /// penalty of iteration i: φ jumps up where w was raised, see [`ScpStep::penalty`]).
    pub merit: Vec<f64>,
    /// The final penalty weight w.
    pub penalty: f64,
    /// Every iteration in detail.
    pub history: Vec<ScpStep>,
    /// Which warm start was used.
    pub warm_start: WarmStartKind,
    /// J of the warm start (after clipping into the control box), re-simulated.
    pub warm_start_cost: f64,
    /// Whether the warm start was feasible.
    pub warm_start_feasible: bool,
    /// Whether the linearisation was the exact zero-order hold (linear system, `exact`).
    pub exact_zoh: bool,
    /// Wall time of the whole solve (rollouts, Jacobians, assembly, Clarabel), seconds.
    pub solve_time: f64,
    /// Clarabel's solve time summed over the subproblems, seconds.
    pub clarabel_time: f64,
    /// Interior-point iterations summed over the subproblems.
    pub clarabel_iterations: u32,
}

/// Shrink factor of Δ on a rejected step.
const REJECT_SHRINK: f64 = 0.25;
/// ρ below this rejects the step.
const RHO_REJECT: f64 = 0.1;
/// ρ below this (but accepted) halves Δ.
const RHO_SHRINK: f64 = 0.25;
/// ρ above this doubles Δ.
const RHO_GROW: f64 = 0.75;
/// Consecutive Clarabel failures before [`Status::NumericalError`].
const MAX_FAILURES: usize = 8;

/// A locally optimal control sequence of `n_steps` steps by sequential convex programming,
/// from `warm_start` (see the module documentation for the method).
///
/// Errors only on bad input: zero steps, a bad terminal radius, non-finite problem data or
/// options, warm-start controls of the wrong length or non-finite, a warm start whose
/// re-simulation fails, or an `exact` integrator on a nonlinear system.
pub fn solve_scp<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    warm_start: &WarmStart<NX, NU>,
    options: &ScpOptions,
) -> Result<ScpSolution<NX, NU>, ReferenceError> {
    solve_scp_with_faces(problem, n_steps, terminal, warm_start, options, None)
}

/// [`solve_scp`] with soft face rows at checked instants (see [`FaceRows`]); `None` is
/// [`solve_scp`] exactly (the same subproblems, variable for variable).
pub(crate) fn solve_scp_with_faces<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    warm_start: &WarmStart<NX, NU>,
    options: &ScpOptions,
    faces: Option<&FaceRows<NX, NU, S>>,
) -> Result<ScpSolution<NX, NU>, ReferenceError> {
    let started = Instant::now();
    let weights = validate(problem, n_steps, terminal, options)?;
    let linearizer = Linearizer::new(problem, options.jacobians, options.dopri5_substeps)?;
    let propagator = problem
        .propagator()
        .map_err(|e| ReferenceError::NotLinear(e.0))?;
    let mut ctx = Context {
        problem,
        propagator: &propagator,
        terminal,
        options,
        weights,
        n: n_steps,
        penalty: options.penalty,
        faces,
    };

    let initial = match warm_start {
        WarmStart::Controls(u) => {
            if u.len() != n_steps {
                return Err(ReferenceError::BadProblem(
                    "warm-start controls must have n_steps entries",
                ));
            }
            if !u.iter().all(|u| u.iter().all(|v| v.is_finite())) {
                return Err(ReferenceError::BadProblem(
                    "warm-start controls must be finite",
                ));
            }
            u.iter().map(|u| ctx.clip(u)).collect()
        }
        WarmStart::Naive => vec![ctx.clip(&SVector::zeros()); n_steps],
    };
    let mut current = ctx.iterate(initial).ok_or(ReferenceError::BadProblem(
        "the warm-start controls do not re-simulate (integration failed)",
    ))?;
    let warm_start_cost = current.cost;
    let warm_start_feasible = current.feasible;

    let range = (problem.control_box.max - problem.control_box.min).amax();
    let delta_max = range;
    let delta_min = options.min_trust_region * range;
    let mut delta = options.trust_region * range;
    let mut model = ctx.linearise(&linearizer, &current);
    let mut between = ctx.linearise_between(&current);
    let mut best_feasible = current.feasible.then(|| current.clone());

    let mut merit = vec![current.merit];
    let mut history = Vec::new();
    let (mut clarabel_time, mut clarabel_iterations) = (0.0, 0u32);
    let (mut converged, mut failures, mut numerical) = (false, 0usize, false);
    let layout = Layout::<NX, NU> {
        n: n_steps,
        faces: faces.map_or(0, |f| f.rows.len()),
    };

    for _ in 0..options.max_iterations {
        if crate::deadline::expired() {
            break;
        }
        let mut step = ScpStep {
            merit: current.merit,
            penalty: ctx.penalty,
            trust_region: delta,
            solver_status: String::new(),
            predicted: f64::NAN,
            actual: f64::NAN,
            rho: f64::NAN,
            step: f64::NAN,
            max_virtual: f64::NAN,
            accepted: false,
            corrected: false,
        };
        let first = ctx.solve_model(&layout, &model, &between, &current.controls, delta)?;
        clarabel_time += first.solve_time;
        clarabel_iterations += first.iterations;
        step.solver_status = first.status.clone();
        let Some((controls, model_value)) = first.solution else {
            history.push(step);
            merit.push(current.merit);
            failures += 1;
            delta *= REJECT_SHRINK;
            if failures >= MAX_FAILURES || delta < delta_min {
                numerical = true;
                break;
            }
            continue;
        };
        failures = 0;
        step.max_virtual = first.max_virtual;
        step.predicted = current.model_merit - model_value;
        step.step = max_step(&controls, &current.controls);
        let u_scale = 1.0
            + current
                .controls
                .iter()
                .map(|u| u.amax())
                .fold(0.0, f64::max);
        let candidate = ctx.iterate(controls);
        if let Some(c) = &candidate {
            step.actual = current.merit - c.merit;
        }
        let stationary = step.predicted <= options.optimality_tol * (1.0 + current.merit.abs())
            || (step.step <= options.step_tol * u_scale && step.step < 0.5 * delta);
        if stationary {
            // Take the final step only if it does not increase the merit.
            if let Some(c) = candidate.filter(|c| c.merit <= current.merit) {
                step.accepted = true;
                current = c;
            }
            converged = true;
        } else {
            let mut next = None;
            if let Some(c) = candidate {
                step.rho = step.actual / step.predicted;
                if step.rho >= RHO_REJECT {
                    next = Some(c);
                } else if options.second_order_correction {
                    // The linearisation's error at u* (the Maratos effect of the exact penalty:
                    // a step along the constraints' tangent leaves them to second order) is
                    // put back into the affine terms, c_k = x_{k+1}(u*) - A_k x_k(u*) - B_k u*_k,
                    // and the same trust-region subproblem is solved again.
                    let corrected: Vec<StepModel<NX, NU>> = model
                        .iter()
                        .enumerate()
                        .map(|(k, (a, b, _))| {
                            let cc = c.states[k + 1] - a * c.states[k] - b * c.controls[k];
                            (*a, *b, cc)
                        })
                        .collect();
                    let corrected_between = ctx.corrected_between(&between, &c);
                    let second = ctx.solve_model(
                        &layout,
                        &corrected,
                        &corrected_between,
                        &current.controls,
                        delta,
                    )?;
                    clarabel_time += second.solve_time;
                    clarabel_iterations += second.iterations;
                    if let Some(c2) = second.solution.and_then(|(u, _)| ctx.iterate(u)) {
                        let actual = current.merit - c2.merit;
                        if actual / step.predicted >= RHO_REJECT {
                            step.corrected = true;
                            step.actual = actual;
                            step.rho = actual / step.predicted;
                            step.step = max_step(&c2.controls, &current.controls);
                            next = Some(c2);
                        }
                    }
                }
            }
            match next {
                Some(c) => {
                    step.accepted = true;
                    current = c;
                    if step.rho < RHO_SHRINK {
                        delta *= 0.5;
                    } else if step.rho > RHO_GROW {
                        delta = (2.0 * delta).min(delta_max);
                    }
                }
                None => delta *= REJECT_SHRINK,
            }
        }
        if converged && !current.feasible && 10.0 * ctx.penalty <= options.max_penalty {
            // Converged to an infeasible point: raise w (in case it was below the
            // multipliers) and go on from the same controls.
            converged = false;
            ctx.penalty *= 10.0;
            current = ctx
                .iterate(current.controls.clone())
                .expect("the current controls re-simulated before");
            step.accepted = true;
        }
        if step.accepted {
            if current.feasible
                && best_feasible
                    .as_ref()
                    .is_none_or(|b: &Iterate<NX, NU>| current.cost <= b.cost)
            {
                best_feasible = Some(current.clone());
            }
            if !converged {
                model = ctx.linearise(&linearizer, &current);
                between = ctx.linearise_between(&current);
            }
        }
        history.push(step);
        merit.push(current.merit);
        if converged || delta < delta_min {
            break;
        }
    }

    let status = if numerical {
        Status::NumericalError
    } else if converged && current.feasible {
        Status::Solved
    } else if converged && best_feasible.is_none() {
        Status::LocallyInfeasible
    } else {
        Status::NotConverged
    };
    let returned = match best_feasible {
        Some(b) if !current.feasible => b,
        _ => current,
    };
    Ok(ScpSolution {
        status,
        converged,
        feasible: returned.feasible,
        n_steps,
        dt: problem.dt,
        terminal,
        state_box: options.state_box,
        cost: returned.cost,
        time_cost: ctx.time_cost(),
        max_abs_control: returned
            .controls
            .iter()
            .map(|u| u.amax())
            .fold(0.0, f64::max),
        terminal_distance: returned.terminal_distance,
        max_state_violation: returned.max_state_violation,
        controls: returned.controls,
        states: returned.states,
        iterations: history.len(),
        penalty: ctx.penalty,
        merit,
        history,
        warm_start: warm_start.kind(),
        warm_start_cost,
        warm_start_feasible,
        exact_zoh: linearizer.is_exact_zoh(),
        solve_time: started.elapsed().as_secs_f64(),
        clarabel_time,
        clarabel_iterations,
    })
}

/// ||u - v||_∞ over the sequence.
fn max_step<const NU: usize>(u: &[SVector<f64, NU>], v: &[SVector<f64, NU>]) -> f64 {
    u.iter()
        .zip(v)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max)
}

/// One convex subproblem's outcome.
struct ModelSolve<const NU: usize> {
    /// Clarabel's status, verbatim.
    status: String,
    /// The controls and the model's objective value, when Clarabel solved it.
    solution: Option<(Vec<SVector<f64, NU>>, f64)>,
    max_virtual: f64,
    solve_time: f64,
    iterations: u32,
}

/// Validate the data; the cost weights.
fn validate<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    options: &ScpOptions,
) -> Result<SVector<f64, NU>, ReferenceError> {
    if n_steps == 0 {
        return Err(ReferenceError::ZeroSteps);
    }
    crate::check_scp_steps(n_steps as f64)?;
    terminal.validate()?;
    let weights = *problem.cost.energy_weights();
    let rho = problem.cost.time_weight();
    if !(rho.is_finite() && rho >= 0.0) {
        return Err(ReferenceError::BadProblem(
            "the time weight must be finite and >= 0",
        ));
    }
    if !(problem.dt.is_finite() && problem.dt > 0.0) {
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
        && finite(problem.state_box.max.as_slice()))
    {
        return Err(ReferenceError::BadProblem(
            "x0, goal and the bounds must be finite",
        ));
    }
    if !(0..NU).all(|i| problem.control_box.min[i] <= problem.control_box.max[i]) {
        return Err(ReferenceError::BadProblem(
            "the control box must have min <= max",
        ));
    }
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(positive(options.penalty)
        && options.max_penalty.is_finite()
        && options.max_penalty >= options.penalty
        && options.virtual_penalty_ratio.is_finite()
        && options.virtual_penalty_ratio >= 1.0
        && positive(options.trust_region)
        && options.min_trust_region.is_finite()
        && options.min_trust_region >= 0.0
        && options.optimality_tol.is_finite()
        && options.step_tol.is_finite()
        && options.feasibility_tol.is_finite()
        && options.feasibility_tol >= 0.0)
    {
        return Err(ReferenceError::BadProblem(
            "SCP options: penalties and the trust region must be finite and > 0, tolerances finite",
        ));
    }
    Ok(weights)
}

/// A control sequence with its re-simulation and merit.
#[derive(Debug, Clone)]
struct Iterate<const NX: usize, const NU: usize> {
    controls: Vec<SVector<f64, NU>>,
    states: Vec<SVector<f64, NX>>,
    /// J from the propagator (s_N).
    cost: f64,
    /// φ = cost + w (terminal excess + Σ box violation).
    merit: f64,
    /// The same with the exact quadrature Σ dt/2 r u^2 for J: the convex model's value at ū.
    model_merit: f64,
    terminal_distance: f64,
    max_state_violation: f64,
    /// The checked states strictly between the knots (index k (m - 1) + j - 1), with face
    /// rows only (empty otherwise).
    between: Vec<SVector<f64, NX>>,
    feasible: bool,
}

/// The data every step needs.
struct Context<'a, const NX: usize, const NU: usize, S: System<NX, NU>> {
    problem: &'a Problem<NX, NU, S>,
    propagator: &'a Propagator<NX, NU, S>,
    terminal: Terminal,
    options: &'a ScpOptions,
    weights: SVector<f64, NU>,
    n: usize,
    /// The current exact-penalty weight w.
    penalty: f64,
    /// Face rows among obstacles (none: plain SCP).
    faces: Option<&'a FaceRows<NX, NU, S>>,
}

/// The states between the knots that the collision rule checks, and which half-planes SCP
/// keeps them outside of: row r asks the state at instant `j` (1..=m; m is the knot x_{k+1})
/// of step `k`, projected onto `axes`, to satisfy normal · p >= offset + margin. The rows are
/// soft (an exact L1 penalty with the state box's weight w, like the state box), so every
/// subproblem is feasible; a returned iterate is `feasible` only when every row holds on its
/// re-simulation to `feasibility_tol`. The in-between states are the collision checker's
/// own (m - 1 chained sub-steps of dt / m of the file's integrator, or the exact zero-order
/// hold); they are linearised by the same chain of variational RK4 sub-steps (exact
/// derivatives of the `rk4` sub-step map; the exact matrices for a linear system).
pub(crate) struct FaceRows<const NX: usize, const NU: usize, S: System<NX, NU>> {
    /// Checked instants per step m.
    pub m: usize,
    /// The collision checker whose in-between states the rows constrain.
    pub checker: CollisionChecker<NX, NU, S>,
    /// How the sub-step map is linearised.
    pub jacobians: BetweenJacobians<NX, NU>,
    /// The rows.
    pub rows: Vec<FaceConstraint>,
}

/// The derivatives of the checked states between the knots with respect to (x_k, u_k).
pub(crate) enum BetweenJacobians<const NX: usize, const NU: usize> {
    /// Constant (E_j, G_j), j = 1..m-1: the exact zero-order hold of a linear system.
    Exact(Vec<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>)>),
    /// Chained variational RK4 sub-steps of `sub_dt`, `substeps` each.
    Chained {
        sub_dt: f64,
        substeps: u32,
        source: JacobianSource,
    },
}

/// One face row of [`FaceRows`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct FaceConstraint {
    /// Step k (0..N).
    pub k: usize,
    /// Instant j = 1..=m of the step (m: the knot x_{k+1}).
    pub j: usize,
    /// The obstacle's plane.
    pub axes: [usize; 2],
    /// The half-plane "outside" (normal · p >= offset).
    pub face: Face,
    /// Extra clearance demanded (state units).
    pub margin: f64,
}

/// The linearised checked state between knots: x(τ) = E x_k + G u_k + d.
type BetweenModel<const NX: usize, const NU: usize> =
    (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>, SVector<f64, NX>);

/// The linearised step k: x_{k+1} = A x_k + B u_k + c.
type StepModel<const NX: usize, const NU: usize> =
    (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>, SVector<f64, NX>);

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Context<'_, NX, NU, S> {
    fn virtual_penalty(&self) -> f64 {
        self.options.virtual_penalty_ratio * self.penalty
    }

    fn clip(&self, u: &SVector<f64, NU>) -> SVector<f64, NU> {
        let b = &self.problem.control_box;
        SVector::from_fn(|i, _| u[i].clamp(b.min[i], b.max[i]))
    }

    /// rho N dt: the time cost, the same for every control sequence of N steps.
    fn time_cost(&self) -> f64 {
        self.problem.cost.time_cost(self.n as f64 * self.problem.dt)
    }

    /// Σ dt/2 u^T diag(r) u + rho N dt: the exact quadrature of J (the constant time cost
    /// leaves the subproblem's minimiser and every merit difference unchanged).
    fn energy(&self, controls: &[SVector<f64, NU>]) -> f64 {
        controls
            .iter()
            .map(|u| 0.5 * self.problem.dt * u.component_mul(u).dot(&self.weights))
            .sum::<f64>()
            + self.time_cost()
    }

    /// Re-simulate `controls`; `None` when the integration fails.
    fn iterate(&self, controls: Vec<SVector<f64, NU>>) -> Option<Iterate<NX, NU>> {
        let roll = self.propagator.rollout(&self.problem.x0, &controls).ok()?;
        let cost = roll[self.n].1;
        let states: Vec<SVector<f64, NX>> = roll.into_iter().map(|(x, _)| x).collect();
        let terminal_distance = (states[self.n] - self.problem.goal).norm();
        let excess = (terminal_distance - self.terminal.radius()).max(0.0);
        let (mut sum, mut max) = (0.0, 0.0f64);
        if self.options.state_box {
            let b = &self.problem.state_box;
            for x in &states[1..] {
                for i in 0..NX {
                    let v = (x[i] - b.max[i]).max(b.min[i] - x[i]).max(0.0);
                    sum += v;
                    max = max.max(v);
                }
            }
        }
        let mut between = Vec::new();
        let (mut face_sum, mut face_max) = (0.0, 0.0f64);
        if let Some(f) = self.faces {
            between.reserve(self.n * (f.m - 1));
            for (k, u) in controls.iter().enumerate() {
                let mut failed = false;
                f.checker.for_each_between(&states[k], u, |x| match x {
                    Some(x) => {
                        between.push(*x);
                        true
                    }
                    None => {
                        failed = true;
                        false
                    }
                });
                if failed || between.len() != (k + 1) * (f.m - 1) {
                    return None;
                }
            }
            for r in &f.rows {
                let x = if r.j == f.m {
                    &states[r.k + 1]
                } else {
                    &between[r.k * (f.m - 1) + r.j - 1]
                };
                let p = [x[r.axes[0]], x[r.axes[1]]];
                let v = (r.margin - r.face.outside_by(p)).max(0.0);
                face_sum += v;
                face_max = face_max.max(v);
            }
        }
        let violation = self.penalty * (excess + sum + face_sum);
        let tol = self.options.feasibility_tol;
        Some(Iterate {
            merit: cost + violation,
            model_merit: self.energy(&controls) + violation,
            cost,
            feasible: excess <= tol && max <= tol && face_max <= tol,
            controls,
            states,
            terminal_distance,
            max_state_violation: max,
            between,
        })
    }

    /// Solve the subproblem of `model` at ū with radius Δ.
    fn solve_model(
        &self,
        l: &Layout<NX, NU>,
        model: &[StepModel<NX, NU>],
        between: &[BetweenModel<NX, NU>],
        ubar: &[SVector<f64, NU>],
        delta: f64,
    ) -> Result<ModelSolve<NU>, ReferenceError> {
        let out = run(&self.subproblem(l, model, between, ubar, delta))?;
        let mut solve = ModelSolve {
            status: format!("{:?}", out.status),
            solution: None,
            max_virtual: f64::NAN,
            solve_time: out.solve_time,
            iterations: out.iterations,
        };
        if !map_status(out.status).is_solved() {
            return Ok(solve);
        }
        let (z, n) = (&out.x, self.n);
        let pairs = move || (0..n).flat_map(|k| (0..NX).map(move |i| (k, i)));
        let controls: Vec<SVector<f64, NU>> = (0..n)
            .map(|k| SVector::from_fn(|i, _| z[l.u(k, i)]))
            .collect();
        let value = self.energy(&controls)
            + self.penalty
                * (z[l.t()]
                    + pairs().map(|(k, i)| z[l.slack(k + 1, i)]).sum::<f64>()
                    + (0..l.faces).map(|r| z[l.face_slack(r)]).sum::<f64>())
            + self.virtual_penalty()
                * pairs()
                    .map(|(k, i)| z[l.nu_plus(k, i)] + z[l.nu_minus(k, i)])
                    .sum::<f64>();
        solve.max_virtual = pairs()
            .map(|(k, i)| (z[l.nu_plus(k, i)] - z[l.nu_minus(k, i)]).abs())
            .fold(0.0, f64::max);
        solve.solution = Some((controls, value));
        Ok(solve)
    }

    /// (A_k, B_k, c_k) along the iterate.
    fn linearise(
        &self,
        lin: &Linearizer<NX, NU, S>,
        it: &Iterate<NX, NU>,
    ) -> Vec<StepModel<NX, NU>> {
        (0..self.n)
            .map(|k| {
                let (a, b) = lin.jacobians(&it.states[k], &it.controls[k]);
                let c = it.states[k + 1] - a * it.states[k] - b * it.controls[k];
                (a, b, c)
            })
            .collect()
    }

    /// (E, G, d) of every checked state between the knots along the iterate (empty without
    /// face rows).
    fn linearise_between(&self, it: &Iterate<NX, NU>) -> Vec<BetweenModel<NX, NU>> {
        let Some(f) = self.faces else {
            return Vec::new();
        };
        let mut out = Vec::with_capacity(self.n * (f.m - 1));
        for k in 0..self.n {
            let (x, u) = (&it.states[k], &it.controls[k]);
            let mut e = SMatrix::<f64, NX, NX>::identity();
            let mut g = SMatrix::<f64, NX, NU>::zeros();
            let mut xi = *x;
            for j in 1..f.m {
                match &f.jacobians {
                    BetweenJacobians::Exact(mats) => (e, g) = mats[j - 1],
                    BetweenJacobians::Chained {
                        sub_dt,
                        substeps,
                        source,
                    } => {
                        let (xn, phi, gamma) = crate::discretize::variational_rk4(
                            &self.problem.system,
                            *source,
                            &xi,
                            u,
                            *sub_dt,
                            *substeps,
                        );
                        (e, g) = (phi * e, phi * g + gamma);
                        xi = xn;
                    }
                }
                let xbar = it.between[k * (f.m - 1) + j - 1];
                out.push((e, g, xbar - e * x - g * u));
            }
        }
        out
    }

    /// The between-knot model with its affine terms re-evaluated at the candidate `c` (the
    /// second-order correction of the face rows).
    fn corrected_between(
        &self,
        between: &[BetweenModel<NX, NU>],
        c: &Iterate<NX, NU>,
    ) -> Vec<BetweenModel<NX, NU>> {
        let Some(f) = self.faces else {
            return Vec::new();
        };
        between
            .iter()
            .enumerate()
            .map(|(idx, (e, g, _))| {
                let k = idx / (f.m - 1);
                (*e, *g, c.between[idx] - e * c.states[k] - g * c.controls[k])
            })
            .collect()
    }

    /// The convex subproblem at ū with trust region Δ.
    fn subproblem(
        &self,
        l: &Layout<NX, NU>,
        model: &[StepModel<NX, NU>],
        between: &[BetweenModel<NX, NU>],
        ubar: &[SVector<f64, NU>],
        delta: f64,
    ) -> Program {
        let (p, n) = (self.problem, self.n);
        let mut rows = Rows::default();
        // Zero cone: x_{k+1} - A_k x_k - B_k u_k - ν+ + ν- = c_k (+ A_0 x_0 for k = 0).
        for (k, (a, b, c)) in model.iter().enumerate() {
            let rhs = if k == 0 { c + a * p.x0 } else { *c };
            for i in 0..NX {
                let state = (k > 0)
                    .then(|| (0..NX).map(move |j| (l.x(k, j), -a[(i, j)])))
                    .into_iter()
                    .flatten();
                let control = (0..NU).map(|j| (l.u(k, j), -b[(i, j)]));
                rows.push(
                    [
                        (l.x(k + 1, i), 1.0),
                        (l.nu_plus(k, i), -1.0),
                        (l.nu_minus(k, i), 1.0),
                    ]
                    .into_iter()
                    .chain(state)
                    .chain(control),
                    rhs[i],
                );
            }
        }
        let n_zero = rows.len();
        // Nonnegative cone: the control box intersected with the trust region.
        let (umin, umax) = (p.control_box.min, p.control_box.max);
        for (k, ub) in ubar.iter().enumerate() {
            for i in 0..NU {
                let hi = umax[i].min(ub[i] + delta);
                let lo = umin[i].max(ub[i] - delta);
                rows.push([(l.u(k, i), 1.0)], hi);
                rows.push([(l.u(k, i), -1.0)], -lo);
            }
        }
        // ν± >= 0.
        for k in 0..n {
            for i in 0..NX {
                rows.push([(l.nu_plus(k, i), -1.0)], 0.0);
                rows.push([(l.nu_minus(k, i), -1.0)], 0.0);
            }
        }
        // The soft state box: σ >= 0, x - σ <= x_max, -x - σ <= -x_min.
        let (xmin, xmax) = (p.state_box.min, p.state_box.max);
        for k in 1..=n {
            for i in 0..NX {
                rows.push([(l.slack(k, i), -1.0)], 0.0);
                if self.options.state_box {
                    rows.push([(l.x(k, i), 1.0), (l.slack(k, i), -1.0)], xmax[i]);
                    rows.push([(l.x(k, i), -1.0), (l.slack(k, i), -1.0)], -xmin[i]);
                }
            }
        }
        // t >= 0.
        rows.push([(l.t(), -1.0)], 0.0);
        // The soft face rows: c · x(τ) + σ_r >= offset + margin, σ_r >= 0, with
        // x(τ) = x_{k+1} at the knot, else E x_k + G u_k + d (x_0 a constant).
        if let Some(f) = self.faces {
            for (r, row) in f.rows.iter().enumerate() {
                let (n0, n1) = (row.face.normal[0], row.face.normal[1]);
                let [a0, a1] = row.axes;
                let rhs = -(row.face.offset + row.margin);
                let slack = (l.face_slack(r), -1.0);
                if row.j == f.m {
                    rows.push(
                        [(l.x(row.k + 1, a0), -n0), (l.x(row.k + 1, a1), -n1), slack],
                        rhs,
                    );
                } else {
                    let (e, g, d) = &between[row.k * (f.m - 1) + row.j - 1];
                    let cx = e.row(a0) * n0 + e.row(a1) * n1;
                    let cu = g.row(a0) * n0 + g.row(a1) * n1;
                    let cd = n0 * d[a0] + n1 * d[a1];
                    let controls = (0..NU).map(|i| (l.u(row.k, i), -cu[i]));
                    if row.k == 0 {
                        rows.push(controls.chain([slack]), rhs + cd + (cx * p.x0)[0]);
                    } else {
                        let states = (0..NX).map(|i| (l.x(row.k, i), -cx[i]));
                        rows.push(controls.chain(states).chain([slack]), rhs + cd);
                    }
                }
                rows.push([slack], 0.0);
            }
        }
        let mut cones = vec![ZeroConeT(n_zero), NonnegativeConeT(rows.len() - n_zero)];
        // Second-order cone: s = (tol + t, x_N - x_goal).
        rows.push([(l.t(), -1.0)], self.terminal.radius());
        for i in 0..NX {
            rows.push([(l.x(n, i), -1.0)], -p.goal[i]);
        }
        cones.push(SecondOrderConeT(NX + 1));

        let idx: Vec<usize> = (0..n)
            .flat_map(|k| (0..NU).map(move |i| l.u(k, i)))
            .collect();
        let vals = (0..n)
            .flat_map(|_| (0..NU).map(|i| p.dt * self.weights[i]))
            .collect();
        let mut q = vec![0.0; l.len()];
        for k in 0..n {
            for i in 0..NX {
                q[l.nu_plus(k, i)] = self.virtual_penalty();
                q[l.nu_minus(k, i)] = self.virtual_penalty();
                q[l.slack(k + 1, i)] = self.penalty;
            }
        }
        q[l.t()] = self.penalty;
        for r in 0..l.faces {
            q[l.face_slack(r)] = self.penalty;
        }
        Program {
            p: CscMatrix::new_from_triplets(l.len(), l.len(), idx.clone(), idx, vals),
            q,
            a: CscMatrix::new_from_triplets(rows.len(), l.len(), rows.i, rows.j, rows.v),
            b: rows.b,
            cones,
        }
    }
}

/// Variable indices of the subproblem: z = (u_0..u_{N-1}, x_1..x_N, ν+_0..ν+_{N-1},
/// ν-_0..ν-_{N-1}, σ_1..σ_N, t, the face rows' slacks).
#[derive(Debug, Clone, Copy)]
struct Layout<const NX: usize, const NU: usize> {
    n: usize,
    /// Face rows (one slack each, after t).
    faces: usize,
}

impl<const NX: usize, const NU: usize> Layout<NX, NU> {
    fn u(&self, k: usize, i: usize) -> usize {
        k * NU + i
    }
    /// k = 1..=N.
    fn x(&self, k: usize, i: usize) -> usize {
        self.n * NU + (k - 1) * NX + i
    }
    fn nu_plus(&self, k: usize, i: usize) -> usize {
        self.n * (NU + NX) + k * NX + i
    }
    fn nu_minus(&self, k: usize, i: usize) -> usize {
        self.n * (NU + 2 * NX) + k * NX + i
    }
    /// k = 1..=N.
    fn slack(&self, k: usize, i: usize) -> usize {
        self.n * (NU + 3 * NX) + (k - 1) * NX + i
    }
    fn t(&self) -> usize {
        self.n * (NU + 4 * NX)
    }
    /// The slack of face row r.
    fn face_slack(&self, r: usize) -> usize {
        self.n * (NU + 4 * NX) + 1 + r
    }
    fn len(&self) -> usize {
        self.n * (NU + 4 * NX) + 1 + self.faces
    }
}
