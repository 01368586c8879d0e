//! The showcase: one trial re-run for every planner with full detail (tree, improvements),
//! with the references at its horizon — the data behind the figures and the recording.

use nalgebra::SVector;
use ocp::{Problem, System};
use planners::{Observer, PlanResult, PlannerConfig};
use reference::{PmpSolution, QpOptions, QpSolution, Terminal};

use super::pmp::PontryaginReference;
use super::results::{ReferenceValue, ShowcasePath, ShowcaseRun};
use crate::experiment::{TrialSetup, run_trial_observed};

/// One planner's showcase run.
pub struct PlannerRun<const NX: usize, const NU: usize> {
    /// Planner name.
    pub name: String,
    /// Its full result.
    pub result: PlanResult<NX, NU>,
}

/// The references at the showcase horizon.
pub struct ShowcaseReferences<const NX: usize, const NU: usize> {
    /// QP with the goal ball at N.
    pub qp_ball: Option<QpSolution<NX, NU>>,
    /// Pontryagin with the goal ball at T = N dt.
    pub pmp_ball: Option<PmpSolution>,
    /// The QP at the best horizon (goal ball).
    pub qp_best: Option<QpSolution<NX, NU>>,
    /// The table rows.
    pub values: Vec<ReferenceValue>,
}

fn qp_value<const NX: usize, const NU: usize>(
    q: &QpSolution<NX, NU>,
    terminal: &str,
) -> ReferenceValue {
    ReferenceValue {
        solver: "qp".into(),
        terminal: terminal.into(),
        steps: q.n_steps,
        horizon: q.n_steps as f64 * q.dt,
        status: q.status.name().into(),
        cost: q.cost,
        max_abs_control: q.status.is_solved().then_some(q.max_abs_control),
        solve_seconds: q.solve_time,
    }
}

fn pmp_value(p: &PmpSolution, steps: usize, terminal: &str) -> ReferenceValue {
    ReferenceValue {
        solver: "pmp".into(),
        terminal: terminal.into(),
        steps,
        horizon: p.horizon,
        status: p.status.name().into(),
        cost: p.cost,
        max_abs_control: p.max_abs_control,
        solve_seconds: p.solve_time,
    }
}

/// Solve the references from `start` at `n` steps (and the best horizon).
pub fn references<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    start: SVector<f64, NX>,
    n: usize,
) -> anyhow::Result<ShowcaseReferences<NX, NU>> {
    let p = problem.with_start(start);
    let ball = Terminal::goal_ball(problem.goal_tol);
    let options = QpOptions { state_box: true };
    let qp_ball = reference::solve_qp(&p, n, ball, options)?;
    let qp_exact = reference::solve_qp(&p, n, Terminal::Exact, options)?;
    let t = n as f64 * problem.dt;
    let pmp_ball = S::pontryagin(&p, t, ball).transpose()?;
    let pmp_exact = S::pontryagin(&p, t, Terminal::Exact).transpose()?;
    let search = reference::HorizonSearch {
        max_qps: Some(50),
        confirm_inactive: true,
    };
    let best = reference::best_horizon_with(&p, problem.max_iter(), ball, options, search)?;
    let mut values = vec![qp_value(&qp_exact, "exact"), qp_value(&qp_ball, "ball")];
    if let Some(pe) = &pmp_exact {
        values.push(pmp_value(pe, n, "exact"));
    }
    if let Some(pb) = &pmp_ball {
        values.push(pmp_value(pb, n, "ball"));
    }
    if let Some(qb) = &best.solution {
        let mut v = qp_value(qb, "ball");
        v.solver = "qp (best horizon)".into();
        v.solve_seconds = best.wall_time;
        values.push(v);
    }
    Ok(ShowcaseReferences {
        qp_ball: Some(qp_ball),
        pmp_ball,
        qp_best: best.solution,
        values,
    })
}

/// Re-run `setup` for each planner with `make_observer(planner)` attached.
pub fn run_planners<const NX: usize, const NU: usize, S, O>(
    problem: &Problem<NX, NU, S>,
    planners: &[(String, PlannerConfig)],
    setup: &TrialSetup<NX>,
    mut make_observer: impl FnMut(&str) -> O,
    mut finish_observer: impl FnMut(O) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<PlannerRun<NX, NU>>>
where
    S: System<NX, NU>,
    O: Observer<NX, NU>,
{
    let mut runs = Vec::new();
    for (name, config) in planners {
        let mut observer = make_observer(name);
        let (result, _) = run_trial_observed(problem, config, setup, &mut observer)?;
        finish_observer(observer)?;
        runs.push(PlannerRun {
            name: name.clone(),
            result,
        });
    }
    Ok(runs)
}

/// The serialisable description of the showcase.
pub fn describe<const NX: usize, const NU: usize>(
    experiment: &str,
    setup: &TrialSetup<NX>,
    runs: &[PlannerRun<NX, NU>],
    refs: &ShowcaseReferences<NX, NU>,
) -> ShowcaseRun {
    ShowcaseRun {
        experiment: experiment.to_string(),
        trial: setup.trial,
        seed: setup.seed,
        start: setup.start.iter().copied().collect(),
        paths: runs
            .iter()
            .map(|r| ShowcasePath {
                planner: r.name.clone(),
                steps: r.result.best.as_ref().map(|b| b.steps),
                cost: r.result.best.as_ref().map(|b| b.cost),
                first_iteration: r.result.first.as_ref().map(|f| f.iteration),
                tree_nodes: r.result.tree.len(),
            })
            .collect(),
        references: refs.values.clone(),
    }
}
