//! Gaps among obstacles, for a linear system: each trial's cost against the certified
//! global optimum of the discretised problem at its own horizon (branch and bound over the
//! faces, `reference::global_optimum`), with the bracket [lower bound, best known cost], the
//! relaxation that ignores the obstacles (the plain QP: a lower bound, never "the optimum"),
//! the trial's homotopy class against the optimum's, and the best horizon over N up to the
//! file's `[collision] best_horizon_max_steps`.
//!
//! Each distinct (start, N) is solved once per comparison (the [`GlobalCache`], which the
//! showcase reads too), with the cheapest planner path of that N as the first incumbent; the
//! solves of every experiment run in one parallel batch ([`prefetch`]), and the best horizon
//! takes them as they are instead of searching their N again. Only the N of each trial's
//! final path and of the paths it held at the anytime checkpoints are solved (each is a
//! branch and bound): the other points of an anytime curve have no ratio among obstacles.

use std::collections::HashMap;

use nalgebra::SVector;
use ocp::{Problem, System};
use rayon::prelude::*;
use reference::{GlobalSettings, GlobalStatus, QpOptions, Terminal};
use serde::Serialize;

use super::gaps::ZERO_OPTIMUM;
use super::homotopy;
use super::results::TrialRow;
use crate::experiment::TrialRecord;

/// The global reference of one (start, N).
#[derive(Debug, Clone)]
pub struct GlobalRef<const NX: usize, const NU: usize> {
    /// The branch and bound at N: its status (`optimal`, `gap_open` or `infeasible`), the
    /// certified lower bound on every path of N steps among the obstacles, and the best path
    /// found (the optimum when `optimal`).
    pub solution: reference::GlobalSolution<NX, NU>,
    /// Winding angles of that path about each obstacle.
    pub winding: Vec<f64>,
    /// The plain QP that ignores the obstacles (a relaxation: a lower bound).
    pub relaxation: Option<f64>,
    /// The local trap: the local optimum reached from the obstacle-free optimum by pushing
    /// it out through the nearest faces (`reference::local_from_relaxation`); no cost when
    /// that method got stuck (the held faces admit no path of N steps).
    pub local: reference::LocalTrap<NX, NU>,
    /// Seconds the local trap took.
    pub local_seconds: f64,
    /// The local trap's class against the global optimum's (`same`, or the obstacles it
    /// differs at).
    pub local_class: Option<String>,
    /// Deepest penetration of that path at 16 times the checked instants.
    pub penetration: Option<f64>,
}

/// A trial's figures among obstacles (columns of trials.csv when the file has obstacles).
#[derive(Debug, Clone, Default, Serialize)]
pub struct ObstacleColumns {
    /// Status of the global reference at the path's N.
    pub global_status: Option<String>,
    /// Its certified lower bound.
    pub lower_bound: Option<f64>,
    /// J_tree / lower bound (>= J_tree / J*).
    pub ratio_lower: Option<f64>,
    /// (cost - lower bound) / cost of the global reference.
    pub bracket: Option<f64>,
    /// The relaxation (plain QP ignoring the obstacles) at the path's N.
    pub relaxation: Option<f64>,
    /// The local trap at the path's N (the local optimum reached from the obstacle-free
    /// optimum, see `reference::local_from_relaxation`).
    pub local_trap: Option<f64>,
    /// The local trap's class against the optimum's (not a column of trials.csv).
    #[serde(skip)]
    pub local_trap_class: Option<String>,
    /// The path's class against the optimum's (`same`, or the obstacles it differs at).
    pub class: Option<String>,
    /// Whether it is the optimum's class.
    pub optimal_class: Option<bool>,
    /// Deepest penetration of the path at 16 times the checked instants.
    pub penetration: Option<f64>,
    /// The same for the global reference's path at the trial's N.
    pub reference_penetration: Option<f64>,
    /// Lower bound of the best-horizon bracket (min over N of the lower bounds).
    pub best_lower_bound: Option<f64>,
}

/// Settings of every global solve of a comparison.
pub fn settings() -> GlobalSettings {
    GlobalSettings::default()
}

/// Global references of one comparison by (start, N), and best horizons by start, shared by
/// its experiments and its showcase (each is a branch and bound; a certified optimum does not
/// depend on the incumbent it started from).
#[derive(Debug, Default)]
pub struct GlobalCache<const NX: usize, const NU: usize> {
    own: std::sync::Mutex<HashMap<(Vec<u64>, usize), GlobalRef<NX, NU>>>,
    /// The (start, N) that the gaps of the experiments read so far needed: an anytime point
    /// of an experiment has a ratio at those only (its own and earlier experiments' N), as
    /// when each experiment solved its own, whatever [`prefetch`] solved ahead.
    needed: std::sync::Mutex<std::collections::HashSet<(Vec<u64>, usize)>>,
    best: std::sync::Mutex<HashMap<Vec<u64>, reference::GlobalBestHorizon<NX, NU>>>,
}

impl<const NX: usize, const NU: usize> GlobalCache<NX, NU> {
    /// The global reference from `start` at `n` steps, if solved.
    pub fn own(&self, start: &SVector<f64, NX>, n: usize) -> Option<GlobalRef<NX, NU>> {
        let own = self.own.lock().expect("not poisoned");
        own.get(&(key(start.as_slice()), n)).cloned()
    }

    /// The best horizon from `start`, if searched.
    pub fn best(&self, start: &SVector<f64, NX>) -> Option<reference::GlobalBestHorizon<NX, NU>> {
        let best = self.best.lock().expect("not poisoned");
        best.get(&key(start.as_slice())).cloned()
    }
}

/// A start's best-horizon bracket: (N, cost) of the best path, the lower bound, closed.
type BestBracket = (Option<(usize, f64)>, f64, bool);

fn key(start: &[f64]) -> Vec<u64> {
    start.iter().map(|v| v.to_bits()).collect()
}

fn controls_of<const NU: usize>(rows: &[Vec<f64>]) -> Vec<SVector<f64, NU>> {
    rows.iter()
        .map(|u| SVector::<f64, NU>::from_column_slice(u))
        .collect()
}

/// The global reference of `problem` (its start) at `n` steps, with `incumbent` as the first
/// incumbent.
pub fn global_ref<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: usize,
    incumbent: Option<&[SVector<f64, NU>]>,
) -> anyhow::Result<GlobalRef<NX, NU>> {
    let terminal = Terminal::goal_ball(problem.goal_tol);
    let g = reference::global_optimum(problem, n, terminal, incumbent, &settings())?;
    let relaxed = reference::solve_qp(
        &problem.without_obstacles(),
        n,
        terminal,
        QpOptions { state_box: true },
    )?;
    let relaxation = relaxed.cost.filter(|_| relaxed.status.is_solved());
    let started = std::time::Instant::now();
    let local =
        reference::local_from_relaxation(problem, n, terminal, reference::LOCAL_TRAP_ROUNDS)?;
    let local_seconds = started.elapsed().as_secs_f64();
    let penetration = (!g.states.is_empty())
        .then(|| problem.propagator().ok())
        .flatten()
        .map(|prop| {
            ocp::CollisionChecker::with_checks(
                problem,
                &prop,
                problem.obstacles.checks_per_step() * ocp::obstacles::DENSE_RECHECK_FACTOR,
            )
            .path_penetration(&g.states, &g.controls)
        });
    let winding = if g.states.is_empty() {
        Vec::new()
    } else {
        homotopy::winding_angles(&problem.obstacles, &g.states)
    };
    let local_class = (local.cost.is_some() && !winding.is_empty()).then(|| {
        let w = homotopy::winding_angles(&problem.obstacles, &local.states);
        homotopy::label(&problem.obstacles, &homotopy::signature(&w, &winding))
    });
    Ok(GlobalRef {
        solution: g,
        winding,
        relaxation,
        local,
        local_seconds,
        local_class,
        penetration,
    })
}

/// The (start, N) whose global reference `records` need, in order of first need, each with
/// the record whose path is its first incumbent: the cheapest path of that N, else any
/// record from that start (an N met only on an anytime curve). The N are those of each
/// trial's final path and of the paths it held at the `checkpoints` iterations.
fn wanted(records: &[TrialRecord], checkpoints: &[u64]) -> Vec<((Vec<u64>, usize), usize)> {
    let mut cheapest: HashMap<(Vec<u64>, usize), usize> = HashMap::new();
    let mut order: Vec<(Vec<u64>, usize)> = Vec::new();
    for (i, r) in records.iter().enumerate() {
        let Some(n) = r.best_steps else { continue };
        let k = key(&r.start);
        // The N held at each checkpoint iteration (the last improvement at or before it).
        let held = checkpoints.iter().filter_map(|&c| {
            r.history
                .iter()
                .take_while(|h| h.iteration as u64 <= c)
                .last()
                .map(|h| h.steps)
        });
        let wanted: Vec<usize> = held.chain([n]).collect();
        for h in wanted {
            let entry = (k.clone(), h);
            let has_path = |t: usize| records[t].best_steps == Some(h);
            match cheapest.get(&entry) {
                None => {
                    order.push(entry.clone());
                    cheapest.insert(entry, i);
                }
                Some(&j) => {
                    if has_path(i) && (!has_path(j) || r.best_cost < records[j].best_cost) {
                        cheapest.insert(entry, i);
                    }
                }
            }
        }
    }
    order
        .into_iter()
        .map(|e| {
            let i = cheapest[&e];
            (e, i)
        })
        .collect()
}

/// Solve into `cache` every global reference that the gaps of `experiments` (each one's
/// records and checkpoint iterations, in the comparison's order) need and it lacks, for a
/// linear system among obstacles (nothing otherwise): the (start, N) of [`wanted`], each once
/// with the first experiment's incumbent that needs it, all in one parallel batch (the
/// longest horizons first, so that the two cores finish together), then the best horizon of
/// each start over N <= `best_horizon_max_steps`, which takes the searches of the batch at
/// their N as they are (`reference::global_best_horizon_given`) instead of solving them again.
pub fn prefetch<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    experiments: &[(&[TrialRecord], &[u64])],
    best_horizon_max_steps: Option<usize>,
    cache: &GlobalCache<NX, NU>,
) -> anyhow::Result<()> {
    if problem.obstacles.is_empty() || problem.system.linear_form().is_none() {
        return Ok(());
    }
    let known: Vec<(Vec<u64>, usize)> = {
        let own = cache.own.lock().expect("not poisoned");
        own.keys().cloned().collect()
    };
    // (start, N) -> the incumbent's record; and each start's first record with a path.
    let mut jobs: Vec<((Vec<u64>, usize), &TrialRecord)> = Vec::new();
    let mut starts: Vec<(Vec<u64>, &TrialRecord)> = Vec::new();
    for (records, checkpoints) in experiments {
        for (entry, i) in wanted(records, checkpoints) {
            if !known.contains(&entry) && !jobs.iter().any(|(e, _)| *e == entry) {
                jobs.push((entry, &records[i]));
            }
        }
        for r in records.iter().filter(|r| r.best_steps.is_some()) {
            let k = key(&r.start);
            if !starts.iter().any(|(s, _)| *s == k) {
                starts.push((k, r));
            }
        }
    }
    jobs.sort_by_key(|((_, n), _)| std::cmp::Reverse(*n));
    let computed: Vec<((Vec<u64>, usize), GlobalRef<NX, NU>)> = jobs
        .par_iter()
        .map(|((k, n), r)| {
            let p = problem.with_start(SVector::<f64, NX>::from_column_slice(&r.start));
            let incumbent = r
                .obstacle_path
                .as_ref()
                .filter(|_| r.best_steps == Some(*n))
                .map(|o| controls_of::<NU>(&o.controls));
            let g = global_ref(&p, *n, incumbent.as_deref())?;
            Ok(((k.clone(), *n), g))
        })
        .collect::<anyhow::Result<_>>()?;
    cache.own.lock().expect("not poisoned").extend(computed);
    // Best horizon per start: [min over N of lower bounds, min over N of costs] over
    // N <= the stated bound (`reference::global_best_horizon`).
    let Some(n_max) = best_horizon_max_steps else {
        return Ok(());
    };
    let searched: Vec<Vec<u64>> = {
        let best = cache.best.lock().expect("not poisoned");
        best.keys().cloned().collect()
    };
    starts.retain(|(k, _)| !searched.contains(k));
    let computed: Vec<(Vec<u64>, reference::GlobalBestHorizon<NX, NU>)> = starts
        .par_iter()
        .map(|(k, r)| {
            let p = problem.with_start(SVector::<f64, NX>::from_column_slice(&r.start));
            let given: Vec<reference::GlobalSolution<NX, NU>> = {
                let own = cache.own.lock().expect("not poisoned");
                own.iter()
                    .filter(|((s, _), _)| s == k)
                    .map(|(_, g)| g.solution.clone())
                    .collect()
            };
            let b = reference::global_best_horizon_given(
                &p,
                1..=n_max,
                Terminal::goal_ball(p.goal_tol),
                &settings(),
                &given,
            )?;
            Ok((k.clone(), b))
        })
        .collect::<anyhow::Result<_>>()?;
    cache.best.lock().expect("not poisoned").extend(computed);
    Ok(())
}

/// The gaps of every record among obstacles (see the module docs).
pub fn with_gaps<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    records: Vec<TrialRecord>,
    options: &super::gaps::ObstacleGapOptions<'_, NX, NU>,
) -> anyhow::Result<Vec<TrialRow>> {
    let fresh = GlobalCache::default();
    let cache = options.cache.unwrap_or(&fresh);
    prefetch(
        problem,
        &[(&records, options.checkpoints)],
        options.best_horizon_max_steps,
        cache,
    )?;
    let solved: HashMap<(Vec<u64>, usize), GlobalRef<NX, NU>> = {
        let mut needed = cache.needed.lock().expect("not poisoned");
        needed.extend(
            wanted(&records, options.checkpoints)
                .into_iter()
                .map(|(e, _)| e),
        );
        let own = cache.own.lock().expect("not poisoned");
        own.iter()
            .filter(|(e, _)| needed.contains(*e))
            .map(|(e, g)| (e.clone(), g.clone()))
            .collect()
    };
    let best: HashMap<Vec<u64>, BestBracket> = {
        let all = cache.best.lock().expect("not poisoned");
        all.iter()
            .map(|(k, b)| {
                let upper = b.best_steps.zip(b.cost);
                let closed = b.status == GlobalStatus::Optimal;
                (k.clone(), (upper, b.lower_bound, closed))
            })
            .collect()
    };
    let ratio = |c: Option<f64>, j: Option<f64>| match (c, j) {
        (Some(c), Some(j)) if j > ZERO_OPTIMUM => Some(c / j),
        _ => None,
    };
    Ok(records
        .into_iter()
        .map(|record| {
            let k = key(&record.start);
            let own = record.best_steps.and_then(|n| solved.get(&(k.clone(), n)));
            let anytime = super::gaps::anytime_points(&record.history, |h| {
                solved
                    .get(&(k.clone(), h.steps))
                    .and_then(|g| g.solution.cost)
            });
            let qp_own = own.and_then(|g| g.solution.cost);
            let polish_gap = match (&record.polished, qp_own) {
                (Some(p), Some(j)) if j > ZERO_OPTIMUM => Some((p.cost - j).abs() / j),
                _ => None,
            };
            let bh = record.best_steps.and(best.get(&k));
            let signature = match (own, &record.obstacle_path) {
                (Some(g), Some(path)) if !g.winding.is_empty() => {
                    Some(homotopy::signature(&path.winding, &g.winding))
                }
                _ => None,
            };
            let columns = ObstacleColumns {
                global_status: own.map(|g| g.solution.status.name().to_string()),
                lower_bound: own.map(|g| g.solution.lower_bound),
                ratio_lower: ratio(record.best_cost, own.map(|g| g.solution.lower_bound)),
                bracket: own.and_then(|g| {
                    g.solution
                        .cost
                        .filter(|c| c.abs() > ZERO_OPTIMUM)
                        .map(|c| (c - g.solution.lower_bound) / c)
                }),
                relaxation: own.and_then(|g| g.relaxation),
                local_trap: own.and_then(|g| g.local.cost),
                local_trap_class: own.and_then(|g| g.local_class.clone()),
                class: signature
                    .as_ref()
                    .map(|s| homotopy::label(&problem.obstacles, s)),
                optimal_class: signature.as_ref().map(|s| s.iter().all(|k| *k == 0)),
                penetration: record.obstacle_path.as_ref().map(|p| p.penetration),
                reference_penetration: own.and_then(|g| g.penetration),
                best_lower_bound: bh.map(|b| b.1),
            };
            TrialRow {
                ref_naive: own.and_then(|g| g.relaxation),
                anytime,
                polish_gap,
                qp_own,
                qp_own_status: own.map(|g| g.solution.status.name().to_string()),
                ratio_own: ratio(record.best_cost, qp_own),
                best_horizon_status: bh
                    .map(|b| if b.2 { "optimal" } else { "gap_open" }.to_string()),
                best_horizon_steps: bh.and_then(|b| b.0.map(|(n, _)| n)),
                qp_best: bh.and_then(|b| b.0.map(|(_, c)| c)),
                ratio_best: ratio(record.best_cost, bh.and_then(|b| b.0.map(|(_, c)| c))),
                obstacles: Some(columns),
                record,
            }
        })
        .collect())
}

/// SCP options of the best-known reference among obstacles (nonlinear systems): SCP's
/// defaults with at most 15 iterations per round, to keep a comparison's time bounded (a
/// planner's path of 500 steps costs about 0.1 s of Clarabel per iteration, one run per
/// trial). The warm start is feasible, so a capped run still returns a path no dearer than
/// it; the cost is best known either way, and more iterations would lower it.
pub fn scp_options() -> reference::ScpOptions {
    reference::ScpOptions {
        max_iterations: 15,
        ..Default::default()
    }
}

/// Options of SCP among obstacles in the comparison: pairs within 5% of the plane's
/// diagonal of the warm start enter the first round (the rest only if a round collides
/// there), at most 2 rounds.
pub fn obstacle_scp_options() -> reference::ObstacleScpOptions {
    reference::ObstacleScpOptions {
        reach: 0.05,
        max_rounds: 2,
        ..Default::default()
    }
}

/// The best-known path of one SCP run among the obstacles.
#[derive(Debug, Clone)]
struct BestKnown {
    steps: usize,
    cost: f64,
    winding: Vec<f64>,
    penetration: f64,
}

/// Gaps among obstacles for a nonlinear system: no certified reference, only **best known**
/// costs. SCP among the obstacles (`reference::solve_scp_among_obstacles`: the class of the
/// warm start held at every checked instant) is warm-started from every trial's best path at
/// its own N; the own-N reference is the least cost SCP reached at that (start, N), the
/// best-horizon one the least over every N from that start. Each trial's ratio is to those
/// (never "optimal": a ratio below 1 cannot happen at its own N, since SCP from the trial's
/// own path returns it or better, but the best known may still be beaten), and its class is
/// against the best-known path's.
pub fn with_best_known<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    records: Vec<TrialRecord>,
) -> anyhow::Result<Vec<TrialRow>> {
    let terminal = Terminal::goal_ball(problem.goal_tol);
    let jobs: Vec<usize> = records
        .iter()
        .enumerate()
        .filter(|(_, r)| r.best_steps.is_some() && r.obstacle_path.is_some())
        .map(|(i, _)| i)
        .collect();
    let solved: Vec<(usize, Option<BestKnown>)> = jobs
        .par_iter()
        .map(|&i| {
            let r = &records[i];
            let n = r.best_steps.expect("filtered");
            let controls = controls_of::<NU>(&r.obstacle_path.as_ref().expect("filtered").controls);
            let p = problem.with_start(SVector::<f64, NX>::from_column_slice(&r.start));
            let s = reference::solve_scp_among_obstacles(
                &p,
                n,
                terminal,
                &controls,
                &scp_options(),
                &obstacle_scp_options(),
            )?;
            Ok((
                i,
                s.cost.map(|cost| BestKnown {
                    steps: n,
                    cost,
                    winding: homotopy::winding_angles(&p.obstacles, &s.scp.states),
                    penetration: s.dense_penetration,
                }),
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut own: HashMap<(Vec<u64>, usize), BestKnown> = HashMap::new();
    let mut best: HashMap<Vec<u64>, BestKnown> = HashMap::new();
    for (i, b) in solved {
        let Some(b) = b else { continue };
        let k = key(&records[i].start);
        let better = |old: Option<&BestKnown>| old.is_none_or(|o| b.cost < o.cost);
        if better(own.get(&(k.clone(), b.steps))) {
            own.insert((k.clone(), b.steps), b.clone());
        }
        if better(best.get(&k)) {
            best.insert(k, b);
        }
    }
    let ratio = |c: Option<f64>, j: Option<f64>| match (c, j) {
        (Some(c), Some(j)) if j > ZERO_OPTIMUM => Some(c / j),
        _ => None,
    };
    Ok(records
        .into_iter()
        .map(|record| {
            let k = key(&record.start);
            let mine = record.best_steps.and_then(|n| own.get(&(k.clone(), n)));
            let top = record.best_steps.and(best.get(&k));
            let qp_own = mine.map(|b| b.cost);
            let anytime = super::gaps::anytime_points(&record.history, |h| {
                let at_end = Some(h.steps) == record.best_steps && Some(h.cost) == record.best_cost;
                if at_end { qp_own } else { None }
            });
            let signature = match (top, &record.obstacle_path) {
                (Some(b), Some(path)) if !b.winding.is_empty() => {
                    Some(homotopy::signature(&path.winding, &b.winding))
                }
                _ => None,
            };
            let has_path = record.best_steps.is_some();
            let columns = ObstacleColumns {
                global_status: has_path.then(|| {
                    if mine.is_some() {
                        "best_known"
                    } else {
                        "not_found"
                    }
                    .to_string()
                }),
                class: signature
                    .as_ref()
                    .map(|s| homotopy::label(&problem.obstacles, s)),
                optimal_class: signature.as_ref().map(|s| s.iter().all(|k| *k == 0)),
                penetration: record.obstacle_path.as_ref().map(|p| p.penetration),
                reference_penetration: mine.map(|b| b.penetration),
                ..Default::default()
            };
            TrialRow {
                ref_naive: None,
                anytime,
                polish_gap: None,
                qp_own,
                qp_own_status: columns.global_status.clone(),
                ratio_own: ratio(record.best_cost, qp_own),
                best_horizon_status: top.map(|_| "best_known".to_string()),
                best_horizon_steps: top.map(|b| b.steps),
                qp_best: top.map(|b| b.cost),
                ratio_best: ratio(record.best_cost, top.map(|b| b.cost)),
                obstacles: Some(columns),
                record,
            }
        })
        .collect())
}
