//! The experiment runner: seeded trials of named planners, in parallel, reproducibly.
//!
//! Trial k of an experiment uses planner seed `trial_seed(seed, k)` and, for random starts,
//! a start drawn from a generator seeded with `trial_seed(seed ^ START_STREAM, k)`; every
//! planner of the experiment sees the same starts. Results do not depend on thread count.

use std::time::Instant;

use anyhow::{Result, bail};
use nalgebra::SVector;
use ocp::spec::{ExperimentSpec, StartsSpec};
use ocp::{Problem, ProblemDefinition, System};
use planners::{DynPlanner, NoObserver, Observer, PlanResult, StopReason, Termination};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::budget::Budget;
use crate::progress::Progress;
use crate::roster::RosterEntry;
use crate::stats::{Proportion, Summary};

/// Separates the start-state stream from the planner stream.
const START_STREAM: u64 = 0x5354_4152_5453_0001;

/// One trial's outcome (a row of trials.csv).
#[derive(Debug, Clone, Serialize)]
pub struct TrialRecord {
    /// Experiment name.
    pub experiment: String,
    /// Planner configuration name.
    pub planner: String,
    /// Trial index k.
    pub trial: u64,
    /// The planner's seed.
    pub seed: u64,
    /// Start state.
    pub start: Vec<f64>,
    /// Whether a path reached the goal ball.
    pub success: bool,
    /// 1-based iteration of the first solution.
    pub first_iteration: Option<usize>,
    /// Steps of the first solution.
    pub first_steps: Option<usize>,
    /// Cost of the first solution.
    pub first_cost: Option<f64>,
    /// Steps of the best solution at the end.
    pub best_steps: Option<usize>,
    /// Cost of the best solution at the end.
    pub best_cost: Option<f64>,
    /// Iterations run.
    pub iterations: usize,
    /// Nodes in the final tree.
    pub tree_nodes: usize,
    /// Wall time of the plan (s).
    pub seconds: f64,
    /// Why the plan stopped (also the `status` of the OMPL export).
    pub stop_reason: StopReason,
    /// Whether the command's `--time-limit` cut the plan short or left it unstarted: the
    /// trial is reported but left out of the summaries and checks.
    pub unfinished: bool,
    /// Every improvement of the best cost (the anytime curve); not a column of trials.csv.
    #[serde(skip)]
    pub history: Vec<planners::Improvement>,
    /// The best path polished at its own horizon, for planners with `polish = true`.
    pub polished: Option<crate::polish::Polished>,
    /// For a nonlinear system: SCP at the best path's N warm-started from that path (a local
    /// optimum near it; one half of the own-horizon reference, see `compare::local_ref`).
    pub scp_from_path: Option<f64>,
    /// Among obstacles, what the comparison needs of the best path (see [`ObstaclePath`]);
    /// `None` without obstacles or without a path. Not a column of trials.csv.
    #[serde(skip)]
    pub obstacle_path: Option<ObstaclePath>,
}

/// The best path of a trial among obstacles: its controls (the global reference's first
/// incumbent), its winding angles about each obstacle (its homotopy class, see
/// `compare::homotopy`) and its deepest penetration at
/// [`ocp::obstacles::DENSE_RECHECK_FACTOR`] times the checked instants.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstaclePath {
    /// u_0..u_{N-1}, each NU entries.
    pub controls: Vec<Vec<f64>>,
    /// Winding angle (radians) about each obstacle, in file order.
    pub winding: Vec<f64>,
    /// Deepest penetration into an obstacle found by the dense re-check (0: none).
    pub penetration: f64,
}

impl ObstaclePath {
    /// The figures of `path` (found from `problem.x0`).
    pub fn of<const NX: usize, const NU: usize, S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        path: &planners::Solution<NX, NU>,
    ) -> Option<Self> {
        let propagator = problem.propagator().ok()?;
        let dense = ocp::CollisionChecker::with_checks(
            problem,
            &propagator,
            problem.obstacles.checks_per_step() * ocp::obstacles::DENSE_RECHECK_FACTOR,
        );
        Some(Self {
            controls: path
                .controls
                .iter()
                .map(|u| u.iter().copied().collect())
                .collect(),
            winding: crate::compare::homotopy::winding_angles(&problem.obstacles, &path.states),
            penetration: dense.path_penetration(&path.states, &path.controls),
        })
    }
}

/// One trial's start and seeds.
#[derive(Debug, Clone, Copy)]
pub struct TrialSetup<const NX: usize> {
    /// Trial index.
    pub trial: u64,
    /// Planner seed.
    pub seed: u64,
    /// Start state.
    pub start: SVector<f64, NX>,
}

/// The starts and seeds of an experiment's trials; an error when no start outside the goal
/// ball is found in [`crate::guard::MAX_START_DRAWS`] draws.
pub fn trial_setups<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    exp: &ExperimentSpec,
    trials: u64,
) -> Result<Vec<TrialSetup<NX>>> {
    (0..trials)
        .map(|k| {
            let start = match exp.starts {
                StartsSpec::X0 => problem.x0,
                StartsSpec::Uniform => {
                    let mut rng =
                        ChaCha8Rng::seed_from_u64(planners::trial_seed(exp.seed ^ START_STREAM, k));
                    crate::guard::start_outside_goal(problem, &mut rng, k)?
                }
            };
            Ok(TrialSetup {
                trial: k,
                seed: planners::trial_seed(exp.seed, k),
                start,
            })
        })
        .collect()
}

/// The planner names an experiment runs.
pub fn experiment_planners(def: &ProblemDefinition, exp: &ExperimentSpec) -> Vec<String> {
    exp.planners
        .clone()
        .unwrap_or_else(|| def.spec.planners.keys().cloned().collect())
}

/// The named experiment of the problem file.
pub fn experiment<'a>(def: &'a ProblemDefinition, name: &str) -> Result<&'a ExperimentSpec> {
    match def.spec.experiments.get(name) {
        Some(e) => Ok(e),
        None => {
            let known: Vec<&str> = def.spec.experiments.keys().map(String::as_str).collect();
            bail!(
                "{}: no experiment `{name}` in [experiments] (known: {})",
                def.file.display(),
                if known.is_empty() {
                    "none".into()
                } else {
                    known.join(", ")
                }
            )
        }
    }
}

/// Run one trial of `planner` until `termination`, with an observer; returns the result and
/// the wall time of the plan (s).
pub fn run_trial_observed<const NX: usize, const NU: usize>(
    planner: &dyn DynPlanner<NX, NU>,
    termination: &Termination,
    setup: &TrialSetup<NX>,
    observer: &mut dyn Observer<NX, NU>,
) -> (PlanResult<NX, NU>, f64) {
    let t0 = Instant::now();
    let result = planner.plan_dyn(&setup.start, setup.seed, termination, observer);
    (result, t0.elapsed().as_secs_f64())
}

/// Run one trial; returns the result and the wall time of the plan (s).
pub fn run_trial<const NX: usize, const NU: usize>(
    planner: &dyn DynPlanner<NX, NU>,
    termination: &Termination,
    setup: &TrialSetup<NX>,
) -> (PlanResult<NX, NU>, f64) {
    run_trial_observed(planner, termination, setup, &mut NoObserver)
}

/// A trial's record from its result.
pub fn record<const NX: usize, const NU: usize>(
    experiment: &str,
    planner: &str,
    setup: &TrialSetup<NX>,
    result: &PlanResult<NX, NU>,
    seconds: f64,
) -> TrialRecord {
    TrialRecord {
        experiment: experiment.to_string(),
        planner: planner.to_string(),
        trial: setup.trial,
        seed: setup.seed,
        start: setup.start.iter().copied().collect(),
        success: result.best.is_some(),
        first_iteration: result.first.as_ref().map(|f| f.iteration),
        first_steps: result.first.as_ref().map(|f| f.steps),
        first_cost: result.first.as_ref().map(|f| f.cost),
        best_steps: result.best.as_ref().map(|b| b.steps),
        best_cost: result.best.as_ref().map(|b| b.cost),
        iterations: result.iterations,
        tree_nodes: result.tree.len(),
        seconds,
        stop_reason: result.stop_reason,
        unfinished: result.stop_reason == StopReason::Deadline,
        history: result.history.clone(),
        polished: None,
        scp_from_path: None,
        obstacle_path: None,
    }
}

/// [`record`], with the best path polished (see [`crate::polish`]) when `polish` is set,
/// and for a nonlinear system the SCP reference warm-started from the path.
#[allow(clippy::too_many_arguments)]
pub fn record_polished<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    experiment: &str,
    planner: &str,
    polish: bool,
    setup: &TrialSetup<NX>,
    result: &PlanResult<NX, NU>,
    seconds: f64,
) -> TrialRecord {
    let mut r = record(experiment, planner, setup, result, seconds);
    let Some(best) = &result.best else { return r };
    let p = problem.with_start(setup.start);
    if !p.obstacles.is_empty() {
        r.obstacle_path = ObstaclePath::of(&p, best);
    }
    if polish {
        r.polished = Some(crate::polish::polish(&p, best));
    }
    if p.system.linear_form().is_none() {
        r.scp_from_path = match &r.polished {
            // The polish of a nonlinear path is this very SCP run.
            Some(x) if x.solver == crate::compare::ReferenceKind::Scp && x.accepted => Some(x.cost),
            _ => reference::solve_scp(
                &p,
                best.steps,
                reference::Terminal::goal_ball(p.goal_tol),
                &reference::WarmStart::Controls(best.controls.clone()),
                &reference::ScpOptions::default(),
            )
            .ok()
            .filter(|s| s.status.is_solved() && s.feasible)
            .map(|s| s.cost),
        };
    }
    r
}

/// Run every trial of one planner in parallel, each stopped at the budget's deadline too
/// (trials after it are not started: `StopReason::Deadline`, 0 iterations); `post` maps
/// each result to a record (it may compute more, e.g. gaps) and runs on the worker thread.
pub fn run_planner_trials<const NX: usize, const NU: usize, R, F>(
    planner: &RosterEntry<NX, NU>,
    setups: &[TrialSetup<NX>],
    budget: &Budget,
    progress: &Progress,
    post: F,
) -> Vec<R>
where
    R: Send,
    F: Fn(&TrialSetup<NX>, &PlanResult<NX, NU>, f64) -> R + Sync,
{
    setups
        .par_iter()
        .map(|setup| {
            let termination = budget.trial_termination(&planner.entry.termination);
            let (result, seconds) = run_trial(planner.planner.as_ref(), &termination, setup);
            let r = post(setup, &result, seconds);
            progress.tick();
            r
        })
        .collect()
}

/// Aggregate figures of one planner in one experiment.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerSummary {
    /// Experiment name.
    pub experiment: String,
    /// Planner configuration name.
    pub planner: String,
    /// Success rate and its 95% Wilson interval, over the finished trials.
    pub success: Proportion,
    /// Trials the command's `--time-limit` cut short or left unstarted (not counted).
    pub unfinished: usize,
    /// Iterations to the first solution, among successes.
    pub first_iteration: Option<Summary>,
    /// Steps of the first solution, among successes.
    pub first_steps: Option<Summary>,
    /// Cost of the first solution, among successes.
    pub first_cost: Option<Summary>,
    /// Cost of the best solution at the end, among successes.
    pub best_cost: Option<Summary>,
    /// Total wall time of all plans (s), summed over trials.
    pub plan_seconds: f64,
}

impl PlannerSummary {
    /// Summarise the finished records of one (experiment, planner).
    pub fn of(experiment: &str, planner: &str, records: &[TrialRecord]) -> Self {
        let finished: Vec<&TrialRecord> = records.iter().filter(|r| !r.unfinished).collect();
        let ok: Vec<&TrialRecord> = finished.iter().copied().filter(|r| r.success).collect();
        let col = |f: &dyn Fn(&TrialRecord) -> Option<f64>| {
            Summary::of(&ok.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
        };
        Self {
            experiment: experiment.to_string(),
            planner: planner.to_string(),
            success: Proportion::wilson(ok.len(), finished.len()),
            unfinished: records.len() - finished.len(),
            first_iteration: col(&|r| r.first_iteration.map(|v| v as f64)),
            first_steps: col(&|r| r.first_steps.map(|v| v as f64)),
            first_cost: col(&|r| r.first_cost),
            best_cost: col(&|r| r.best_cost),
            plan_seconds: records.iter().map(|r| r.seconds).sum(),
        }
    }
}
