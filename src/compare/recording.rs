//! The comparison's Rerun recording: scene, tree growth through the planners' observer,
//! references, controls, cost and gap series, and the blueprint (all in `viz`).

use std::cell::RefCell;
use std::collections::HashMap;

use ocp::{CollisionChecker, Problem, System};
use planners::{Observer, PlannerEvent};
use reference::{QpOptions, ScpOptions, Terminal, WarmStart};
use viz::rerun::RecordingStream;
use viz::{Axes, TreeRecorder};

use super::showcase::ShowcaseReferences;

/// A recorder, or nothing when no recording is written.
pub struct MaybeRecorder<'a>(pub Option<TreeRecorder<'a>>);

impl<const NX: usize, const NU: usize> Observer<NX, NU> for MaybeRecorder<'_> {
    fn observe(&mut self, event: &PlannerEvent<'_, NX, NU>) {
        if let Some(r) = &mut self.0 {
            r.observe(event);
        }
    }
}

/// Finishes the showcase's recorders together (`recorders[i]` watched `runs[i]`): a planner
/// that handed back fewer nodes than it added (SST) gets its final tree drawn from its last
/// iteration on (see `viz::TreeRecorder::log_final_tree`), and every cost and gap series is
/// held to the end of the longest run (the end of the `tree_iteration` timeline). Returns
/// that span, from the earliest first solution, for the recording's time selection (`None`
/// if none solved).
pub fn finish_recorders<const NX: usize, const NU: usize>(
    recorders: Vec<TreeRecorder<'_>>,
    runs: &[super::showcase::PlannerRun<NX, NU>],
) -> anyhow::Result<Option<viz::blueprint::TreeSpan>> {
    let end = recorders.iter().map(|r| r.iterations()).max().unwrap_or(0) as u64;
    for (mut r, run) in recorders.into_iter().zip(runs) {
        r.log_final_tree(&run.result.tree)?;
        r.finish_holding_to(end)?;
    }
    Ok(runs
        .iter()
        .filter_map(|r| r.result.first.as_ref().map(|f| f.iteration))
        .min()
        .map(|first| viz::blueprint::TreeSpan {
            first_solution: first as u64,
            end,
        }))
}

/// A tree recorder for `planner` whose gap series is J / J*_QP(N) from `problem`'s start;
/// with obstacles, it also logs each best path's checked states (`phase/checked/<planner>`,
/// the states between its knots that `problem`'s collision rule checks).
pub fn recorder<'a, const NX: usize, const NU: usize, S: System<NX, NU>>(
    rec: &'a RecordingStream,
    problem: &'a Problem<NX, NU, S>,
    planner: &str,
    max_iter: usize,
    axes: Axes,
) -> TreeRecorder<'a> {
    let cache: RefCell<HashMap<usize, Option<f64>>> = RefCell::new(HashMap::new());
    let ball = Terminal::goal_ball(problem.goal_tol);
    let linear = problem.system.linear_form().is_some();
    let mut recorder = TreeRecorder::new(rec, planner, max_iter);
    if !problem.obstacles.is_empty()
        && let Ok(propagator) = problem.propagator()
    {
        recorder = recorder.with_checker(CollisionChecker::new(problem, &propagator));
    }
    recorder
        .with_axes(axes)
        .with_dt(problem.dt)
        .with_reference_cost(move |n| {
            *cache.borrow_mut().entry(n).or_insert_with(|| {
                if linear {
                    reference::solve_qp(problem, n, ball, QpOptions { state_box: true })
                        .ok()
                        .filter(|q| q.status.is_solved())
                        .and_then(|q| q.cost)
                } else {
                    // Nonlinear: SCP from a naive start (a local optimum) per N.
                    reference::solve_scp(
                        problem,
                        n,
                        ball,
                        &WarmStart::Naive,
                        &ScpOptions::default(),
                    )
                    .ok()
                    .filter(|s| s.status.is_solved() && s.feasible)
                    .map(|s| s.cost)
                }
            })
        })
}

/// The polished result of each showcase planner that polishes (`paths` from
/// [`super::figures::showcase_paths`], `runs` the showcase runs in the same order): its path
/// on the phase plane, its controls, and its cost and gap (to the optimum at its own N) as
/// markers, all from the planner's last iteration on (see `viz::tree::log_polished_path`).
pub fn log_polished<const NX: usize, const NU: usize>(
    rec: &RecordingStream,
    paths: &[super::figures::FigurePath<NX, NU>],
    runs: &[super::showcase::PlannerRun<NX, NU>],
    dt: f64,
    axes: Axes,
) -> anyhow::Result<()> {
    for path in paths {
        let Some(polished) = &path.polished else {
            continue;
        };
        let iteration = runs
            .iter()
            .find(|r| r.name == path.planner)
            .map_or(0, |r| r.result.iterations) as u64;
        let points = axes.project_path(&polished.states);
        viz::tree::log_polished_path(rec, &path.planner, iteration, &points)?;
        let components: Vec<Vec<f64>> = (0..NU)
            .map(|k| polished.controls.iter().map(|u| u[k]).collect())
            .collect();
        viz::series::log_polished_control_series(rec, &path.planner, &components, dt)?;
        let gap = path
            .reference
            .as_ref()
            .and_then(|r| r.cost)
            .filter(|j| *j > 0.0)
            .map(|j| polished.cost / j);
        viz::series::log_polished_markers(rec, &path.planner, iteration, polished.cost, gap)?;
    }
    Ok(())
}

/// Log the static scene (with the obstacles of the phase plane, under the tree), the
/// reference trajectories and controls, and the summary (which lists the obstacles of other
/// planes).
pub fn log_static<const NX: usize, const NU: usize, S: System<NX, NU>>(
    rec: &RecordingStream,
    problem: &Problem<NX, NU, S>,
    refs: &ShowcaseReferences<NX, NU>,
    summary_markdown: &str,
    axes: Axes,
) -> anyhow::Result<()> {
    viz::scene::log_scene(rec, &viz::problem::scene_of(problem, axes))?;
    let elsewhere = viz::obstacles::log_obstacles(rec, &problem.obstacles, axes)?;
    if let Some(p) = &refs.pmp_ball {
        // Among obstacles Pontryagin ignores them: a relaxation, named so.
        let name = if problem.obstacles.is_empty() {
            "pontryagin"
        } else {
            "pontryagin_relaxation"
        };
        viz::references::log_pmp(rec, name, p, axes)?;
    }
    for r in refs.ball.iter().filter(|r| r.solved) {
        viz::references::log_discrete(rec, &r.entity_name(), &r.states, &r.controls, r.dt, axes)?;
    }
    if let Some(q) = &refs.qp_best {
        viz::references::log_discrete(
            rec,
            viz::paths::BEST_HORIZON_REFERENCE,
            &q.states,
            &q.controls,
            q.dt,
            axes,
        )?;
    }
    match viz::obstacles::elsewhere_markdown(&elsewhere, &problem.system.state_names()) {
        Some(list) => viz::scene::log_summary(rec, &format!("{summary_markdown}\n\n{list}"))?,
        None => viz::scene::log_summary(rec, summary_markdown)?,
    }
    Ok(())
}

/// The anytime curves of one experiment (median and band lines per planner).
pub fn log_anytime(rec: &RecordingStream, f: &super::AnytimeFigures) -> anyhow::Result<()> {
    for (kind, curves) in [
        (viz::paths::ANYTIME_COST, &f.cost),
        (viz::paths::ANYTIME_RATIO, &f.ratio),
        (viz::paths::ANYTIME_COST_TIME, &f.cost_time),
    ] {
        for c in curves {
            for (stat, values) in [
                ("median", &c.median),
                ("p2.5", &c.lower),
                ("p97.5", &c.upper),
            ] {
                let samples: Vec<(f64, f64)> =
                    c.x.iter().copied().zip(values.iter().copied()).collect();
                viz::series::log_anytime_series(
                    rec,
                    kind,
                    &f.experiment,
                    &c.planner,
                    stat,
                    &samples,
                )?;
            }
        }
    }
    Ok(())
}
