//! The showcase: one trial re-run for every planner with full detail (tree, improvements),
//! with the references at its horizon — the data behind the figures and the recording.

use nalgebra::SVector;
use ocp::Problem;
use planners::{Observer, PlanResult};
use reference::{PmpSolution, QpOptions, Terminal};

use super::local_ref::{self, DiscreteRef, ReferenceKind};

use super::results::{ReferenceValue, ShowcasePath, ShowcaseRun};
use crate::experiment::{TrialSetup, run_trial_observed};
use crate::roster::RosterEntry;
use reference::PontryaginReference;

/// One planner's showcase run.
pub struct PlannerRun<const NX: usize, const NU: usize> {
    /// Planner name.
    pub name: String,
    /// Its full result.
    pub result: PlanResult<NX, NU>,
}

/// The references at the showcase horizon.
pub struct ShowcaseReferences<const NX: usize, const NU: usize> {
    /// Discrete optima with the goal ball at N: the QP (linear systems), or SCP from a naive
    /// start and from the first planner's path (nonlinear systems).
    pub ball: Vec<DiscreteRef<NX, NU>>,
    /// Pontryagin with the goal ball at T = N dt, where the system has it.
    pub pmp_ball: Option<PmpSolution<NX, NU>>,
    /// The QP at the best horizon (goal ball), for linear systems; among obstacles the
    /// certified global optimum over N <= `[collision] best_horizon_max_steps` (when set).
    pub qp_best: Option<DiscreteRef<NX, NU>>,
    /// The table rows.
    pub values: Vec<ReferenceValue>,
}

pub fn discrete_value<const NX: usize, const NU: usize>(
    r: &DiscreteRef<NX, NU>,
    terminal: &str,
) -> ReferenceValue {
    ReferenceValue {
        solver: r.label(),
        terminal: terminal.into(),
        steps: r.n_steps,
        horizon: r.n_steps as f64 * r.dt,
        status: r.status.clone(),
        cost: r.cost,
        max_abs_control: r.solved.then_some(r.max_abs_control),
        solve_seconds: r.solve_time,
    }
}

/// A Pontryagin row: `pmp`, or `pmp (relaxation)` when `relaxation` (among obstacles, which
/// it ignores).
pub fn pmp_value<const NX: usize, const NU: usize>(
    p: &PmpSolution<NX, NU>,
    steps: usize,
    terminal: &str,
    relaxation: bool,
) -> ReferenceValue {
    ReferenceValue {
        solver: if relaxation {
            "pmp (relaxation)"
        } else {
            "pmp"
        }
        .into(),
        terminal: terminal.into(),
        steps,
        horizon: p.horizon,
        status: p.status.name().into(),
        cost: p.cost,
        max_abs_control: p.max_abs_control,
        solve_seconds: p.solve_time,
    }
}

/// The references at a fixed horizon of `n` steps from `problem.x0`, goal ball: the QP (or,
/// for a nonlinear system, SCP from a naive start) and Pontryagin where the system has it.
pub fn fixed_horizon_references<
    const NX: usize,
    const NU: usize,
    S: PontryaginReference<NX, NU>,
>(
    problem: &Problem<NX, NU, S>,
    n: usize,
) -> anyhow::Result<Vec<ReferenceValue>> {
    let ball = Terminal::goal_ball(problem.goal_tol);
    let mut values = vec![discrete_value(&local_ref::own_naive(problem, n)?, "ball")];
    if let Some(p) = S::pontryagin(problem, n as f64 * problem.dt, ball).transpose()? {
        values.push(pmp_value(&p, n, "ball", !problem.obstacles.is_empty()));
    }
    Ok(values)
}

/// Solve the references from `start` at `n` steps (and the best horizon, and with a time
/// weight Pontryagin's free final time); `path` is the first planner's best path (the warm
/// start of SCP on a nonlinear system, the first incumbent of the branch and bound).
///
/// Among obstacles, for a linear system, the certified global optimum at `n` (and over N <=
/// `best_horizon_max_steps` for the best horizon) comes first; the QP and Pontryagin, which
/// ignore the obstacles, are labelled relaxations (lower bounds), never the optimum. The
/// global optimum, the local trap and the best horizon are taken from `cache` when the gaps
/// already solved them from `start` (the same certified searches), else solved here.
pub fn references<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    start: SVector<f64, NX>,
    n: usize,
    path: &[SVector<f64, NU>],
    best_horizon_max_steps: Option<usize>,
    cache: Option<&super::obstacle_gaps::GlobalCache<NX, NU>>,
) -> anyhow::Result<ShowcaseReferences<NX, NU>> {
    let p = problem.with_start(start);
    let ball = Terminal::goal_ball(problem.goal_tol);
    let relaxation = !problem.obstacles.is_empty();
    let mut values = Vec::new();
    let mut ball_refs = Vec::new();
    let mut qp_best = None;
    match ReferenceKind::of(problem) {
        ReferenceKind::Qp if relaxation => {
            match cache.and_then(|c| c.own(&start, n)) {
                Some(g) => {
                    ball_refs.push(local_ref::global_of(&g.solution, p.dt));
                    ball_refs.push(local_ref::local_trap_of(&g.local, n, p.dt, g.local_seconds));
                }
                None => {
                    ball_refs.push(local_ref::global(&p, n, ball, Some(path))?);
                    ball_refs.push(local_ref::local_trap(&p, n, ball)?);
                }
            }
            ball_refs.push(local_ref::qp(&p, n, ball)?);
            if let Some(max) = best_horizon_max_steps {
                let b = match cache.and_then(|c| c.best(&start)) {
                    Some(b) => b,
                    None => {
                        let settings = super::obstacle_gaps::settings();
                        reference::global_best_horizon(&p, 1..=max, ball, &settings)?
                    }
                };
                // The search at the best N is the best horizon's optimum.
                if let Some(at_best) = &b.best {
                    let mut g = local_ref::global_of(at_best, p.dt);
                    g.solve_time = b.solve_time;
                    g.status = b.status.name().to_string();
                    qp_best = Some(g);
                }
            }
        }
        ReferenceKind::Qp => {
            let exact = local_ref::qp(&p, n, Terminal::Exact)?;
            values.push(discrete_value(&exact, "exact"));
            ball_refs.push(local_ref::qp(&p, n, ball)?);
            let search = reference::HorizonSearch {
                max_qps: Some(50),
                confirm_inactive: true,
            };
            let options = QpOptions { state_box: true };
            let best = reference::best_horizon_with(&p, problem.max_iter(), ball, options, search)?;
            if let Some(steps) = best.best_steps.filter(|_| best.status.is_solved()) {
                let mut b = local_ref::qp(&p, steps, ball)?;
                b.solve_time = best.wall_time;
                qp_best = Some(b);
            }
        }
        ReferenceKind::Scp => {
            if relaxation && path.len() == n {
                ball_refs.push(local_ref::scp_among_obstacles(&p, n, ball, path)?);
            }
            ball_refs.push(local_ref::scp(&p, n, ball, None)?);
            // Among obstacles SCP from the path that ignores them bounds nothing and is a
            // long solve: only the run that holds the path's class (above) is shown.
            if path.len() == n && !relaxation {
                ball_refs.push(local_ref::scp(&p, n, ball, Some(path))?);
            }
        }
    }
    values.extend(ball_refs.iter().map(|r| discrete_value(r, "ball")));
    let t = n as f64 * problem.dt;
    let pmp_ball = S::pontryagin(&p, t, ball).transpose()?;
    let pmp_exact = S::pontryagin(&p, t, Terminal::Exact).transpose()?;
    if let Some(pe) = &pmp_exact {
        values.push(pmp_value(pe, n, "exact", relaxation));
    }
    if let Some(pb) = &pmp_ball {
        values.push(pmp_value(pb, n, "ball", relaxation));
    }
    if let Some(qb) = &qp_best {
        let mut v = discrete_value(qb, "ball");
        v.solver = if qb.is_reference() && relaxation {
            "global (best horizon)"
        } else {
            "qp (best horizon)"
        }
        .into();
        values.push(v);
    }
    // With a time weight: Pontryagin over the free final time, the continuous best horizon.
    if let Some(free) = super::pmp_free_time::free_time_pmp(&p, ball).transpose()? {
        let (opt, sol) = free;
        let steps = (opt.horizon / problem.dt).round() as usize;
        let mut v = pmp_value(&sol, steps, "ball", relaxation);
        v.solver = if relaxation {
            "pmp (free time, relaxation)"
        } else {
            "pmp (free time)"
        }
        .into();
        values.push(v);
    }
    Ok(ShowcaseReferences {
        ball: ball_refs,
        pmp_ball,
        qp_best,
        values,
    })
}

/// Re-run `setup` for each planner with `make_observer(planner)` attached.
pub fn run_planners<const NX: usize, const NU: usize, O>(
    planners: &[&RosterEntry<NX, NU>],
    setup: &TrialSetup<NX>,
    mut make_observer: impl FnMut(&RosterEntry<NX, NU>) -> O,
    mut finish_observer: impl FnMut(O) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<PlannerRun<NX, NU>>>
where
    O: Observer<NX, NU>,
{
    let mut runs = Vec::new();
    for planner in planners {
        crate::cancel::check()?;
        let mut observer = make_observer(planner);
        let (result, _) = run_trial_observed(
            planner.planner.as_ref(),
            &planner.entry.termination,
            setup,
            &mut observer,
        );
        finish_observer(observer)?;
        runs.push(PlannerRun {
            name: planner.name.clone(),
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
