//! Sections of report.md beyond the paper: the anytime table (with other tools' figures
//! beside ours), raw against polished cost, and the coarse-to-fine schedule against the
//! paper's constant p.

use std::fmt::Write as _;

use super::report::CompareSummary;
use crate::fmt::opt;

/// ` [lo, hi]` of a median's interval, `∞` for an infinite end; empty when there is none.
fn interval(ci: Option<(f64, f64)>, digits: usize) -> String {
    let end = |v: f64| {
        if v.is_finite() {
            format!("{v:.digits$}")
        } else {
            "∞".to_string()
        }
    };
    ci.map_or_else(String::new, |(lo, hi)| {
        format!(" [{}, {}]", end(lo), end(hi))
    })
}

/// After an anytime table: for each planner with `goal_connection`, how much of its best
/// paths the exact steering drove at each checkpoint.
fn goal_connections(
    md: &mut String,
    s: &CompareSummary,
    e: &super::results::ExperimentResult,
    ks: &[u64],
) {
    for p in &e.planners {
        let Some(m) = s
            .spec
            .planners
            .get(&p.summary.planner)
            .and_then(crate::roster::shipped_settings)
            .and_then(|(_, _, settings)| settings.goal_connection)
        else {
            continue;
        };
        let cells: Vec<String> = ks
            .iter()
            .filter_map(|k| p.checkpoints.iter().find(|c| c.iteration == *k))
            .map(|c| {
                format!(
                    "{} of {} at {}",
                    opt(c.connected_steps, 0),
                    opt(c.steps, 0),
                    c.iteration
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "\n`{}` uses goal connection: from each new node it tries the exact least-energy \
             control sequence of at most {m} steps into the goal ball (a steering function of \
             the linear dynamics, not random controls). Median steps of the best path driven by \
             it, of its N: {}.",
            p.summary.planner,
            cells.join(", ")
        );
    }
}

/// A table's head and rule: `| planner |`, then for each checkpoint k the `columns` titles
/// `title(k)` gives (right-aligned).
fn checkpoint_head(ks: &[u64], columns: usize, title: impl Fn(u64) -> String) -> (String, String) {
    let mut head = "| planner |".to_string();
    let mut rule = "|---|".to_string();
    for &k in ks {
        head.push_str(&title(k));
        rule.push_str(&"---:|".repeat(columns));
    }
    (head, rule)
}

/// A planner's row start and its cells at each checkpoint: `cell(c)` where it has one, else
/// `missing`.
fn checkpoint_row(
    p: &super::results::PlannerResult,
    ks: &[u64],
    missing: &str,
    cell: impl Fn(&super::anytime::Checkpoint) -> String,
) -> String {
    let mut line = format!("| {} |", p.summary.planner);
    for k in ks {
        match p.checkpoints.iter().find(|c| c.iteration == *k) {
            Some(c) => line.push_str(&cell(c)),
            None => line.push_str(missing),
        }
    }
    line
}

/// The anytime table's companion: median J / J*(N*) with its interval at each checkpoint,
/// against the best-horizon optimum (among obstacles the certified global optimum), when the
/// trials have one.
fn against_best_horizon(md: &mut String, e: &super::results::ExperimentResult, ks: &[u64]) {
    let has = e
        .planners
        .iter()
        .any(|p| p.checkpoints.iter().any(|c| c.ratio_best.is_some()));
    if !has {
        return;
    }
    let _ = writeln!(
        md,
        "\nThe same best paths against the best-horizon optimum J*(N*) of their start (the \
         certified global optimum over every N among obstacles, the `best N*` rows of the gaps \
         above): median J / J*(N*) with its 95% bootstrap interval, unsolved trials as +inf.\n"
    );
    let (head, rule) = checkpoint_head(ks, 1, |k| format!(" {k} it.: J / J* |"));
    let _ = writeln!(md, "{head}\n{rule}");
    for p in &e.planners {
        let line = checkpoint_row(p, ks, " - |", |c| {
            format!(
                " {}{} |",
                opt(c.ratio_best, 3),
                interval(c.ratio_best_ci95, 3)
            )
        });
        let _ = writeln!(md, "{line}");
    }
}

/// `## Anytime` — per experiment with checkpoints: ratio / J (N) of each planner at each.
pub fn anytime(md: &mut String, s: &CompareSummary) {
    let with: Vec<_> = s
        .experiments
        .iter()
        .filter(|e| {
            e.planners
                .first()
                .is_some_and(|p| !p.checkpoints.is_empty())
                && !s.spec.experiments[&e.name].checkpoints.is_empty()
        })
        .collect();
    if with.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n## Anytime: best cost, its N and its ratio by iteration count\n"
    );
    let _ = writeln!(
        md,
        "Each cell is *median ratio / median J (median N)* over the experiment's trials of the \
         best path found by that iteration; ratio = J / J*_QP(N) at the path's own N, from the \
         same start. A trial without a path by then counts as +inf, so `-` means at most half \
         the trials had one. `solved` is how many had. A planner that stops at its first \
         solution keeps that path at later counts. Read ratio and J together: a longer path \
         has a lower optimum, so its ratio can rise while its cost falls. The brackets after \
         a ratio are the 95% percentile-bootstrap confidence interval of its median (2000 \
         resamples of the trials, seeded; ∞ when too many resamples have no path). `time per \
         trial` is the mean wall time of one trial's whole budget (its planner's `max_iter` \
         or batches; trials run in parallel, one per core), so planners can be read at equal \
         iterations across a row and at equal time by the curves against wall time.\n"
    );
    for e in with {
        let spec = &s.spec.experiments[&e.name];
        let ks = &spec.checkpoints;
        let _ = writeln!(md, "### `{}` ({} trials per planner)\n", e.name, e.trials);
        let (head, rule) =
            checkpoint_head(ks, 2, |k| format!(" {k} it.: ratio / J (N) | solved |"));
        let _ = writeln!(md, "{head} time per trial |\n{rule}---:|");
        for p in &e.planners {
            let mut line = checkpoint_row(p, ks, " - | - |", |c| {
                format!(
                    " {}{} / {} ({}) | {}/{} |",
                    opt(c.ratio, 3),
                    interval(c.ratio_ci95, 3),
                    opt(c.cost, 3),
                    opt(c.steps, 0),
                    c.solved,
                    c.trials
                )
            });
            // Last, ending in " s |" as every timing of the report.
            let ran = p.summary.success.trials + p.summary.unfinished;
            match (ran > 0).then(|| p.summary.plan_seconds / ran as f64) {
                Some(s) => {
                    let _ = write!(line, " {s:.3} s |");
                }
                None => line.push_str(" - |"),
            }
            let _ = writeln!(md, "{line}");
        }
        let mut peer_names: Vec<&str> = Vec::new();
        for peer in &spec.peers {
            if !peer_names.contains(&peer.planner.as_str()) {
                peer_names.push(&peer.planner);
            }
        }
        for name in peer_names {
            let mut line = format!("| *{name}* |");
            for k in ks {
                match spec
                    .peers
                    .iter()
                    .find(|p| p.planner == name && p.at_iteration == *k)
                {
                    Some(peer) => {
                        let _ = write!(
                            line,
                            " {} / {} ({}) | |",
                            opt(peer.ratio, 2),
                            opt(peer.cost, 3),
                            opt(peer.steps, 0)
                        );
                    }
                    None => line.push_str(" | |"),
                }
            }
            line.push_str(" |");
            let _ = writeln!(md, "{line}");
        }
        let sources: Vec<&str> = spec
            .peers
            .iter()
            .filter_map(|p| p.source.as_deref())
            .collect();
        if !sources.is_empty() {
            let mut uniq = sources.clone();
            uniq.dedup();
            let _ = writeln!(
                md,
                "\nRows in italics are other tools' figures: {}.",
                uniq.join("; ")
            );
        }
        against_best_horizon(md, e, ks);
        goal_connections(md, s, e, ks);
        if !e.fixed_horizon_references.is_empty() {
            let _ = writeln!(
                md,
                "\nThe references at the fixed horizon, from x0 with the goal ball:\n"
            );
            let _ = writeln!(md, "| reference | N | T [s] | status | J* |");
            let _ = writeln!(md, "|---|---:|---:|---|---:|");
            for r in &e.fixed_horizon_references {
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.2} | {} | {} |",
                    r.solver,
                    r.steps,
                    r.horizon,
                    r.status,
                    opt(r.cost, 6)
                );
            }
        }
        let _ = writeln!(
            md,
            "\nCurves: `anytime_{0}.svg` (cost), `anytime_ratio_{0}.svg` (ratio), \
             `anytime_time_{0}.svg` (cost against wall time): the median over the trials, \
             shaded with its 95% bootstrap confidence interval ({1} resamples, fixed seed; \
             open to the top where more than a few resamples have no solution yet), the \
             optimum as a dashed line where there is one, and the peers' published points as \
             hollow markers. A planner that stops at its first solution runs flat to the end.\n",
            e.name,
            crate::stats::BOOTSTRAP_RESAMPLES
        );
    }
}

/// `## Polishing` — raw against polished cost per polished planner.
pub fn polish(md: &mut String, s: &CompareSummary) {
    let rows: Vec<_> = s
        .experiments
        .iter()
        .flat_map(|e| e.planners.iter().map(move |p| (e, p)))
        .filter_map(|(e, p)| p.polish.as_ref().map(|x| (e, p, x)))
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(md, "\n## Polishing: raw against polished cost\n");
    let _ = writeln!(
        md,
        "A polished planner keeps its best path's horizon N and solves the local optimal-control \
         problem from it (the QP for a linear system, SCP otherwise). The polished controls are \
         re-simulated with the problem's propagator and replace the path only if that path is \
         feasible and cheaper, so polished <= raw. gap = |J_polished - J*_QP(N)| / J*_QP(N).\n"
    );
    let _ = writeln!(
        md,
        "| experiment | planner | solver | polished / accepted | raw J (median) | polished J (median) | gap median | gap max |"
    );
    let _ = writeln!(md, "|---|---|---|---:|---:|---:|---:|---:|");
    for (e, p, x) in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} / {} | {} | {} | {} | {} |",
            e.name,
            p.summary.planner,
            x.solver.as_deref().unwrap_or("-"),
            x.polished,
            x.accepted,
            opt(x.raw_cost.map(|v| v.median), 4),
            opt(x.polished_cost.map(|v| v.median), 6),
            x.gap.map_or("-".into(), |g| format!("{:.1e}", g.median)),
            x.gap.map_or("-".into(), |g| format!("{:.1e}", g.max)),
        );
    }
    for (e, p, x) in &rows {
        for (why, n) in &x.rejections {
            let _ = writeln!(
                md,
                "\n{} / {}: {n} polished path(s) not accepted: {why}.",
                e.name, p.summary.planner
            );
        }
    }
}

/// `## Coarse-to-fine against constant p` — the experiment the paper proposes: every pair of
/// `paper` planners in one experiment of which one has a schedule and the other does not.
pub fn coarse_to_fine(md: &mut String, s: &CompareSummary) {
    use planners::PlannerAlgorithm;
    let is_paper = |name: &str| {
        s.spec
            .planners
            .get(name)
            .and_then(crate::roster::shipped_settings)
            .filter(|(a, e, p)| {
                *a == PlannerAlgorithm::Paper && p.fixed_horizon.is_none() && !e.polish
            })
            .map(|(_, _, p)| p)
    };
    let mut lines = Vec::new();
    for e in &s.experiments {
        let constant: Vec<_> = e
            .planners
            .iter()
            .filter(|p| is_paper(&p.summary.planner).is_some_and(|q| q.schedule.is_none()))
            .collect();
        let scheduled: Vec<_> = e
            .planners
            .iter()
            .filter(|p| is_paper(&p.summary.planner).is_some_and(|q| q.schedule.is_some()))
            .collect();
        if constant.is_empty() || scheduled.is_empty() {
            continue;
        }
        for p in constant.iter().chain(&scheduled) {
            let m = &p.summary;
            let Some(spec) = is_paper(&m.planner) else {
                continue;
            };
            let p_desc = match &spec.schedule {
                Some(sc) => format!(
                    "{} → {} over {} nodes",
                    sc.p_start,
                    sc.p_end,
                    sc.ramp_nodes.map_or("max_iter".into(), |r| r.to_string())
                ),
                None => format!("{} (constant)", spec.prob_contr),
            };
            lines.push(format!(
                "| {} | {} | {} | {:.1}% ({:.1}–{:.1}) | {} | {} | {} | {} |",
                e.name,
                m.planner,
                p_desc,
                100.0 * m.success.rate,
                100.0 * m.success.lower,
                100.0 * m.success.upper,
                opt(m.first_iteration.map(|v| v.mean), 1),
                opt(m.first_iteration.map(|v| v.median), 0),
                opt(m.first_cost.map(|v| v.median), 3),
                opt(p.gaps.ratio_own.map(|v| v.median), 3),
            ));
        }
    }
    if lines.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n## Coarse-to-fine schedule against the paper's constant p\n"
    );
    let _ = writeln!(
        md,
        "The paper proposes growing p (the probability of a continuous control) with the tree \
         and never runs it. Same starts and seeds for both planners; success with its 95% \
         Wilson interval (intervals that overlap do not show a difference); iterations and \
         cost of the first solution over successful trials.\n"
    );
    let _ = writeln!(
        md,
        "| experiment | planner | p | success (95% CI) | iterations mean | median | J median | ratio own median |"
    );
    let _ = writeln!(md, "|---|---|---|---:|---:|---:|---:|---:|");
    for l in lines {
        let _ = writeln!(md, "{l}");
    }
}

/// `## Per planner: time, iterations, cost and success` — the Planner-Arena-style figures of
/// every experiment that has them.
pub fn arena(md: &mut String, s: &CompareSummary) {
    let has = |f: &str| s.files.iter().any(|x| x == f);
    let with: Vec<&str> = s
        .experiments
        .iter()
        .map(|e| e.name.as_str())
        .filter(|e| has(&format!("success_{e}.svg")))
        .collect();
    if with.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n## Per planner: iterations, time and cost, and success over iterations\n"
    );
    let _ = writeln!(
        md,
        "In the style of Planner Arena: per experiment, box plots over the trials (every trial \
         a dot, the quartile box, min–max whiskers, the median marked) of the iterations and \
         the wall time to the first solution and of the final cost (a polished planner with a \
         second row for its polished cost), and the fraction of trials solved by each \
         iteration count with its 95% Wilson interval. Trials without a solution are counted \
         in the row labels as unsolved.\n"
    );
    for e in with {
        let figs: Vec<String> = [
            "first_solution_iterations",
            "first_solution_time",
            "final_cost",
            "success",
        ]
        .iter()
        .map(|f| format!("{f}_{e}.svg"))
        .filter(|f| has(f))
        .map(|f| format!("`{f}`"))
        .collect();
        let _ = writeln!(md, "- `{e}`: {}", figs.join(", "));
    }
}

/// Among obstacles: what the gaps are measured against, the brackets, the classes, the local
/// trap and the dense re-check.
pub fn obstacles(md: &mut String, s: &CompareSummary) {
    if s.spec.obstacles.is_empty() {
        return;
    }
    let m = s
        .spec
        .collision
        .as_ref()
        .and_then(|c| c.checks_per_step)
        .unwrap_or(ocp::obstacles::DEFAULT_CHECKS_PER_STEP);
    let _ = writeln!(md, "\n## Among the obstacles\n");
    let names: Vec<String> = s
        .spec
        .obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| o.name.clone().unwrap_or_else(|| format!("obstacle{k}")))
        .collect();
    let nonlinear = s
        .experiments
        .iter()
        .flat_map(|e| &e.planners)
        .any(|p| p.gaps.reference == super::ReferenceKind::Scp);
    if nonlinear {
        let _ = writeln!(
            md,
            "{} obstacle(s) ({}), each step checked at {m} instants (t_k + j dt/{m}, j = 1..{m}). \
             The system is nonlinear: there is **no certified optimum**, only a **best known** \
             cost. SCP among the obstacles (Clarabel, trust region) is warm-started from every \
             trial's best path at its own N and holds that path's class: at every checked \
             instant the face of each obstacle the path is most outside of, as a soft row at \
             exactly the planners' instants (the states between knots are the collision \
             checker's own sub-steps of the file's integrator, linearised through that chain). \
             A result counts only when it re-simulates with the file's integrator, reaches the \
             goal ball and is collision-free at every checked instant. The own-N reference above \
             is the least such cost at the trial's (start, N); the best-horizon one the least \
             over every N of the experiment's trials from that start. A trial's *class* is \
             against that best-known path's (`same`: its class). `best known / not found` counts \
             the trials whose SCP run gave a usable path. Every path is re-checked at {} times \
             its checked instants; the deepest penetration found is shown, not hidden.\n",
            names.len(),
            names.join(", "),
            ocp::obstacles::DENSE_RECHECK_FACTOR,
        );
        let _ = writeln!(
            md,
            "| experiment | planner | best known / not found | J / best known (own N) median | J / best known (any N) median | best-known class | classes | deepest penetration: paths / best known |"
        );
        let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---|---:|");
        for e in &s.experiments {
            for p in &e.planners {
                let Some(o) = &p.obstacles else { continue };
                let _ = writeln!(
                    md,
                    "| {} | {} | {} / {} | {} | {} | {} | {} | {} / {} |",
                    e.name,
                    p.summary.planner,
                    o.best_known,
                    o.not_found,
                    opt(p.gaps.ratio_own.map(|v| v.median), 4),
                    opt(p.gaps.ratio_best.map(|v| v.median), 4),
                    class_share_cell(o),
                    classes_cell(&o.classes, 0),
                    depth_cell(o.max_penetration),
                    depth_cell(o.max_reference_penetration),
                );
            }
        }
        let _ = writeln!(md);
        return;
    }
    let _ = writeln!(
        md,
        "{} obstacle(s) ({}), each step checked at {m} instants (t_k + j dt/{m}, j = 1..{m}). \
         For this linear system the own-horizon reference above is the **global optimum of \
         the discretised problem among the obstacles**, found by branch and bound over the \
         faces at every checked instant (Clarabel; each node's bound is its dual objective, \
         so the lower bound is certified). A trial's reference is `optimal` when the bracket \
         [lower bound, cost] has closed to 1e-6, `gap_open` when the node or time limit \
         stopped it (the ratio is then to the best known cost, and `ratio_lower` to the lower \
         bound). The plain QP and Pontryagin ignore the obstacles: they are relaxations — \
         lower bounds — and appear here only as such (`relaxation_cost` in trials.csv). The \
         *local trap* is what a local method started from the obstacle-free optimum (the \
         naive start) reaches: each round pushes every run of checked states inside an \
         obstacle out through the face nearest to the run and holds it, one convex solve per \
         round, until the path is collision-free (then polished in its class) or the held \
         faces admit no path (`stuck`); its classes are against the optimum's. A path's \
         *class* is how many whole turns its winding angle about each obstacle differs from \
         the optimum's (`same`: the optimum's class). Every path is re-checked at {} times \
         its checked instants; the deepest penetration found is shown, not hidden.\n",
        names.len(),
        names.join(", "),
        ocp::obstacles::DENSE_RECHECK_FACTOR,
    );
    let _ = writeln!(
        md,
        "| experiment | planner | certified / open | J/LB median | widest bracket | J*/relaxation median | local trap / J* median | local trap: classes, stuck | optimal class | classes | deepest penetration: paths / references |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|---|---:|---|---:|");
    for e in &s.experiments {
        for p in &e.planners {
            let Some(o) = &p.obstacles else { continue };
            let _ = writeln!(
                md,
                "| {} | {} | {} / {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |",
                e.name,
                p.summary.planner,
                o.certified,
                o.gap_open,
                opt(o.ratio_lower.map(|v| v.median), 4),
                o.max_bracket.map_or("-".into(), |b| format!("{b:.1e}")),
                opt(o.obstacle_cost.map(|v| v.median), 4),
                opt(o.local_trap.map(|v| v.median), 4),
                classes_cell(&o.local_trap_classes, o.local_trap_stuck),
                class_share_cell(o),
                classes_cell(&o.classes, 0),
                depth_cell(o.max_penetration),
                depth_cell(o.max_reference_penetration),
            );
        }
    }
    let _ = writeln!(md);
}

/// A penetration depth, `-` when none was measured.
fn depth_cell(d: Option<f64>) -> String {
    d.map_or("-".to_string(), |d| format!("{d:.2e}"))
}

/// The share of paths in the reference's class, with its counts.
fn class_share_cell(o: &super::results::ObstacleSummary) -> String {
    match o.optimal_class_share {
        Some(f) => format!("{:.0}% ({}/{})", 100.0 * f, o.optimal_class, o.classified),
        None => "-".into(),
    }
}

/// `class: count` pairs, then `stuck: n` when n > 0; `-` when there is nothing.
fn classes_cell(classes: &[(String, usize)], stuck: usize) -> String {
    let mut c: Vec<String> = classes.iter().map(|(c, n)| format!("{c}: {n}")).collect();
    if stuck > 0 {
        c.push(format!("stuck: {stuck}"));
    }
    if c.is_empty() {
        "-".into()
    } else {
        c.join(", ")
    }
}
