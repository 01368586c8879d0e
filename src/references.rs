//! The optimal references of a problem at one horizon and at the best horizon, side by side:
//! the rows of `rrt-control reference` (and of the Python package's `Problem.reference`),
//! each with its trajectory.
//!
//! Pontryagin where the system has it, the Clarabel QP for a linear system, SCP for a
//! nonlinear one; among obstacles Pontryagin and the QP become relaxations (their cost moves
//! to `lower_bound`) beside the certified global optimum (branch and bound) of a linear system.

use anyhow::{Context, Result, bail};
use ocp::{Problem, ProblemDefinition};
use reference::{QpOptions, Terminal};
use serde::Serialize;

use crate::compare::PontryaginReference;

/// Which solvers a request runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solvers {
    /// Pontryagin (closed form, or costate shooting when the bound is active).
    Pmp,
    /// The Clarabel QP on the exact zero-order-hold discretisation (linear systems).
    Qp,
    /// Sequential convex programming from a naive start (zero controls); any system.
    Scp,
    /// Every solver that applies.
    All,
}

impl Solvers {
    /// The solvers by name: `pmp`, `qp`, `scp` or `all`.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "pmp" => Self::Pmp,
            "qp" => Self::Qp,
            "scp" => Self::Scp,
            "all" => Self::All,
            _ => return None,
        })
    }
}

/// What to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceRequest {
    /// Horizon T in seconds (the QP uses N = round(T / dt) steps).
    pub horizon: Option<f64>,
    /// The goal ball ||x(T) - x_goal|| <= goal_tol (the planner's goal test) instead of
    /// x(T) = x_goal.
    pub ball: bool,
    /// Which solvers.
    pub solvers: Solvers,
    /// Also the best horizon N <= max_iter (minimum of J*_QP over N).
    pub best_horizon: bool,
}

/// A reference's trajectory: for the discrete solvers x_0..x_N at k dt and u_0..u_{N-1}
/// (u_k held on [k dt, (k+1) dt)); for Pontryagin its samples, x(t) and u(t) at each time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Times (s) of the states.
    pub times: Vec<f64>,
    /// States, NX values each.
    pub states: Vec<Vec<f64>>,
    /// Controls, NU values each.
    pub controls: Vec<Vec<f64>>,
}

/// One row: a solver's answer (the JSON of `rrt-control reference --json`, less the
/// trajectory).
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceRow {
    /// Solver (and method).
    pub solver: String,
    /// Status name.
    pub status: String,
    /// N (discrete solvers).
    pub steps: Option<usize>,
    /// T (s).
    pub horizon: f64,
    /// The optimum (a convex problem's, or a closed bracket's), or the best known cost; empty
    /// for a relaxation.
    pub cost: Option<f64>,
    /// A certified lower bound on the problem's optimum: the cost itself for a convex problem
    /// solved to optimality, a relaxation's cost among obstacles, the branch and bound's
    /// bound; empty for SCP (a local optimum bounds nothing).
    pub lower_bound: Option<f64>,
    /// max |u|.
    pub max_abs_control: Option<f64>,
    /// Solve time (s).
    pub solve_seconds: f64,
    /// The trajectory, when the solver returned one.
    #[serde(skip)]
    pub trajectory: Option<Trajectory>,
}

fn rows_of<const N: usize>(v: &[nalgebra::SVector<f64, N>]) -> Vec<Vec<f64>> {
    v.iter().map(|x| x.iter().copied().collect()).collect()
}

fn discrete<const NX: usize, const NU: usize>(
    dt: f64,
    states: &[nalgebra::SVector<f64, NX>],
    controls: &[nalgebra::SVector<f64, NU>],
) -> Option<Trajectory> {
    (!states.is_empty()).then(|| Trajectory {
        times: (0..states.len()).map(|k| k as f64 * dt).collect(),
        states: rows_of(states),
        controls: rows_of(controls),
    })
}

fn sampled<const NX: usize, const NU: usize>(
    samples: &[reference::PmpSample<NX, NU>],
) -> Option<Trajectory> {
    (!samples.is_empty()).then(|| Trajectory {
        times: samples.iter().map(|s| s.t).collect(),
        states: samples
            .iter()
            .map(|s| s.x.iter().copied().collect())
            .collect(),
        controls: samples
            .iter()
            .map(|s| s.u.iter().copied().collect())
            .collect(),
    })
}

/// The references `request` asks for, of `problem` (the typed problem of `def`).
pub fn reference_rows<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    request: &ReferenceRequest,
) -> Result<Vec<ReferenceRow>> {
    let terminal = if request.ball {
        Terminal::goal_ball(problem.goal_tol)
    } else {
        Terminal::Exact
    };
    let solvers = request.solvers;
    let mut rows = Vec::new();
    if request.horizon.is_none() && !request.best_horizon {
        bail!("give a horizon, or ask for the best horizon");
    }
    if let Some(t) = request.horizon {
        if !(t.is_finite() && t > 0.0) {
            bail!("horizon must be a positive number of seconds (got {t})");
        }
        let steps = (t / problem.dt).round();
        if steps > reference::MAX_STEPS as f64 {
            bail!(
                "horizon {t} s is {steps:.0} steps of dt = {}, beyond the limit of {} steps \
                 (reference::MAX_STEPS); the longest horizon is {} s",
                problem.dt,
                reference::MAX_STEPS,
                reference::MAX_STEPS as f64 * problem.dt
            );
        }
        let n = steps as usize;
        if n == 0 {
            bail!(
                "horizon {t} is shorter than half a step (dt = {})",
                problem.dt
            );
        }
        if matches!(solvers, Solvers::Pmp | Solvers::All) {
            match S::pontryagin(problem, t, terminal) {
                Some(sol) => {
                    let sol = sol?;
                    rows.push(ReferenceRow {
                        solver: format!("pmp ({:?})", sol.method).to_lowercase(),
                        status: sol.status.name().into(),
                        steps: None,
                        horizon: t,
                        cost: sol.cost,
                        lower_bound: sol.cost,
                        max_abs_control: sol.max_abs_control,
                        solve_seconds: sol.solve_time,
                        trajectory: sampled(&sol.samples),
                    });
                }
                None if solvers == Solvers::Pmp => {
                    bail!(
                        "{}: system `{}` has no Pontryagin reference",
                        def.file.display(),
                        def.name
                    )
                }
                None => {}
            }
        }
        let linear = problem.system.linear_form().is_some();
        if solvers == Solvers::Qp && !linear {
            bail!(
                "{}: system `{}` is nonlinear, so it has no QP reference; use the scp solver",
                def.file.display(),
                problem.system.name()
            );
        }
        if solvers == Solvers::Scp || (solvers == Solvers::All && !linear) {
            let s = reference::solve_scp(
                problem,
                n,
                terminal,
                &reference::WarmStart::Naive,
                &reference::ScpOptions::default(),
            )
            .with_context(|| {
                format!("horizon {t}: SCP over N = {n} steps of dt = {}", problem.dt)
            })?;
            rows.push(ReferenceRow {
                solver: "scp (naive start)".into(),
                status: s.status.name().into(),
                steps: Some(n),
                horizon: n as f64 * problem.dt,
                cost: (s.status.is_solved() && s.feasible).then_some(s.cost),
                lower_bound: None,
                max_abs_control: s.status.is_solved().then_some(s.max_abs_control),
                solve_seconds: s.solve_time,
                trajectory: discrete(problem.dt, &s.states, &s.controls),
            });
        }
        if linear && matches!(solvers, Solvers::Qp | Solvers::All) {
            let q = reference::solve_qp(problem, n, terminal, QpOptions { state_box: true })?;
            rows.push(ReferenceRow {
                solver: "qp".into(),
                status: q.status.name().into(),
                steps: Some(n),
                horizon: n as f64 * problem.dt,
                cost: q.cost,
                lower_bound: q.cost,
                max_abs_control: q.status.is_solved().then_some(q.max_abs_control),
                solve_seconds: q.solve_time,
                trajectory: discrete(problem.dt, &q.states, &q.controls),
            });
        }
    }
    if request.best_horizon {
        best_horizon_rows(def, problem, terminal, &mut rows)?;
    }
    if !problem.obstacles.is_empty() {
        among_obstacles(def, problem, request, terminal, &mut rows)?;
    }
    Ok(rows)
}

/// The best horizon N <= max_iter of the QP, and with a time weight Pontryagin's free final
/// time.
fn best_horizon_rows<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    terminal: Terminal,
    rows: &mut Vec<ReferenceRow>,
) -> Result<()> {
    if problem.system.linear_form().is_none() {
        bail!(
            "{}: the best horizon needs a linear system (the closed form of J*(N)); `{}` is nonlinear",
            def.file.display(),
            problem.system.name()
        );
    }
    let n_max = problem.max_iter();
    if n_max > reference::MAX_STEPS {
        bail!(
            "{}: the best horizon searches N <= t_max / dt = {n_max} steps, beyond the limit of \
             {} (reference::MAX_STEPS)",
            def.file.display(),
            reference::MAX_STEPS
        );
    }
    let b = reference::best_horizon_with(
        problem,
        n_max,
        terminal,
        QpOptions { state_box: true },
        reference::HorizonSearch {
            max_qps: Some(reference::MAX_BEST_HORIZON_QPS),
            confirm_inactive: true,
        },
    )?;
    rows.push(ReferenceRow {
        solver: "qp best horizon".into(),
        status: b.status.name().into(),
        steps: b.best_steps,
        horizon: b.best_steps.map_or(f64::NAN, |n| n as f64 * problem.dt),
        cost: b.cost,
        lower_bound: b.cost,
        max_abs_control: b.solution.as_ref().map(|s| s.max_abs_control),
        solve_seconds: b.wall_time,
        trajectory: b
            .solution
            .as_ref()
            .and_then(|s| discrete(problem.dt, &s.states, &s.controls)),
    });
    // With a time weight, the continuous best horizon: Pontryagin's free final time.
    let started = std::time::Instant::now();
    if let Some(free) = crate::compare::free_time_pmp(problem, terminal) {
        let (opt, sol) = free?;
        rows.push(ReferenceRow {
            solver: "pmp best (free T)".into(),
            status: sol.status.name().into(),
            steps: None,
            horizon: opt.horizon,
            cost: sol.cost,
            lower_bound: sol.cost,
            max_abs_control: sol.max_abs_control,
            solve_seconds: started.elapsed().as_secs_f64(),
            trajectory: sampled(&sol.samples),
        });
    }
    Ok(())
}

/// Among obstacles: the Pontryagin and QP rows ignore them, so they become relaxations (their
/// cost moves to `lower_bound`); for a linear system the certified global optimum (branch and
/// bound) at the horizon, and over N <= `[collision] best_horizon_max_steps` with the best
/// horizon.
fn among_obstacles<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    request: &ReferenceRequest,
    terminal: Terminal,
    rows: &mut Vec<ReferenceRow>,
) -> Result<()> {
    for r in rows.iter_mut() {
        if r.solver.starts_with("scp") {
            r.solver.push_str(" (ignores obstacles)");
            r.cost = None;
            continue;
        }
        r.solver.push_str(" (relaxation)");
        r.lower_bound = r.cost.take();
    }
    if problem.system.linear_form().is_none()
        || matches!(request.solvers, Solvers::Pmp | Solvers::Scp)
    {
        return Ok(());
    }
    let settings = reference::GlobalSettings::default();
    if let Some(t) = request.horizon {
        let n = (t / problem.dt).round() as usize;
        let g = reference::global_optimum(problem, n, terminal, None, &settings)
            .with_context(|| format!("the global optimum at N = {n} among the obstacles"))?;
        rows.push(ReferenceRow {
            solver: "global (branch and bound)".into(),
            status: g.status.name().into(),
            steps: Some(n),
            horizon: n as f64 * problem.dt,
            cost: g.cost,
            lower_bound: Some(g.lower_bound),
            max_abs_control: max_abs(&g.controls),
            solve_seconds: g.solve_time,
            trajectory: discrete(problem.dt, &g.states, &g.controls),
        });
    }
    if request.best_horizon {
        let Some(n_max) = def
            .spec
            .collision
            .as_ref()
            .and_then(|c| c.best_horizon_max_steps)
        else {
            bail!(
                "{}: among obstacles the best horizon searches N <= `[collision] \
                 best_horizon_max_steps`, which the file does not set",
                def.file.display()
            );
        };
        let b = reference::global_best_horizon(problem, 1..=n_max as usize, terminal, &settings)?;
        rows.push(ReferenceRow {
            solver: "global best horizon".into(),
            status: b.status.name().into(),
            steps: b.best_steps,
            horizon: b.best_steps.map_or(f64::NAN, |n| n as f64 * problem.dt),
            cost: b.cost,
            lower_bound: Some(b.lower_bound),
            max_abs_control: b.best.as_ref().and_then(|g| max_abs(&g.controls)),
            solve_seconds: b.solve_time,
            trajectory: b
                .best
                .as_ref()
                .and_then(|g| discrete(problem.dt, &g.states, &g.controls)),
        });
    }
    Ok(())
}

fn max_abs<const NU: usize>(controls: &[nalgebra::SVector<f64, NU>]) -> Option<f64> {
    controls
        .iter()
        .flat_map(|u| u.iter().map(|v| v.abs()))
        .reduce(f64::max)
}
