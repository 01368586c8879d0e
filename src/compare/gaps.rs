//! Gaps: each successful trial's cost against the QP optimum at its own horizon and at the
//! best horizon, from the same start, with the same goal ball and bounds.

use std::collections::HashMap;

use ocp::{Problem, System};
use rayon::prelude::*;
use reference::{QpOptions, Terminal};

use super::local_ref;
use super::results::{AnytimePoint, TrialRow};
use crate::experiment::TrialRecord;

/// A QP optimum at or below this is zero to solver precision (the free motion reaches the
/// goal ball): a ratio against it says nothing, so none is formed and the trial is counted.
pub const ZERO_OPTIMUM: f64 = 1e-9;

/// QP figures of one (start, N).
#[derive(Debug, Clone)]
struct OwnQp {
    cost: Option<f64>,
    status: String,
}

/// Best horizon of one start.
#[derive(Debug, Clone, Copy)]
struct Best {
    steps: Option<usize>,
    cost: Option<f64>,
    status: reference::Status,
}

/// The per-trial best-horizon search: the closed form where the bounds are inactive at the
/// unconstrained optimum (exact, no QP needed), else at most this many QPs; a start whose
/// minimum is not proven within the budget is reported as unresolved, not guessed.
pub const BEST_HORIZON_QPS: usize = 0;

fn start_key(start: &[f64]) -> Vec<u64> {
    start.iter().map(|v| v.to_bits()).collect()
}

/// The anytime curve of a trial: each improvement of `history` with `reference(h)` (the
/// reference at its N, if any) and its ratio (none against a zero optimum). Shared by every
/// kind of gap.
pub(super) fn anytime_points(
    history: &[planners::Improvement],
    mut reference: impl FnMut(&planners::Improvement) -> Option<f64>,
) -> Vec<AnytimePoint> {
    history
        .iter()
        .map(|h| {
            let qp = reference(h);
            AnytimePoint {
                iteration: h.iteration,
                seconds: h.seconds,
                cost: h.cost,
                steps: h.steps,
                connected_steps: h.connected_steps,
                qp_own: qp,
                ratio_own: qp.filter(|j| *j > ZERO_OPTIMUM).map(|j| h.cost / j),
            }
        })
        .collect()
}

/// What the gaps among obstacles need beyond the problem.
#[derive(Debug, Clone, Copy, Default)]
pub struct ObstacleGapOptions<'a, const NX: usize, const NU: usize> {
    /// The best horizon is searched over N <= this (none: no best horizon).
    pub best_horizon_max_steps: Option<usize>,
    /// The iterations at which the anytime tables read each trial's best path: the global
    /// reference is solved at the N of the path held at each of them and at the end, not at
    /// every improvement (each is a branch and bound).
    pub checkpoints: &'a [u64],
    /// Global references solved by earlier experiments of the same comparison.
    pub cache: Option<&'a super::obstacle_gaps::GlobalCache<NX, NU>>,
}

/// Add the gaps to every record (references solved in parallel, each distinct (start, N) and
/// each distinct start once).
pub fn with_gaps<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    records: Vec<TrialRecord>,
    obstacles: &ObstacleGapOptions<'_, NX, NU>,
) -> anyhow::Result<Vec<TrialRow>> {
    if !problem.obstacles.is_empty() {
        return among_obstacles(problem, records, obstacles);
    }
    let terminal = Terminal::goal_ball(problem.goal_tol);
    let options = QpOptions { state_box: true };
    let n_max = problem.max_iter();
    let start_of = |r: &TrialRecord| nalgebra::SVector::<f64, NX>::from_column_slice(&r.start);

    let mut own_keys: Vec<(Vec<u64>, usize, usize)> = Vec::new(); // (start, N, record index)
    let mut seen_own = HashMap::new();
    let mut starts: Vec<(Vec<u64>, usize)> = Vec::new();
    let mut seen_start = HashMap::new();
    for (i, r) in records.iter().enumerate() {
        let Some(n) = r.best_steps else { continue };
        let key = start_key(&r.start);
        for n in r.history.iter().map(|h| h.steps).chain([n]) {
            if seen_own.insert((key.clone(), n), ()).is_none() {
                own_keys.push((key.clone(), n, i));
            }
        }
        if seen_start.insert(key.clone(), ()).is_none() {
            starts.push((key, i));
        }
    }
    let own: HashMap<(Vec<u64>, usize), OwnQp> = own_keys
        .par_iter()
        .map(|(key, n, i)| {
            let p = problem.with_start(start_of(&records[*i]));
            let r = local_ref::own_naive(&p, *n)?;
            Ok((
                (key.clone(), *n),
                OwnQp {
                    cost: r.cost,
                    status: r.status,
                },
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    // A best horizon needs the closed form of a linear system's optimum over N.
    let linear = local_ref::ReferenceKind::of(problem).is_lower_bound();
    let best: HashMap<Vec<u64>, Best> = starts
        .par_iter()
        .filter(|_| linear)
        .map(|(key, i)| {
            let p = problem.with_start(start_of(&records[*i]));
            let search = reference::HorizonSearch {
                max_qps: Some(BEST_HORIZON_QPS),
                confirm_inactive: false,
            };
            let b = reference::best_horizon_with(&p, n_max, terminal, options, search)?;
            Ok((
                key.clone(),
                Best {
                    steps: b.best_steps.filter(|_| b.status.is_solved()),
                    cost: b.cost.filter(|_| b.status.is_solved()),
                    status: b.status,
                },
            ))
        })
        .collect::<anyhow::Result<_>>()?;

    Ok(records
        .into_iter()
        .map(|record| {
            let key = start_key(&record.start);
            let own_qp = record.best_steps.and_then(|n| own.get(&(key.clone(), n)));
            let best = record.best_steps.and(best.get(&key)).copied();
            let ratio = |j: Option<f64>| match (record.best_cost, j) {
                (Some(c), Some(j)) if j > ZERO_OPTIMUM => Some(c / j),
                _ => None,
            };
            // Nonlinear: the better of SCP from the naive start and from the path.
            let qp_own = match (own_qp.and_then(|q| q.cost), record.scp_from_path) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            let qp_best = best.and_then(|b| b.cost);
            let anytime = anytime_points(&record.history, |h| {
                if Some(h.steps) == record.best_steps && Some(h.cost) == record.best_cost {
                    qp_own
                } else {
                    own.get(&(key.clone(), h.steps)).and_then(|q| q.cost)
                }
            });
            let polish_gap = match (&record.polished, qp_own) {
                (Some(p), Some(j)) if j > ZERO_OPTIMUM => Some((p.cost - j).abs() / j),
                _ => None,
            };
            TrialRow {
                ref_naive: own_qp.and_then(|q| q.cost),
                anytime,
                polish_gap,
                obstacles: None,
                qp_own,
                qp_own_status: own_qp.map(|q| q.status.clone()),
                ratio_own: ratio(qp_own),
                best_horizon_status: best.map(|b| b.status.name().to_string()),
                best_horizon_steps: best.and_then(|b| b.steps),
                qp_best,
                ratio_best: ratio(qp_best),
                record,
            }
        })
        .collect())
}

/// Among obstacles: the certified global reference for a linear system; for a nonlinear one
/// the best known cost of SCP among the obstacles from every trial's path (never a bound).
fn among_obstacles<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    records: Vec<TrialRecord>,
    options: &ObstacleGapOptions<'_, NX, NU>,
) -> anyhow::Result<Vec<TrialRow>> {
    if problem.system.linear_form().is_some() {
        return super::obstacle_gaps::with_gaps(problem, records, options);
    }
    super::obstacle_gaps::with_best_known(problem, records)
}
