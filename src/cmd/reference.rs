//! `rrt-control reference`: the optimal references of a problem at a horizon, side by side.

use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use ocp::{Problem, ProblemDefinition, with_problem};
use reference::{QpOptions, Terminal};
use serde::Serialize;

use super::opt;
use rrt_control::budget::Budget;
use rrt_control::compare::PontryaginReference;

/// Which terminal condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TerminalArg {
    /// x(T) = x_goal.
    Exact,
    /// ||x(T) - x_goal|| <= goal_tol, the planner's goal test.
    Ball,
}

/// Which solvers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    /// Pontryagin (closed form, or costate shooting when the bound is active).
    Pmp,
    /// The Clarabel QP on the exact zero-order-hold discretisation (linear systems).
    Qp,
    /// Sequential convex programming from a naive start (zero controls); any system.
    Scp,
    /// Every solver that applies: Pontryagin where the system has it, the QP for a linear
    /// system, SCP for a nonlinear one.
    All,
}

/// Arguments of `reference`.
#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// Problem file, or a name in problems/ (e.g. `oscillator`).
    pub problem: String,
    /// Horizon T in seconds (the QP uses N = round(T / dt) steps).
    #[arg(long, required_unless_present = "best_horizon")]
    pub horizon: Option<f64>,
    /// Terminal condition.
    #[arg(long, value_enum, default_value_t = TerminalArg::Exact)]
    pub terminal: TerminalArg,
    /// Solvers to run.
    #[arg(long, value_enum, default_value_t = SolverArg::All)]
    pub solver: SolverArg,
    /// Also find the best horizon N <= max_iter (minimum of J*_QP over N).
    #[arg(long)]
    pub best_horizon: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Row {
    solver: String,
    status: String,
    steps: Option<usize>,
    horizon: f64,
    /// The optimum (a convex problem's, or a closed bracket's), or the best known cost; empty
    /// for a relaxation.
    cost: Option<f64>,
    /// A certified lower bound on the problem's optimum: the cost itself for a convex problem
    /// solved to optimality, a relaxation's cost among obstacles, the branch and bound's
    /// bound; empty for SCP (a local optimum bounds nothing).
    lower_bound: Option<f64>,
    max_abs_control: Option<f64>,
    solve_seconds: f64,
}

/// Run `reference`.
pub fn run(args: &ReferenceArgs, budget: &Budget) -> Result<ExitCode> {
    let def = super::load(&args.problem)?;
    let code = with_problem!(&def.problem, p => run_typed(&def, p, args))?;
    // The searches stopped at the deadline report "not converged"; say why.
    if budget.expired() {
        eprintln!(
            "unfinished: the --time-limit ran out; a search it stopped shows status \
             not-converged with the best found"
        );
    }
    Ok(code)
}

fn run_typed<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    args: &ReferenceArgs,
) -> Result<ExitCode> {
    let terminal = match args.terminal {
        TerminalArg::Exact => Terminal::Exact,
        TerminalArg::Ball => Terminal::goal_ball(problem.goal_tol),
    };
    let mut rows = Vec::new();
    if let Some(t) = args.horizon {
        if !(t.is_finite() && t > 0.0) {
            bail!("--horizon must be a positive number of seconds (got {t})");
        }
        let steps = (t / problem.dt).round();
        if steps > reference::MAX_STEPS as f64 {
            bail!(
                "--horizon {t} s is {steps:.0} steps of dt = {}, beyond the limit of {} steps \
                 (reference::MAX_STEPS); the longest horizon is {} s",
                problem.dt,
                reference::MAX_STEPS,
                reference::MAX_STEPS as f64 * problem.dt
            );
        }
        let n = steps as usize;
        if n == 0 {
            bail!(
                "--horizon {t} is shorter than half a step (dt = {})",
                problem.dt
            );
        }
        if matches!(args.solver, SolverArg::Pmp | SolverArg::All) {
            match S::pontryagin(problem, t, terminal) {
                Some(sol) => {
                    let sol = sol?;
                    rows.push(Row {
                        solver: format!("pmp ({:?})", sol.method).to_lowercase(),
                        status: sol.status.name().into(),
                        steps: None,
                        horizon: t,
                        cost: sol.cost,
                        lower_bound: sol.cost,
                        max_abs_control: sol.max_abs_control,
                        solve_seconds: sol.solve_time,
                    });
                }
                None if args.solver == SolverArg::Pmp => {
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
        if args.solver == SolverArg::Qp && !linear {
            bail!(
                "{}: system `{}` is nonlinear, so it has no QP reference; use --solver scp",
                def.file.display(),
                problem.system.name()
            );
        }
        if args.solver == SolverArg::Scp || (args.solver == SolverArg::All && !linear) {
            let s = reference::solve_scp(
                problem,
                n,
                terminal,
                &reference::WarmStart::Naive,
                &reference::ScpOptions::default(),
            )
            .with_context(|| {
                format!(
                    "--horizon {t}: SCP over N = {n} steps of dt = {}",
                    problem.dt
                )
            })?;
            rows.push(Row {
                solver: "scp (naive start)".into(),
                status: s.status.name().into(),
                steps: Some(n),
                horizon: n as f64 * problem.dt,
                cost: (s.status.is_solved() && s.feasible).then_some(s.cost),
                lower_bound: None,
                max_abs_control: s.status.is_solved().then_some(s.max_abs_control),
                solve_seconds: s.solve_time,
            });
        }
        if linear && matches!(args.solver, SolverArg::Qp | SolverArg::All) {
            let q = reference::solve_qp(problem, n, terminal, QpOptions { state_box: true })?;
            rows.push(Row {
                solver: "qp".into(),
                status: q.status.name().into(),
                steps: Some(n),
                horizon: n as f64 * problem.dt,
                cost: q.cost,
                lower_bound: q.cost,
                max_abs_control: q.status.is_solved().then_some(q.max_abs_control),
                solve_seconds: q.solve_time,
            });
        }
    }
    if args.best_horizon {
        if problem.system.linear_form().is_none() {
            bail!(
                "{}: --best-horizon needs a linear system (the closed form of J*(N)); `{}` is nonlinear",
                def.file.display(),
                problem.system.name()
            );
        }
        let n_max = problem.max_iter();
        if n_max > reference::MAX_STEPS {
            bail!(
                "{}: --best-horizon searches N <= t_max / dt = {n_max} steps, beyond the limit of \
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
        rows.push(Row {
            solver: "qp best horizon".into(),
            status: b.status.name().into(),
            steps: b.best_steps,
            horizon: b.best_steps.map_or(f64::NAN, |n| n as f64 * problem.dt),
            cost: b.cost,
            lower_bound: b.cost,
            max_abs_control: b.solution.as_ref().map(|s| s.max_abs_control),
            solve_seconds: b.wall_time,
        });
        // With a time weight, the continuous best horizon: Pontryagin's free final time.
        let started = std::time::Instant::now();
        if let Some(free) = rrt_control::compare::free_time_pmp(problem, terminal) {
            let (opt, sol) = free?;
            rows.push(Row {
                solver: "pmp best (free T)".into(),
                status: sol.status.name().into(),
                steps: None,
                horizon: opt.horizon,
                cost: sol.cost,
                lower_bound: sol.cost,
                max_abs_control: sol.max_abs_control,
                solve_seconds: started.elapsed().as_secs_f64(),
            });
        }
    }
    if !problem.obstacles.is_empty() {
        among_obstacles(def, problem, args, terminal, &mut rows)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "references for `{}`, terminal {:?}, dt = {}",
        def.name, args.terminal, problem.dt
    );
    println!(
        "{:<22} {:>13} {:>6} {:>8} {:>12} {:>12} {:>8} {:>11}",
        "solver", "status", "N", "T [s]", "J*", "lower bound", "max|u|", "solve time"
    );
    for r in &rows {
        println!(
            "{:<22} {:>13} {:>6} {:>8.3} {:>12} {:>12} {:>8} {:>8.3} ms",
            r.solver,
            r.status,
            r.steps.map_or("-".into(), |n| n.to_string()),
            r.horizon,
            opt(r.cost, 8),
            opt(r.lower_bound, 8),
            opt(r.max_abs_control, 3),
            1e3 * r.solve_seconds
        );
    }
    let costs: Vec<(&str, f64)> = rows
        .iter()
        .filter(|r| !r.solver.contains("best"))
        .filter_map(|r| r.cost.map(|c| (r.solver.as_str(), c)))
        .collect();
    if let [(a, ja), (b, jb)] = costs[..] {
        println!(
            "difference {a} - {b}: {:.3e} ({:.3e} relative; the QP is piecewise constant over dt)",
            ja - jb,
            (ja - jb) / jb
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Among obstacles: the Pontryagin and QP rows ignore them, so they become relaxations (their
/// cost moves to `lower_bound`); for a linear system the certified global optimum (branch and
/// bound) at the horizon, and over N <= `[collision] best_horizon_max_steps` with
/// `--best-horizon`.
fn among_obstacles<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    args: &ReferenceArgs,
    terminal: Terminal,
    rows: &mut Vec<Row>,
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
        || matches!(args.solver, SolverArg::Pmp | SolverArg::Scp)
    {
        return Ok(());
    }
    let settings = reference::GlobalSettings::default();
    if let Some(t) = args.horizon {
        let n = (t / problem.dt).round() as usize;
        let g = reference::global_optimum(problem, n, terminal, None, &settings)
            .with_context(|| format!("the global optimum at N = {n} among the obstacles"))?;
        rows.push(Row {
            solver: "global (branch and bound)".into(),
            status: g.status.name().into(),
            steps: Some(n),
            horizon: n as f64 * problem.dt,
            cost: g.cost,
            lower_bound: Some(g.lower_bound),
            max_abs_control: max_abs(&g.controls),
            solve_seconds: g.solve_time,
        });
    }
    if args.best_horizon {
        let Some(n_max) = def
            .spec
            .collision
            .as_ref()
            .and_then(|c| c.best_horizon_max_steps)
        else {
            bail!(
                "{}: among obstacles --best-horizon searches N <= `[collision] \
                 best_horizon_max_steps`, which the file does not set",
                def.file.display()
            );
        };
        let b = reference::global_best_horizon(problem, 1..=n_max as usize, terminal, &settings)?;
        rows.push(Row {
            solver: "global best horizon".into(),
            status: b.status.name().into(),
            steps: b.best_steps,
            horizon: b.best_steps.map_or(f64::NAN, |n| n as f64 * problem.dt),
            cost: b.cost,
            lower_bound: Some(b.lower_bound),
            max_abs_control: b.best.as_ref().and_then(|g| max_abs(&g.controls)),
            solve_seconds: b.solve_time,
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
