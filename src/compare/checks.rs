//! The gap checks of a problem file, evaluated on the comparison's results.

use ocp::spec::{CheckMetric, CheckSpec};
use serde::Serialize;

use super::results::PlannerResult;

/// One check and what was measured.
#[derive(Debug, Clone, Serialize)]
pub struct CheckOutcome {
    /// The check as written in the problem file.
    pub check: CheckSpec,
    /// The measured value (None when nothing could be measured, e.g. no successful trial).
    pub measured: Option<f64>,
    /// Whether the measured value lies within the bounds (never when unfinished).
    pub passed: bool,
    /// Trials of the planner that the command's `--time-limit` cut short or left
    /// unstarted: the value is over the finished ones only, and the check does not pass.
    pub unfinished: usize,
}

impl CheckOutcome {
    /// A one-line description for terminals and reports.
    pub fn describe(&self) -> String {
        let c = &self.check;
        let bound = match (c.min, c.max) {
            (Some(lo), Some(hi)) => format!("in [{lo}, {hi}]"),
            (Some(lo), None) => format!(">= {lo}"),
            (None, Some(hi)) => format!("<= {hi}"),
            (None, None) => "unbounded".into(),
        };
        let measured = self
            .measured
            .map_or("not measured".into(), |v| format!("{v:.6}"));
        let at = c
            .at_iteration
            .map_or(String::new(), |k| format!(" at {k} iterations"));
        let verdict = match (self.passed, self.unfinished) {
            (true, _) => "PASS".to_string(),
            (false, 0) => "FAIL".to_string(),
            (false, k) => format!("UNFINISHED ({k} trials cut by --time-limit)"),
        };
        format!(
            "{} {}/{}: {}{} = {} (must be {})",
            verdict,
            c.experiment,
            c.planner,
            c.metric.name(),
            at,
            measured,
            bound
        )
    }
}

/// The value of `metric` for one planner's results, at the end or at iteration `at`.
pub fn measure(metric: CheckMetric, r: &PlannerResult, at: Option<u64>) -> Option<f64> {
    if let Some(k) = at {
        let c = r.checkpoints.iter().find(|c| c.iteration == k)?;
        return match metric {
            CheckMetric::SuccessRate => Some(c.solved as f64 / c.trials.max(1) as f64),
            CheckMetric::MedianRatioOwn => c.ratio,
            CheckMetric::MinRatioOwn => c.ratio_min,
            CheckMetric::MaxRatioOwn => c.ratio_max,
            CheckMetric::MedianBestCost => c.cost,
            _ => None,
        };
    }
    match metric {
        CheckMetric::MaxPolishGap => r.polish.as_ref().and_then(|p| p.gap.map(|g| g.max)),
        CheckMetric::MedianPolishedCost => r
            .polish
            .as_ref()
            .and_then(|p| p.polished_cost.map(|c| c.median)),
        CheckMetric::SuccessRate => Some(r.summary.success.rate),
        CheckMetric::OptimalClassShare => r.obstacles.as_ref().and_then(|o| o.optimal_class_share),
        CheckMetric::MaxPenetration => r.obstacles.as_ref().and_then(|o| o.max_penetration),
        CheckMetric::MaxReferencePenetration => r
            .obstacles
            .as_ref()
            .and_then(|o| o.max_reference_penetration),
        CheckMetric::MaxBracket => r.obstacles.as_ref().and_then(|o| o.max_bracket),
        CheckMetric::MedianRatioOwn => r.gaps.ratio_own.map(|s| s.median),
        CheckMetric::MinRatioOwn => r.gaps.ratio_own.map(|s| s.min),
        CheckMetric::MaxRatioOwn => r.gaps.ratio_own.map(|s| s.max),
        CheckMetric::MedianRatioBest => r.gaps.ratio_best.map(|s| s.median),
        CheckMetric::MedianFirstCost => r.summary.first_cost.map(|s| s.median),
        CheckMetric::MedianBestCost => r.summary.best_cost.map(|s| s.median),
        CheckMetric::MeanFirstIteration => r.summary.first_iteration.map(|s| s.mean),
    }
}

/// Evaluate every check against the results (found by experiment and planner name).
pub fn evaluate<'a>(
    checks: &[CheckSpec],
    find: impl Fn(&str, &str) -> Option<&'a PlannerResult>,
) -> Vec<CheckOutcome> {
    checks
        .iter()
        .map(|check| {
            let found = find(&check.experiment, &check.planner);
            let unfinished = found.map_or(0, |r| r.summary.unfinished);
            let measured = found.and_then(|r| measure(check.metric, r, check.at_iteration));
            let passed = unfinished == 0
                && measured.is_some_and(|v| {
                    check.min.is_none_or(|lo| v >= lo) && check.max.is_none_or(|hi| v <= hi)
                });
            CheckOutcome {
                check: check.clone(),
                measured,
                passed,
                unfinished,
            }
        })
        .collect()
}
