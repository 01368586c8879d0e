//! `rrt-control reference`: the optimal references of a problem at a horizon, side by side.

use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, ValueEnum};
use ocp::{Problem, ProblemDefinition, with_problem};

use super::opt;
use rrt_control::budget::Budget;
use rrt_control::compare::PontryaginReference;
use rrt_control::references::{ReferenceRequest, Solvers, reference_rows};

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
    let request = ReferenceRequest {
        horizon: args.horizon,
        ball: args.terminal == TerminalArg::Ball,
        solvers: match args.solver {
            SolverArg::Pmp => Solvers::Pmp,
            SolverArg::Qp => Solvers::Qp,
            SolverArg::Scp => Solvers::Scp,
            SolverArg::All => Solvers::All,
        },
        best_horizon: args.best_horizon,
    };
    let rows = reference_rows(def, problem, &request)?;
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
