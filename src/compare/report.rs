//! report.md, trials.csv and summary.json.

use std::fmt::Write as _;

use serde::Serialize;

use super::checks::CheckOutcome;
use super::results::{ExperimentResult, ShowcaseRun, StageTime, TrialRow};
use crate::fmt::opt;
use crate::stats::{MedianInterval, Summary};

/// Everything summary.json holds (and report.md shows).
#[derive(Debug, Clone, Serialize)]
pub struct CompareSummary {
    /// Problem name.
    pub problem: String,
    /// Problem file.
    pub file: String,
    /// The problem file's parameters, as parsed.
    pub spec: ocp::spec::ProblemFile,
    /// Versions of the tool and the solvers.
    pub versions: Versions,
    /// Per experiment and planner.
    pub experiments: Vec<ExperimentResult>,
    /// The run shown in the figures and the recording.
    pub showcase: Option<ShowcaseRun>,
    /// Gap checks.
    pub checks: Vec<CheckOutcome>,
    /// Wall time per stage.
    pub timings: Vec<StageTime>,
    /// Output files written (relative to the output directory).
    pub files: Vec<String>,
}

/// Versions that the numbers depend on.
#[derive(Debug, Clone, Serialize)]
pub struct Versions {
    /// rrt-control.
    pub rrt_control: String,
    /// clarabel (the QP reference).
    pub clarabel: String,
    /// ode_solvers (the dopri5 and rk4 integrators).
    pub ode_solvers: String,
    /// rerun (the recording format).
    pub rerun: String,
}

impl Versions {
    /// The versions this binary was built with.
    pub fn current() -> Self {
        Self {
            rrt_control: env!("CARGO_PKG_VERSION").into(),
            clarabel: "0.11.1".into(),
            ode_solvers: "0.6.2".into(),
            rerun: "0.36.3".into(),
        }
    }
}

/// Column names of trials.csv.
pub const CSV_HEADER: &[&str] = &[
    "experiment",
    "planner",
    "trial",
    "seed",
    "start",
    "success",
    "first_iteration",
    "first_steps",
    "first_cost",
    "best_steps",
    "best_cost",
    "iterations",
    "tree_nodes",
    "qp_own_cost",
    "qp_own_status",
    "ratio_own",
    "best_horizon_status",
    "best_horizon_steps",
    "qp_best_cost",
    "ratio_best",
    "ref_naive_cost",
    "ref_path_cost",
    "plan_seconds",
    "polish_solver",
    "polish_status",
    "polish_accepted",
    "polished_cost",
    "polish_gap",
    "stop_reason",
    "unfinished",
];

/// The columns trials.csv adds among obstacles.
pub const OBSTACLE_CSV_HEADER: &[&str] = &[
    "global_status",
    "lower_bound",
    "ratio_lower",
    "bracket",
    "relaxation_cost",
    "local_trap_cost",
    "class",
    "optimal_class",
    "penetration",
    "reference_penetration",
    "best_lower_bound",
];

/// Column names of anytime.csv.
pub const ANYTIME_CSV_HEADER: &[&str] = &[
    "experiment",
    "planner",
    "trial",
    "iteration",
    "seconds",
    "cost",
    "steps",
    "connected_steps",
    "qp_own_cost",
    "ratio_own",
];

/// anytime.csv: one row per improvement of each trial's best cost.
pub fn anytime_csv(rows: &[TrialRow]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(ANYTIME_CSV_HEADER)?;
    for row in rows {
        let r = &row.record;
        for p in &row.anytime {
            w.write_record([
                r.experiment.clone(),
                r.planner.clone(),
                r.trial.to_string(),
                p.iteration.to_string(),
                format!("{:.6}", p.seconds),
                p.cost.to_string(),
                p.steps.to_string(),
                p.connected_steps.to_string(),
                cell(p.qp_own),
                cell(p.ratio_own),
            ])?;
        }
    }
    Ok(w.into_inner()?)
}

/// A stop reason as trials.csv writes it (the kebab-case of `planners::StopReason`).
pub fn stop_reason_name(r: planners::StopReason) -> &'static str {
    use planners::StopReason::*;
    match r {
        FirstSolution => "first-solution",
        MaxIterations => "max-iterations",
        MaxNodes => "max-nodes",
        TimeLimit => "time-limit",
        Exhausted => "exhausted",
        Deadline => "deadline",
    }
}

fn cell<T: ToString>(v: Option<T>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

/// trials.csv: one row per trial (floats in full precision, empty cells for missing values).
pub fn trials_csv(rows: &[TrialRow]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Among obstacles, the bracket, class and re-check columns follow (an obstacle-free
    // file's trials.csv is unchanged).
    let obstacles = rows.iter().any(|r| r.obstacles.is_some());
    let mut header: Vec<&str> = CSV_HEADER.to_vec();
    if obstacles {
        header.extend(OBSTACLE_CSV_HEADER);
    }
    w.write_record(&header)?;
    for row in rows {
        let r = &row.record;
        let start: Vec<String> = r.start.iter().map(|v| v.to_string()).collect();
        let record = [
            r.experiment.clone(),
            r.planner.clone(),
            r.trial.to_string(),
            r.seed.to_string(),
            start.join(" "),
            r.success.to_string(),
            cell(r.first_iteration),
            cell(r.first_steps),
            cell(r.first_cost),
            cell(r.best_steps),
            cell(r.best_cost),
            r.iterations.to_string(),
            r.tree_nodes.to_string(),
            cell(row.qp_own),
            row.qp_own_status.clone().unwrap_or_default(),
            cell(row.ratio_own),
            row.best_horizon_status.clone().unwrap_or_default(),
            cell(row.best_horizon_steps),
            cell(row.qp_best),
            cell(row.ratio_best),
            cell(row.ref_naive),
            cell(r.scp_from_path),
            format!("{:.6}", r.seconds),
            cell(r.polished.as_ref().map(|p| p.solver)),
            cell(r.polished.as_ref().map(|p| p.status.clone())),
            cell(r.polished.as_ref().map(|p| p.accepted)),
            cell(r.polished.as_ref().map(|p| p.cost)),
            cell(row.polish_gap),
            stop_reason_name(r.stop_reason).to_string(),
            r.unfinished.to_string(),
        ];
        let mut record = record.to_vec();
        if obstacles {
            let o = row.obstacles.clone().unwrap_or_default();
            record.extend([
                o.global_status.unwrap_or_default(),
                cell(o.lower_bound),
                cell(o.ratio_lower),
                cell(o.bracket),
                cell(o.relaxation),
                cell(o.local_trap),
                o.class.unwrap_or_default(),
                cell(o.optimal_class),
                cell(o.penetration),
                cell(o.reference_penetration),
                cell(o.best_lower_bound),
            ]);
        }
        w.write_record(&record)?;
    }
    Ok(w.into_inner()?)
}

/// "1.388 [1.210, 1.520]": a median and its 95% bootstrap interval (∞ for an unbounded
/// end); "-" without one.
pub fn median_ci(m: Option<&MedianInterval>, digits: usize) -> String {
    let end = |v: f64| {
        if v == f64::INFINITY {
            "∞".to_string()
        } else {
            format!("{v:.digits$}")
        }
    };
    match m {
        Some(m) if m.median.is_finite() => {
            format!("{} [{}, {}]", end(m.median), end(m.lower), end(m.upper))
        }
        _ => "-".into(),
    }
}

/// The median with its interval, then q1, q3, min, max.
fn summary_cells(s: Option<&Summary>, ci: Option<&MedianInterval>, digits: usize) -> String {
    match s {
        Some(s) => format!(
            "{} | {} | {} | {} | {}",
            median_ci(ci, digits),
            opt(Some(s.q1), digits),
            opt(Some(s.q3), digits),
            opt(Some(s.min), digits),
            opt(Some(s.max), digits)
        ),
        None => "- | - | - | - | -".into(),
    }
}

/// A value of the problem file as its TOML keys, `kind = "oscillator", omega = 1.0`
/// (not a Rust Debug dump); its Debug text only if it does not serialise to a table.
fn toml_line<T: Serialize + std::fmt::Debug>(v: &T) -> String {
    match toml::Table::try_from(v) {
        Ok(t) => format!("`{}`", crate::roster::table_line(&t)),
        Err(_) => format!("`{v:?}`"),
    }
}

/// report.md, each `## ` section between mdBook anchors (see `report_anchors`).
pub fn report_markdown(s: &CompareSummary, command: &str) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Comparison: `{}`\n", s.problem);
    if let Some(d) = &s.spec.description {
        let _ = writeln!(md, "{d}\n");
    }
    let _ = writeln!(
        md,
        "Written by `{command}` (rrt-control {}). Every number below comes from that command; \
         trials.csv has one row per trial and summary.json all of this page.\n",
        s.versions.rrt_control
    );
    md.push_str(&super::unfinished::note(s));

    let _ = writeln!(md, "## The paper's figures beside ours\n");
    let _ = writeln!(
        md,
        "Iterations, steps and J are those of the first solution, over successful trials: the \
         mean of the iterations (the paper reports a mean), and medians with their 95% \
         bootstrap interval in brackets (percentile bootstrap, {} resamples, fixed seed). \
         Success is within the iteration budget, with its 95% Wilson interval. A polished \
         planner's polished cost is in the last column (median [95% CI]).\n",
        crate::stats::BOOTSTRAP_RESAMPLES
    );
    let _ = writeln!(
        md,
        "| experiment | planner | trials | success (95% CI) | iterations: mean | median [95% CI] | steps: median | J: median [95% CI] | polished J |"
    );
    let _ = writeln!(md, "|---|---|---:|---|---:|---:|---:|---:|---:|");
    for e in &s.experiments {
        for p in &e.planners {
            let m = &p.summary;
            let ci = &p.intervals;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.1}% ({:.1}–{:.1}) | {} | {} | {} | {} | {} |",
                e.name,
                m.planner,
                m.success.trials,
                100.0 * m.success.rate,
                100.0 * m.success.lower,
                100.0 * m.success.upper,
                opt(m.first_iteration.map(|v| v.mean), 1),
                median_ci(ci.first_iteration.as_ref(), 0),
                opt(m.first_steps.map(|v| v.median), 0),
                median_ci(ci.first_cost.as_ref(), 3),
                if p.polish.is_some() {
                    median_ci(ci.polished_cost.as_ref(), 3)
                } else {
                    "-".into()
                },
            );
        }
        if let Some(p) = &e.paper {
            let _ = writeln!(
                md,
                "| {} | **the paper** | {} | {} | {} | - | {} | {} | - |",
                e.name,
                p.trials.map_or("-".into(), |t| t.to_string()),
                p.success_rate
                    .map_or("-".into(), |r| format!("{:.0}%", 100.0 * r)),
                opt(p.iterations, 0),
                opt(p.steps, 0),
                opt(p.cost, 3),
            );
        }
    }

    let scp = s
        .experiments
        .iter()
        .flat_map(|e| &e.planners)
        .any(|p| p.gaps.reference == super::ReferenceKind::Scp);
    if scp && !s.spec.obstacles.is_empty() {
        // Among obstacles a nonlinear system's reference is SCP holding each path's class.
        let _ = writeln!(md, "\n## Gaps to the best known cost\n");
        let _ = writeln!(
            md,
            "The system is nonlinear and has obstacles: the reference at a path's own N is the \
             least cost SCP among the obstacles reached from the paths of that N (warm-started \
             from each, holding its class; see *Among the obstacles*), the best-horizon one \
             the least over every N. Both are **best known** costs, not bounds.\n"
        );
    } else if scp {
        let _ = writeln!(md, "\n## Gaps to the SCP local optimum\n");
        let _ = writeln!(
            md,
            "The system is nonlinear: the reference at a path's own N steps is sequential convex \
             programming (Clarabel, trust region) from the same start, with the same dt, \
             integrator, goal ball and bounds — the better of two runs, one from a naive start \
             (zero controls) and one warm-started from the planner's path. It is a local \
             optimum, not a lower bound: a ratio below 1 would mean the planner found a better \
             one. There is no best-horizon reference for a nonlinear system (its row is empty).\n"
        );
        for e in &s.experiments {
            for p in &e.planners {
                let g = &p.gaps;
                let _ = writeln!(
                    md,
                    "- {} / {}: both warm starts solved in {} trials: the same optimum in {}, the \
                     path's lower in {}, the naive start's lower in {} (trials.csv: \
                     `ref_naive_cost`, `ref_path_cost`).",
                    e.name,
                    p.summary.planner,
                    g.scp_same_optimum + g.scp_path_lower + g.scp_naive_lower,
                    g.scp_same_optimum,
                    g.scp_path_lower,
                    g.scp_naive_lower
                );
            }
        }
        let _ = writeln!(md);
    } else {
        let _ = writeln!(md, "\n## Gaps to the QP optimum\n");
        match s.spec.problem.time_weight.filter(|rho| *rho > 0.0) {
            None => {
                let _ = writeln!(
                    md,
                    "ratio = J_tree / J*_QP from the same start, with the same dt, goal ball and \
                     bounds. *Own horizon*: the QP over the path's own N steps — a true lower \
                     bound, so every ratio is >= 1 up to integration error. *Best horizon*: the \
                     QP at the N* <= max_iter that minimises J*; a planner that keeps its paths \
                     short is far from it.\n"
                );
            }
            Some(rho) => {
                let _ = writeln!(
                    md,
                    "The cost is time + energy: J = ∫ ({rho} + 1/2 Σ r_i u_i^2) dt \
                     (`time_weight = {rho}`), so a path of N steps pays {rho} N dt for its time \
                     and every J* below includes that constant. ratio = J_tree / J*_QP from the \
                     same start, with the same dt, goal ball and bounds. *Own horizon*: the QP \
                     over the path's own N steps — a true lower bound, so every ratio is >= 1 up \
                     to integration error. *Best horizon*: the QP at the N* <= max_iter that \
                     minimises time + energy; the energy falls with N and the time cost rises, \
                     so N* is interior and the best-horizon ratio is a ratio to the true \
                     time-energy optimum over every horizon of the planner's dt (the showcase's \
                     `pmp (free time)` row is the continuous one: free final time, H = 0 at \
                     T*).\n"
                );
            }
        }
    }
    let _ = writeln!(
        md,
        "The median's 95% bootstrap interval is in brackets. A polished planner has rows for \
         its raw paths and for its polished ones (J_polished / J*).\n"
    );
    let _ = writeln!(
        md,
        "| experiment | planner | horizon | median [95% CI] | q1 | q3 | min | max | n |"
    );
    let _ = writeln!(md, "|---|---|---|---:|---:|---:|---:|---:|---:|");
    for e in &s.experiments {
        for p in &e.planners {
            let ci = &p.intervals;
            let mut lines = vec![
                ("own N", p.gaps.ratio_own, ci.ratio_own),
                ("best N*", p.gaps.ratio_best, ci.ratio_best),
            ];
            if p.polish.is_some() {
                lines.push((
                    "own N, polished",
                    ci.polished_ratio_own_summary,
                    ci.polished_ratio_own,
                ));
                if !scp {
                    lines.push((
                        "best N*, polished",
                        ci.polished_ratio_best_summary,
                        ci.polished_ratio_best,
                    ));
                }
            }
            for (label, sum, m) in lines {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} |",
                    e.name,
                    p.summary.planner,
                    label,
                    summary_cells(sum.as_ref(), m.as_ref(), 3),
                    sum.map_or(0, |s| s.n)
                );
            }
        }
    }
    for e in &s.experiments {
        for p in &e.planners {
            let g = &p.gaps;
            if g.zero_optimum > 0 {
                let _ = writeln!(
                    md,
                    "\n{} / {}: for {} successful trials the own-horizon optimum is 0 to solver \
                     precision (<= {:e}: the free motion reaches the goal ball in N steps); no \
                     ratio is formed for them.",
                    e.name,
                    p.summary.planner,
                    g.zero_optimum,
                    super::gaps::ZERO_OPTIMUM
                );
            }
            if g.best_unresolved > 0 {
                let budget = match super::gaps::BEST_HORIZON_QPS {
                    0 => "uses the closed form only (no QP)".to_string(),
                    1 => "solves at most one QP beyond the closed form".to_string(),
                    n => format!("solves at most {n} QPs beyond the closed form"),
                };
                let _ = writeln!(
                    md,
                    "\n{} / {}: the best horizon of {} successful trials is not resolved: the \
                     state box is active at the unconstrained optimum, and the per-trial search \
                     {budget}. They are left out of the best-horizon row, not guessed.",
                    e.name, p.summary.planner, g.best_unresolved,
                );
            }
            if g.best_zero_optimum > 0 {
                let _ = writeln!(
                    md,
                    "\n{} / {}: from the starts of {} successful trials the free motion passes \
                     through the goal ball within max_iter steps (best-horizon optimum 0); no \
                     best-horizon ratio is formed for them.",
                    e.name, p.summary.planner, g.best_zero_optimum
                );
            }
        }
    }
    if s.experiments
        .iter()
        .flat_map(|e| &e.planners)
        .any(|p| p.gaps.qp_own_unsolved > 0)
    {
        let _ = writeln!(
            md,
            "\nSome own-horizon QPs were not solved; see trials.csv (`qp_own_status`)."
        );
    }

    super::report_sections::obstacles(&mut md, s);
    super::report_sections::anytime(&mut md, s);
    super::report_sections::polish(&mut md, s);
    super::report_sections::coarse_to_fine(&mut md, s);
    super::report_sections::arena(&mut md, s);

    if let Some(show) = &s.showcase {
        let _ = writeln!(md, "\n## The showcase run and its references\n");
        let start: Vec<String> = show.start.iter().map(|v| format!("{v:.3}")).collect();
        let _ = writeln!(
            md,
            "Experiment `{}`, trial {} (planner seed {}), start ({}). Figures and the recording \
             show this run.\n",
            show.experiment,
            show.trial,
            show.seed,
            start.join(", ")
        );
        let _ = writeln!(
            md,
            "| planner | first solution at iteration | tree nodes at the end | best path: steps | best path: J |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---:|");
        for p in &show.paths {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                p.planner,
                cell(p.first_iteration),
                p.tree_nodes,
                cell(p.steps),
                opt(p.cost, 4)
            );
        }
        let _ = writeln!(
            md,
            "\n| reference | terminal | N | T [s] | status | J* | max \\|u\\| | solve time |"
        );
        let _ = writeln!(md, "|---|---|---:|---:|---|---:|---:|---:|");
        for r in &show.references {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.2} | {} | {} | {} | {:.2} ms |",
                r.solver,
                r.terminal,
                r.steps,
                r.horizon,
                r.status,
                opt(r.cost, 6),
                opt(r.max_abs_control, 3),
                1e3 * r.solve_seconds
            );
        }
    }

    let _ = writeln!(md, "\n## Figures\n");
    for f in s.files.iter().filter(|f| f.ends_with(".svg")) {
        let _ = writeln!(md, "![{f}]({f})\n");
    }
    if let Some(rrd) = s.files.iter().find(|f| f.ends_with(".rrd")) {
        let _ = writeln!(
            md,
            "The Rerun recording `{rrd}` (git-ignored) animates the tree on the `iteration` \
             timeline: `rerun {rrd}` after `pip install rerun-sdk=={}`.\n",
            s.versions.rerun
        );
    }

    let _ = writeln!(md, "## Gap checks\n");
    if s.checks.is_empty() {
        let _ = writeln!(md, "The problem file defines no checks.\n");
    } else {
        let _ = writeln!(
            md,
            "| result | experiment | planner | metric | measured | bound | why |"
        );
        let _ = writeln!(md, "|---|---|---|---|---:|---|---|");
        for c in &s.checks {
            let k = &c.check;
            let bound = match (k.min, k.max) {
                (Some(lo), Some(hi)) => format!("[{lo}, {hi}]"),
                (Some(lo), None) => format!(">= {lo}"),
                (None, Some(hi)) => format!("<= {hi}"),
                (None, None) => "-".into(),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} |",
                if c.passed { "pass" } else { "**FAIL**" },
                k.experiment,
                k.planner,
                k.metric.name(),
                opt(c.measured, 6),
                bound,
                k.reason.clone().unwrap_or_default()
            );
        }
    }

    let _ = writeln!(md, "\n## The problem\n");
    let p = &s.spec.problem;
    let _ = writeln!(
        md,
        "- file: `{}`; system: {}",
        s.file,
        toml_line(&s.spec.system)
    );
    let _ = writeln!(
        md,
        "- x0 = {:?}, goal = {:?}, goal_tol = {}, state box {:?}..{:?}, u in {:?}..{:?}",
        p.x0, p.goal, p.goal_tol, p.state_min, p.state_max, p.u_min, p.u_max
    );
    let _ = writeln!(
        md,
        "- dt = {}, t_max = {} (max_iter = floor(t_max / dt)), integrator `{}`",
        p.dt,
        p.t_max,
        s.spec.integrator.name()
    );
    if let Some(rho) = p.time_weight {
        let r = p
            .cost_weights
            .as_ref()
            .map_or("1".to_string(), |w| format!("{w:?}"));
        let _ = writeln!(
            md,
            "- cost: J = ∫ (time_weight + 1/2 Σ r_i u_i^2) dt with time_weight = {rho}, r = {r}"
        );
    }
    for (name, planner) in &s.spec.planners {
        let _ = writeln!(
            md,
            "- planner `{name}`: {}",
            crate::roster::table_line(planner)
        );
    }
    for e in &s.experiments {
        let _ = writeln!(
            md,
            "- experiment `{}`: starts `{}`, {} trials, seed {}{}",
            e.name,
            e.starts,
            e.trials,
            e.seed,
            e.description
                .as_ref()
                .map_or(String::new(), |d| format!(" — {d}"))
        );
    }
    if !s.spec.assumptions.is_empty() {
        let _ = writeln!(md, "\nAssumptions where the source is silent:\n");
        for (k, v) in &s.spec.assumptions {
            let _ = writeln!(md, "- `{k}`: {v}");
        }
    }

    let _ = writeln!(md, "\n## Versions and timings\n");
    let v = &s.versions;
    let _ = writeln!(
        md,
        "rrt-control {}, clarabel {}, ode_solvers {}, rerun {}.\n",
        v.rrt_control, v.clarabel, v.ode_solvers, v.rerun
    );
    let _ = writeln!(md, "| stage | wall time |");
    let _ = writeln!(md, "|---|---:|");
    for t in &s.timings {
        let _ = writeln!(md, "| {} | {:.2} s |", t.stage, t.seconds);
    }
    super::report_anchors::anchor_sections(&md)
}
