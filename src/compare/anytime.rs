//! Anytime figures: each planner's best cost, its N and its ratio J / J*_QP(N) against the
//! iteration count and against wall time, from every trial's improvement history.
//!
//! A trial without a solution by iteration k counts as +inf at k, so a median is finite only
//! when more than half of the trials have a path by then: a planner is never credited for
//! the seeds it failed on. Bands are the 95% percentile-bootstrap confidence interval of that
//! median ([`crate::stats::median_ci95`]: 2000 resamples, a fixed seed); its upper end is
//! +inf where too many resamples have an infinite median. A trial that stopped at its first
//! solution keeps that path at every later grid point (as in the checkpoint tables), so its
//! curve runs flat to the end of the figure.

use serde::Serialize;

use super::results::{AnytimePoint, TrialRow};
use crate::stats::{Proportion, median_ci95, quantile_sorted};

/// Points of the log-spaced grids of the curves.
pub const GRID_POINTS: usize = 60;

/// One planner's figures at one iteration count.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Checkpoint {
    /// The iteration count k.
    pub iteration: u64,
    /// Trials with a path by iteration k.
    pub solved: usize,
    /// Trials.
    pub trials: usize,
    /// Median best cost at k (None when at most half the trials have a path).
    pub cost: Option<f64>,
    /// Median steps N of those paths (same rule).
    pub steps: Option<f64>,
    /// Median ratio J / J*_QP(N) at the path's own N (same rule).
    pub ratio: Option<f64>,
    /// 95% percentile-bootstrap interval of that median ([`median_ci95`]), unsolved trials as
    /// +inf: `(lower, upper)`, the upper end +inf where too many resamples are unsolved. None
    /// when the median is.
    pub ratio_ci95: Option<(f64, f64)>,
    /// The same interval for the median best cost.
    pub cost_ci95: Option<(f64, f64)>,
    /// Median number of those paths' last steps driven by a goal connection (same rule).
    pub connected_steps: Option<f64>,
    /// Median J / J*(N*), against each trial's best-horizon optimum (among obstacles the
    /// certified global optimum), unsolved trials as +inf (same rule); None when no trial has
    /// that reference.
    pub ratio_best: Option<f64>,
    /// 95% percentile-bootstrap interval of that median (as `ratio_ci95`).
    pub ratio_best_ci95: Option<(f64, f64)>,
    /// Smallest ratio among the trials with a path.
    pub ratio_min: Option<f64>,
    /// Largest ratio among the trials with a path.
    pub ratio_max: Option<f64>,
}

/// The state of a trial after `k` iterations: its last improvement at or before k.
pub fn at_iteration(row: &TrialRow, k: u64) -> Option<&AnytimePoint> {
    let i = row.anytime.partition_point(|p| p.iteration as u64 <= k);
    i.checked_sub(1).map(|i| &row.anytime[i])
}

/// The state of a trial after `t` seconds of planning.
pub fn at_seconds(row: &TrialRow, t: f64) -> Option<&AnytimePoint> {
    let i = row.anytime.partition_point(|p| p.seconds <= t);
    i.checked_sub(1).map(|i| &row.anytime[i])
}

/// The q-quantile with unsolved trials as +inf; None when it falls on an unsolved trial.
fn quantile_inf(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let x = quantile_sorted(&v, q);
    x.is_finite().then_some(x)
}

/// The median with unsolved trials as +inf.
pub fn median_inf(values: &[f64]) -> Option<f64> {
    quantile_inf(values, 0.5)
}

/// The bootstrap interval of the median of `values` (+inf for unsolved), when that median is
/// finite.
fn interval_of_finite_median(values: &[f64]) -> Option<(f64, f64)> {
    median_inf(values)?;
    median_ci95(values).map(|ci| (ci.lower, ci.upper))
}

/// A planner's checkpoint at iteration `k` over `rows` (its trials).
pub fn checkpoint(rows: &[&TrialRow], k: u64) -> Checkpoint {
    let points: Vec<Option<&AnytimePoint>> = rows.iter().map(|r| at_iteration(r, k)).collect();
    let inf = f64::INFINITY;
    let col = |f: &dyn Fn(&AnytimePoint) -> Option<f64>| -> Vec<f64> {
        points
            .iter()
            .map(|p| p.and_then(f).unwrap_or(inf))
            .collect()
    };
    let ratios: Vec<f64> = points
        .iter()
        .filter_map(|p| p.and_then(|p| p.ratio_own))
        .collect();
    let costs = col(&|p| Some(p.cost));
    let ratio_values = col(&|p| p.ratio_own);
    let with_best = rows.iter().any(|r| r.qp_best.is_some_and(|j| j > 0.0));
    let best_values: Vec<f64> = rows
        .iter()
        .zip(&points)
        .map(|(r, p)| match (p, r.qp_best) {
            (Some(p), Some(j)) if j > 0.0 => p.cost / j,
            _ => inf,
        })
        .collect();
    Checkpoint {
        iteration: k,
        solved: points.iter().filter(|p| p.is_some()).count(),
        trials: rows.len(),
        cost: median_inf(&costs),
        cost_ci95: interval_of_finite_median(&costs),
        steps: median_inf(&col(&|p| Some(p.steps as f64))),
        ratio: median_inf(&ratio_values),
        ratio_ci95: interval_of_finite_median(&ratio_values),
        connected_steps: median_inf(&col(&|p| Some(p.connected_steps as f64))),
        ratio_best: if with_best {
            median_inf(&best_values)
        } else {
            None
        },
        ratio_best_ci95: if with_best {
            interval_of_finite_median(&best_values)
        } else {
            None
        },
        ratio_min: ratios.iter().copied().reduce(f64::min),
        ratio_max: ratios.iter().copied().reduce(f64::max),
    }
}

/// A median curve with its band, on a grid.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// Planner name.
    pub planner: String,
    /// Grid (iterations or seconds).
    pub x: Vec<f64>,
    /// Median (NaN where undefined).
    pub median: Vec<f64>,
    /// Lower end of the 95% bootstrap interval of the median (NaN where undefined).
    pub lower: Vec<f64>,
    /// Upper end of that interval (NaN where undefined, +inf where unbounded).
    pub upper: Vec<f64>,
}

/// `n` log-spaced grid points from `lo` to `hi` (integers when `integer`).
pub fn log_grid(lo: f64, hi: f64, n: usize, integer: bool) -> Vec<f64> {
    if !(lo > 0.0 && hi >= lo) || n < 2 {
        return vec![hi];
    }
    let (a, b) = (lo.ln(), hi.ln());
    let mut g: Vec<f64> = (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .map(|x| if integer { x.round() } else { x })
        .collect();
    g.dedup();
    g
}

/// The curve of `value` (cost or ratio of the trial's state at grid point x) over `rows`.
pub fn curve(
    planner: &str,
    rows: &[&TrialRow],
    grid: &[f64],
    state_at: impl Fn(&TrialRow, f64) -> Option<&AnytimePoint>,
    value: impl Fn(&AnytimePoint) -> Option<f64>,
    ran_until: impl Fn(&TrialRow) -> f64,
) -> Curve {
    let mut c = Curve {
        planner: planner.to_string(),
        x: grid.to_vec(),
        median: Vec::with_capacity(grid.len()),
        lower: Vec::with_capacity(grid.len()),
        upper: Vec::with_capacity(grid.len()),
    };
    let last = rows
        .iter()
        .map(|r| {
            if stopped_at_first(r) {
                f64::INFINITY
            } else {
                ran_until(r)
            }
        })
        .fold(0.0, f64::max);
    for &x in grid {
        if x > last {
            // No trial of this planner ran this far: no figure, not a flat line.
            c.median.push(f64::NAN);
            c.lower.push(f64::NAN);
            c.upper.push(f64::NAN);
            continue;
        }
        let v: Vec<f64> = rows
            .iter()
            .map(|r| state_at(r, x).and_then(&value).unwrap_or(f64::INFINITY))
            .collect();
        let nan_if_inf = |v: f64| if v.is_finite() { v } else { f64::NAN };
        match median_ci95(&v) {
            Some(ci) => {
                c.median.push(nan_if_inf(ci.median));
                c.lower.push(nan_if_inf(ci.lower));
                c.upper.push(if ci.lower.is_finite() {
                    ci.upper
                } else {
                    f64::NAN
                });
            }
            None => {
                c.median.push(f64::NAN);
                c.lower.push(f64::NAN);
                c.upper.push(f64::NAN);
            }
        }
    }
    c
}

/// Whether a trial ended at its first solution (a planner with `stop_at_first`): it keeps
/// that path however long the others run.
pub fn stopped_at_first(row: &TrialRow) -> bool {
    row.record.success && row.record.first_iteration == Some(row.record.iterations)
}

/// The fraction of trials solved against iterations of each planner, with its 95% Wilson
/// interval as the band (a Planner Arena "success over iterations" plot). `median` holds
/// the fraction.
pub fn success_curves(planners: &[(String, Vec<&TrialRow>)]) -> Vec<Curve> {
    let hi = planners
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|r| r.record.iterations as f64))
        .fold(1.0, f64::max);
    let grid = log_grid(1.0, hi, GRID_POINTS, true);
    planners
        .iter()
        .map(|(name, rows)| {
            let mut c = Curve {
                planner: name.clone(),
                x: grid.clone(),
                median: Vec::with_capacity(grid.len()),
                lower: Vec::with_capacity(grid.len()),
                upper: Vec::with_capacity(grid.len()),
            };
            for &x in &grid {
                let solved = rows
                    .iter()
                    .filter(|r| r.record.first_iteration.is_some_and(|k| k as f64 <= x))
                    .count();
                let p = Proportion::wilson(solved, rows.len());
                c.median.push(p.rate);
                c.lower.push(p.lower);
                c.upper.push(p.upper);
            }
            c
        })
        .collect()
}

/// The cost (`ratio` false) or ratio curves against iterations of each planner.
pub fn iteration_curves(planners: &[(String, Vec<&TrialRow>)], ratio: bool) -> Vec<Curve> {
    let hi = planners
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|r| r.record.iterations as f64))
        .fold(1.0, f64::max);
    let grid = log_grid(1.0, hi, GRID_POINTS, true);
    planners
        .iter()
        .map(|(name, rows)| {
            curve(
                name,
                rows,
                &grid,
                |r, x| at_iteration(r, x as u64),
                |p| if ratio { p.ratio_own } else { Some(p.cost) },
                |r| r.record.iterations as f64,
            )
        })
        .collect()
}

/// The cost curves against wall time of each planner.
pub fn time_curves(planners: &[(String, Vec<&TrialRow>)]) -> Vec<Curve> {
    let all = || planners.iter().flat_map(|(_, rows)| rows.iter());
    let lo = all()
        .filter_map(|r| r.anytime.first().map(|p| p.seconds))
        .filter(|s| *s > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hi = all().map(|r| r.record.seconds).fold(0.0, f64::max);
    let lo = if lo.is_finite() { lo } else { hi * 1e-3 };
    let grid = log_grid(lo, hi.max(lo), GRID_POINTS, false);
    planners
        .iter()
        .map(|(name, rows)| {
            curve(
                name,
                rows,
                &grid,
                at_seconds,
                |p| Some(p.cost),
                |r| r.record.seconds,
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::TrialRecord;

    fn row(points: &[(usize, f64, usize, f64)], iterations: usize) -> TrialRow {
        TrialRow {
            obstacles: None,
            record: TrialRecord {
                experiment: "e".into(),
                planner: "p".into(),
                trial: 0,
                seed: 0,
                start: vec![0.0, 0.0],
                success: !points.is_empty(),
                first_iteration: None,
                first_steps: None,
                first_cost: None,
                best_steps: None,
                best_cost: None,
                iterations,
                tree_nodes: 0,
                seconds: 1.0,
                stop_reason: planners::StopReason::MaxIterations,
                unfinished: false,
                history: Vec::new(),
                polished: None,
                scp_from_path: None,
                obstacle_path: None,
            },
            qp_own: None,
            qp_own_status: None,
            ratio_own: None,
            best_horizon_status: None,
            best_horizon_steps: None,
            qp_best: None,
            ratio_best: None,
            anytime: points
                .iter()
                .map(|&(iteration, cost, steps, ratio)| AnytimePoint {
                    iteration,
                    seconds: iteration as f64 * 1e-3,
                    cost,
                    steps,
                    connected_steps: 0,
                    qp_own: Some(cost / ratio),
                    ratio_own: Some(ratio),
                })
                .collect(),
            polish_gap: None,
            ref_naive: None,
        }
    }

    #[test]
    fn checkpoints_read_the_last_improvement_and_count_failures_as_infinite() {
        let a = row(&[(10, 3.0, 20, 2.0), (500, 1.0, 30, 1.2)], 1000);
        let b = row(&[(100, 2.0, 25, 1.5)], 1000);
        let c = row(&[], 1000);
        let rows = [&a, &b, &c];
        // At 50 only `a` has a path: 1 of 3, no median.
        let k = checkpoint(&rows, 50);
        assert_eq!((k.solved, k.trials), (1, 3));
        assert_eq!(k.cost, None);
        assert_eq!(k.ratio_min, Some(2.0));
        // At 1000: costs {1, 2, inf} -> median 2; ratios {1.2, 1.5, inf} -> 1.5.
        let k = checkpoint(&rows, 1000);
        assert_eq!(k.solved, 2);
        assert_eq!(k.cost, Some(2.0));
        assert_eq!(k.ratio, Some(1.5));
        assert_eq!(k.steps, Some(30.0));
        assert_eq!((k.ratio_min, k.ratio_max), (Some(1.2), Some(1.5)));
        // The median's interval over {1.2, 1.5, inf}: resampled medians are 1.2, 1.5 or inf,
        // and with 3 values more than 2.5% of resamples draw inf twice or more.
        let (lo, hi) = k.ratio_ci95.unwrap();
        assert_eq!(lo, 1.2);
        assert_eq!(hi, f64::INFINITY);
        assert_eq!(checkpoint(&rows, 50).ratio_ci95, None);
        // The improvement at exactly k counts.
        assert_eq!(at_iteration(&a, 500).map(|p| p.cost), Some(1.0));
        assert_eq!(at_iteration(&a, 499).map(|p| p.cost), Some(3.0));
        assert!(at_iteration(&a, 9).is_none());
        // No trial has a best-horizon optimum: no J / J* column.
        assert_eq!(k.ratio_best, None);
        assert_eq!(k.ratio_best_ci95, None);
    }

    #[test]
    fn checkpoints_price_the_best_paths_against_the_best_horizon_optimum() {
        let with_best = |mut r: TrialRow, j: f64| {
            r.qp_best = Some(j);
            r
        };
        // J*(N*) 0.8 for every trial, as from one start.
        let a = with_best(row(&[(10, 3.0, 20, 2.0), (500, 1.0, 30, 1.2)], 1000), 0.8);
        let b = with_best(row(&[(100, 2.0, 25, 1.5)], 1000), 0.8);
        let c = with_best(row(&[(900, 1.6, 25, 1.1)], 1000), 0.8);
        let rows = [&a, &b, &c];
        // At 1000: J / J* = {1.25, 2.5, 2.0} -> median 2.0, not the own-N ratio's 1.2.
        let k = checkpoint(&rows, 1000);
        assert_eq!(k.ratio_best, Some(2.0));
        let (lo, hi) = k.ratio_best_ci95.unwrap();
        assert!(
            (1.25..=2.0).contains(&lo) && (2.0..=2.5).contains(&hi),
            "{lo} {hi}"
        );
        // At 200 `c` has no path yet: {3.75, 2.5, inf} -> 3.75, its interval open above.
        let k = checkpoint(&rows, 200);
        assert_eq!(k.ratio_best, Some(3.75));
        assert_eq!(k.ratio_best_ci95.unwrap().1, f64::INFINITY);
        // At 50 only `a` has a path: no median.
        assert_eq!(checkpoint(&rows, 50).ratio_best, None);
    }

    #[test]
    fn curves_are_monotone_for_monotone_histories_and_stop_where_the_runs_stop() {
        let a = row(
            &[(1, 5.0, 10, 2.0), (30, 2.0, 12, 1.5), (700, 1.0, 14, 1.1)],
            1000,
        );
        let b = row(&[(3, 4.0, 10, 1.9), (90, 1.5, 12, 1.2)], 100);
        let planners = vec![("p".to_string(), vec![&a, &b])];
        let c = &iteration_curves(&planners, false)[0];
        assert_eq!(c.x.first(), Some(&1.0));
        assert_eq!(c.x.last(), Some(&1000.0));
        let finite: Vec<f64> = c.median.iter().copied().filter(|v| v.is_finite()).collect();
        assert!(finite.windows(2).all(|w| w[1] <= w[0]), "{finite:?}");
        for (lo, hi) in c.lower.iter().zip(&c.upper) {
            if lo.is_finite() && hi.is_finite() {
                assert!(lo <= hi);
            }
        }
        // The band is the bootstrap interval of the median: it holds the median.
        for ((m, lo), hi) in c.median.iter().zip(&c.lower).zip(&c.upper) {
            if m.is_finite() {
                assert!(lo <= m && m <= hi, "{lo} {m} {hi}");
            }
        }
        // Grid is log-spaced integers without duplicates.
        assert!(c.x.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(median_inf(&[1.0, f64::INFINITY]), None);
        assert_eq!(median_inf(&[1.0, 3.0, f64::INFINITY]), Some(3.0));
    }

    #[test]
    fn first_solution_curves_run_flat_to_the_end_and_success_counts_up() {
        // `a` stopped at its first solution (iteration 40); `b` ran 1000 iterations.
        let mut a = row(&[(40, 2.0, 10, 1.5)], 40);
        a.record.first_iteration = Some(40);
        let mut b = row(&[(5, 4.0, 10, 1.9), (600, 1.0, 12, 1.1)], 1000);
        b.record.first_iteration = Some(5);
        assert!(stopped_at_first(&a) && !stopped_at_first(&b));
        let planners = vec![
            ("first".to_string(), vec![&a]),
            ("anytime".to_string(), vec![&b]),
        ];
        let c = iteration_curves(&planners, false);
        assert_eq!(c[0].median.last(), Some(&2.0), "{:?}", c[0].median);
        assert_eq!(c[1].median.last(), Some(&1.0));
        // Fraction solved: 0 before the first solution, 1 after; Wilson band around it.
        let s = success_curves(&planners);
        let at = |c: &Curve, x: f64| c.x.iter().position(|v| *v >= x).map(|i| c.median[i]);
        assert_eq!(at(&s[0], 10.0), Some(0.0));
        assert_eq!(at(&s[0], 40.0), Some(1.0));
        assert_eq!(at(&s[1], 5.0), Some(1.0));
        assert!(s[0].lower.iter().zip(&s[0].upper).all(|(l, u)| l <= u));
    }
}
