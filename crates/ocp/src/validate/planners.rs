//! Validation of `[planners.NAME]` tables.

use super::Ctx;
use crate::error::SpecError;
use crate::spec::ProblemFile;

pub(crate) fn validate_planners(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    let p = &spec.problem;
    for (name, planner) in &spec.planners {
        let key = |k: &str| format!("planners.{name}.{k}");
        let mut p_values = vec![(key("prob_contr"), planner.prob_contr)];
        if let Some(s) = &planner.schedule {
            p_values.push((key("schedule.p_start"), s.p_start));
            p_values.push((key("schedule.p_end"), s.p_end));
            if s.ramp_nodes == Some(0) {
                return Err(ctx.err(key("schedule.ramp_nodes"), "must be at least 1"));
            }
        }
        for (k, v) in &p_values {
            let v = ctx.finite(k, *v)?;
            if !(0.0..=1.0).contains(&v) {
                return Err(ctx.err(
                    k.clone(),
                    format!("must be a probability in [0, 1] (got {v})"),
                ));
            }
        }
        if planner.max_iter == Some(0) {
            return Err(ctx.err(key("max_iter"), "must be at least 1"));
        }
        // p < 1 means some draws are integers: every control dimension needs one.
        let (p_key, p_min) = match &planner.schedule {
            Some(s) if s.p_start <= s.p_end => (key("schedule.p_start"), s.p_start),
            Some(s) => (key("schedule.p_end"), s.p_end),
            None => (key("prob_contr"), planner.prob_contr),
        };
        if p_min < 1.0 {
            for (i, (lo, hi)) in p.u_min.iter().zip(&p.u_max).enumerate() {
                if lo.ceil() > hi.floor() {
                    return Err(ctx.err(
                        p_key.clone(),
                        format!(
                            "is below 1, so integer controls are drawn, but there is no integer in \
                             [problem.u_min[{i}], problem.u_max[{i}]] = [{lo}, {hi}]"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
