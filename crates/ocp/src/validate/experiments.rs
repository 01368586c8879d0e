//! Validation of `[experiments.NAME]` tables and `[[checks]]`.

use super::Ctx;
use crate::error::SpecError;
use crate::limits;
use crate::spec::ProblemFile;

pub(crate) fn validate_experiments(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    let showcases: Vec<&String> = spec
        .experiments
        .iter()
        .filter(|(_, e)| e.showcase)
        .map(|(n, _)| n)
        .collect();
    if let [_, second, ..] = showcases[..] {
        return Err(ctx.err(
            format!("experiments.{second}.showcase"),
            format!(
                "only one experiment can be the showcase (also set in `{}`)",
                showcases[0]
            ),
        ));
    }
    for (name, exp) in &spec.experiments {
        // The name becomes part of file names (anytime_<name>.svg).
        crate::problem::check_name(name).map_err(|why| {
            ctx.err(
                format!("experiments.{}", name.escape_debug()),
                format!("the experiment name {why}"),
            )
        })?;
        if exp.trials == 0 {
            return Err(ctx.err(format!("experiments.{name}.trials"), "must be at least 1"));
        }
        if exp.trials > limits::MAX_TRIALS {
            return Err(ctx.err(
                format!("experiments.{name}.trials"),
                format!(
                    "{} trials is beyond the limit of {} (MAX_TRIALS, see ocp::limits)",
                    exp.trials,
                    limits::MAX_TRIALS
                ),
            ));
        }
        let list_len = |key: &str, len: usize, max: usize, limit: &str| {
            if len > max {
                Err(ctx.err(
                    format!("experiments.{name}.{key}"),
                    format!(
                        "{len} entries is beyond the limit of {max} ({limit}, see ocp::limits)"
                    ),
                ))
            } else {
                Ok(())
            }
        };
        list_len(
            "checkpoints",
            exp.checkpoints.len(),
            limits::MAX_CHECKPOINTS,
            "MAX_CHECKPOINTS",
        )?;
        list_len(
            "peers",
            exp.peers.len(),
            limits::MAX_LIST_ENTRIES,
            "MAX_LIST_ENTRIES",
        )?;
        if let Some(list) = &exp.planners {
            if list.is_empty() {
                return Err(ctx.err(format!("experiments.{name}.planners"), "must not be empty"));
            }
            list_len(
                "planners",
                list.len(),
                limits::MAX_LIST_ENTRIES,
                "MAX_LIST_ENTRIES",
            )?;
            for (i, p) in list.iter().enumerate() {
                if !spec.planners.contains_key(p) {
                    return Err(ctx.err(
                        format!("experiments.{name}.planners[{i}]"),
                        format!("no planner `{p}` in [planners]"),
                    ));
                }
                if let Some(j) = list[..i].iter().position(|q| q == p) {
                    return Err(ctx.err(
                        format!("experiments.{name}.planners[{i}]"),
                        format!(
                            "planner `{p}` is listed twice (also at planners[{j}]); each planner \
                             runs once per experiment"
                        ),
                    ));
                }
            }
        }
        for (i, k) in exp.checkpoints.iter().enumerate() {
            if *k == 0 {
                return Err(ctx.err(
                    format!("experiments.{name}.checkpoints[{i}]"),
                    "must be at least 1",
                ));
            }
            if i > 0 && *k <= exp.checkpoints[i - 1] {
                return Err(ctx.err(
                    format!("experiments.{name}.checkpoints[{i}]"),
                    format!(
                        "must be above the previous checkpoint {} (list them in increasing order)",
                        exp.checkpoints[i - 1]
                    ),
                ));
            }
        }
        for (i, peer) in exp.peers.iter().enumerate() {
            let key = |k: &str| format!("experiments.{name}.peers[{i}].{k}");
            if peer.at_iteration == 0 {
                return Err(ctx.err(key("at_iteration"), "must be at least 1"));
            }
            for (k, v) in [
                ("ratio", peer.ratio),
                ("cost", peer.cost),
                ("steps", peer.steps),
            ] {
                if let Some(v) = v {
                    let v = ctx.finite(&key(k), v)?;
                    if v < 0.0 {
                        return Err(ctx.err(key(k), format!("must be >= 0 (got {v})")));
                    }
                }
            }
        }
        if let Some(paper) = &exp.paper {
            let key = |k: &str| format!("experiments.{name}.paper.{k}");
            for (k, v) in [
                ("success_rate", paper.success_rate),
                ("iterations", paper.iterations),
                ("steps", paper.steps),
                ("cost", paper.cost),
            ] {
                if let Some(v) = v {
                    let v = ctx.finite(&key(k), v)?;
                    if v < 0.0 {
                        return Err(ctx.err(key(k), format!("must be >= 0 (got {v})")));
                    }
                }
            }
            if paper.trials == Some(0) {
                return Err(ctx.err(key("trials"), "must be at least 1"));
            }
            if let Some(r) = paper.success_rate
                && !(0.0..=1.0).contains(&r)
            {
                return Err(ctx.err(key("success_rate"), format!("must be in [0, 1] (got {r})")));
            }
        }
    }
    Ok(())
}

pub(crate) fn validate_checks(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    if spec.checks.len() > limits::MAX_LIST_ENTRIES {
        return Err(ctx.err(
            "checks",
            format!(
                "{} checks is beyond the limit of {} (MAX_LIST_ENTRIES, see ocp::limits)",
                spec.checks.len(),
                limits::MAX_LIST_ENTRIES
            ),
        ));
    }
    for (i, check) in spec.checks.iter().enumerate() {
        let key = |k: &str| format!("checks[{i}].{k}");
        let Some(exp) = spec.experiments.get(&check.experiment) else {
            return Err(ctx.err(
                key("experiment"),
                format!("no experiment `{}` in [experiments]", check.experiment),
            ));
        };
        let runs_planner = match &exp.planners {
            Some(list) => list.contains(&check.planner),
            None => spec.planners.contains_key(&check.planner),
        };
        if !runs_planner {
            return Err(ctx.err(
                key("planner"),
                format!(
                    "experiment `{}` does not run a planner `{}`",
                    check.experiment, check.planner
                ),
            ));
        }
        if let Some(k) = check.at_iteration {
            if k == 0 {
                return Err(ctx.err(key("at_iteration"), "must be at least 1"));
            }
            if !check.metric.has_anytime_value() {
                return Err(ctx.err(
                    key("at_iteration"),
                    format!(
                        "metric `{}` has no value at an earlier iteration (use success_rate, \
                         median_ratio_own, min_ratio_own, max_ratio_own or median_best_cost)",
                        check.metric.name()
                    ),
                ));
            }
        }
        if matches!(
            check.metric,
            crate::spec::CheckMetric::MaxPolishGap | crate::spec::CheckMetric::MedianPolishedCost
        ) && spec
            .planners
            .get(&check.planner)
            .and_then(|p| p.get("polish"))
            .is_none_or(|v| v.as_bool() != Some(true))
        {
            return Err(ctx.err(
                key("metric"),
                format!(
                    "`{}` needs a polished planner, and planner `{}` does not set polish = true",
                    check.metric.name(),
                    check.planner
                ),
            ));
        }
        if check.min.is_none() && check.max.is_none() {
            return Err(ctx.err(key("min"), "a check needs `min`, `max` or both"));
        }
        for (k, v) in [("min", check.min), ("max", check.max)] {
            if let Some(v) = v {
                ctx.finite(&key(k), v)?;
            }
        }
        if let (Some(lo), Some(hi)) = (check.min, check.max)
            && lo > hi
        {
            return Err(ctx.err(key("min"), format!("{lo} is above max = {hi}")));
        }
    }
    Ok(())
}
