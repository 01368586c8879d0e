//! `rrt-control compare`: every experiment of a problem file for every planner it lists, the
//! references at each successful trial's own horizon and at the best horizon, the gaps, the
//! gap checks, and the report files and Rerun recording under `reports/<problem>/`.

mod anytime;
mod checks;
mod figures;
mod gaps;
mod local_ref;
mod pmp;
mod recording;
mod report;
mod report_sections;
mod results;
mod showcase;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use ocp::spec::StartsSpec;
use ocp::{Problem, ProblemDefinition, with_problem};

pub use self::pmp::PontryaginReference;
use self::report::{CompareSummary, Versions};
use self::results::{ExperimentResult, GapSummary, PlannerResult, StageTime, TrialRow};
use crate::experiment::{
    PlannerSummary, experiment_planners, planner_config, planner_polishes, record_polished,
    run_planner_trials, trial_setups,
};
use crate::output::{report_file, write_atomic};
use crate::progress::Progress;
use crate::stats::Summary;

/// Arguments of `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Problem file, or a name in problems/ (e.g. `oscillator`).
    pub problem: String,
    /// Output directory (default: reports/<problem>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Trials per planner in every experiment (default: each experiment's `trials`).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Exit non-zero, naming each failure, when a gap check of the problem file fails.
    #[arg(long)]
    pub check: bool,
    /// Do not write the Rerun recording.
    #[arg(long)]
    pub no_rrd: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run `compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode> {
    let def = crate::cmd::load(&args.problem)?;
    with_problem!(&def.problem, p => compare(&def, p, args))
}

struct Stages(Vec<StageTime>, Instant);

impl Stages {
    fn lap(&mut self, stage: &str) {
        let now = Instant::now();
        self.0.push(StageTime {
            stage: stage.into(),
            seconds: (now - self.1).as_secs_f64(),
        });
        self.1 = now;
    }
}

fn compare<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    args: &CompareArgs,
) -> Result<ExitCode> {
    let started = Instant::now();
    let mut stages = Stages(Vec::new(), started);
    let angles = problem.system.angle_coordinates();
    let axes = viz::Axes::new(def.plane[0], def.plane[1])
        .with_wrap([angles[def.plane[0]], angles[def.plane[1]]]);
    crate::guard::check_trials(args.trials)?;
    crate::guard::check_comparable(def)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(&def.name));
    let staging = crate::output::ReportDir::prepare(&out_dir)?;

    // 1. Trials of every planner in every experiment.
    let mut rows_by_exp = Vec::new();
    for (exp_name, exp) in &def.spec.experiments {
        let trials = args.trials.unwrap_or(exp.trials);
        let setups = trial_setups(problem, exp, u64::from(trials))
            .with_context(|| format!("{}: experiment `{exp_name}`", def.file.display()))?;
        let mut records = Vec::new();
        for name in experiment_planners(def, exp) {
            let config = planner_config(def, problem, &name)?;
            let polish = planner_polishes(def, &name);
            let progress = Progress::new(
                &format!("{exp_name}/{name}"),
                setups.len() as u64,
                args.quiet,
            );
            records.extend(run_planner_trials(
                problem,
                &config,
                &setups,
                &progress,
                |s, r, t| record_polished(problem, exp_name, &name, polish, s, r, t),
            )?);
            progress.finish();
        }
        rows_by_exp.push((exp_name.clone(), exp, trials, setups, records));
    }
    stages.lap("planner trials");

    // 2. Gaps to the QP at each trial's own horizon and at the best horizon.
    let mut rows: Vec<TrialRow> = Vec::new();
    let mut experiments = Vec::new();
    for (exp_name, exp, trials, _, records) in &rows_by_exp {
        let exp_rows = gaps::with_gaps(problem, records.clone())
            .with_context(|| format!("references for experiment `{exp_name}`"))?;
        let mut iterations: Vec<u64> = exp.checkpoints.clone();
        iterations.extend(
            def.spec
                .checks
                .iter()
                .filter(|c| &c.experiment == exp_name)
                .filter_map(|c| c.at_iteration),
        );
        iterations.sort_unstable();
        iterations.dedup();
        let planners = experiment_planners(def, exp)
            .iter()
            .map(|name| {
                planner_result(
                    exp_name,
                    name,
                    &exp_rows,
                    &iterations,
                    local_ref::ReferenceKind::of(problem).name(),
                )
            })
            .collect();
        // The fixed horizons of its planners, compared with the references at that T.
        let mut horizons: Vec<usize> = experiment_planners(def, exp)
            .iter()
            .filter_map(|n| planner_config(def, problem, n).ok())
            .filter_map(|c| c.horizon_steps(problem.dt).ok().flatten())
            .map(|n| n as usize)
            .collect();
        horizons.sort_unstable();
        horizons.dedup();
        let mut fixed_horizon_references = Vec::new();
        if exp.starts == StartsSpec::X0 {
            for n in horizons {
                fixed_horizon_references.extend(
                    showcase::fixed_horizon_references(problem, n).with_context(|| {
                        format!(
                            "{}: references at a fixed_horizon of {n} steps",
                            def.file.display()
                        )
                    })?,
                );
            }
        }
        experiments.push(ExperimentResult {
            fixed_horizon_references,
            name: exp_name.clone(),
            description: exp.description.clone(),
            starts: match exp.starts {
                StartsSpec::X0 => "x0".into(),
                StartsSpec::Uniform => "uniform".into(),
            },
            trials: *trials,
            seed: exp.seed,
            paper: exp.paper.clone(),
            planners,
        });
        rows.extend(exp_rows);
    }
    stages.lap("references and gaps");

    // 2b. Anytime curves of the experiments that have checkpoints.
    let anytime_figures: Vec<AnytimeFigures> = experiments
        .iter()
        .filter(|e| !def.spec.experiments[&e.name].checkpoints.is_empty())
        .map(|e| {
            let planners: Vec<(String, Vec<&TrialRow>)> = e
                .planners
                .iter()
                .map(|p| {
                    let name = p.summary.planner.clone();
                    let mine = rows
                        .iter()
                        .filter(|r| r.record.experiment == e.name && r.record.planner == name)
                        .collect();
                    (name, mine)
                })
                .collect();
            AnytimeFigures {
                experiment: e.name.clone(),
                cost: anytime::iteration_curves(&planners, false),
                ratio: anytime::iteration_curves(&planners, true),
                cost_time: anytime::time_curves(&planners),
            }
        })
        .collect();

    // 3. Checks.
    let checks = checks::evaluate(&def.spec.checks, |e, p| {
        experiments
            .iter()
            .find(|x| x.name == e)
            .and_then(|x| x.planners.iter().find(|r| r.summary.planner == p))
    });

    // 4. The showcase run: figures and the recording.
    let mut files = vec![
        "report.md".to_string(),
        "trials.csv".into(),
        "anytime.csv".into(),
        "summary.json".into(),
    ];
    let showcase_pick = rows_by_exp
        .iter()
        .find(|(_, e, ..)| e.showcase)
        .or_else(|| {
            rows_by_exp
                .iter()
                .find(|(_, e, ..)| e.starts == StartsSpec::X0)
        })
        .or(rows_by_exp.first())
        .and_then(|(name, exp, _, setups, records)| {
            let planners = experiment_planners(def, exp);
            let first = planners.first()?;
            let k = records
                .iter()
                .find(|r| &r.planner == first && r.success)
                .map(|r| r.trial)?;
            Some((name.clone(), planners, setups[k as usize]))
        });
    let mut svgs: Vec<(String, String)> = Vec::new();
    let mut showcase_desc = None;
    let rrd_name = format!("{}.rrd", def.name);
    let mut rrd_recording = None;
    if let Some((exp_name, planner_names, setup)) = &showcase_pick {
        let configs = planner_names
            .iter()
            .map(|n| Ok((n.clone(), planner_config(def, problem, n)?)))
            .collect::<Result<Vec<_>>>()?;
        let p = problem.with_start(setup.start);
        let rec = if args.no_rrd {
            None
        } else {
            Some(viz::ComparisonRecording::create(
                &format!("rrt-control/{}", def.name),
                report_file(staging.path(), &rrd_name)?,
            )?)
        };
        let runs = showcase::run_planners(
            problem,
            &configs,
            setup,
            |name| {
                let max_iter = configs
                    .iter()
                    .find(|(n, _)| n == name)
                    .map_or(problem.max_iter(), |(_, c)| c.max_iter);
                recording::MaybeRecorder(
                    rec.as_ref()
                        .map(|r| recording::recorder(r.stream(), &p, name, max_iter, axes)),
                )
            },
            |observer| {
                if let Some(r) = observer.0 {
                    r.finish()?;
                }
                Ok(())
            },
        )?;
        let n = runs
            .first()
            .and_then(|r| r.result.best.as_ref())
            .map(|b| b.steps)
            .context("the showcase trial has no path")?;
        let path = runs[0]
            .result
            .best
            .as_ref()
            .map(|b| b.controls.clone())
            .unwrap_or_default();
        let refs = showcase::references(problem, setup.start, n, &path)?;
        let desc = showcase::describe(exp_name, setup, &runs, &refs);
        if let Some(rec) = &rec {
            recording::log_static(
                rec.stream(),
                &p,
                &refs,
                &showcase_markdown(def, &desc),
                axes,
            )?;
        }
        svgs.push((
            "phase.svg".into(),
            figures::phase_svg(&p, axes, &runs[0], &refs)?,
        ));
        svgs.push((
            "controls.svg".into(),
            figures::controls_svg(&p, &runs, &refs)?,
        ));
        showcase_desc = Some(desc);
        rrd_recording = rec;
    }
    let planner_names: Vec<&str> = def.spec.planners.keys().map(String::as_str).collect();
    let groups: Vec<(String, String)> = experiments
        .iter()
        .flat_map(|e| {
            e.planners
                .iter()
                .map(|p| (e.name.clone(), p.summary.planner.clone()))
        })
        .collect();
    figures::push_drawn(
        &mut svgs,
        "ratios_own.svg".into(),
        figures::ratios_svg(&rows, &groups, &planner_names, false),
    )?;
    // A best horizon exists only for linear systems (closed form of J*(N)).
    if local_ref::ReferenceKind::of(problem).is_lower_bound() {
        figures::push_drawn(
            &mut svgs,
            "ratios_best.svg".into(),
            figures::ratios_svg(&rows, &groups, &planner_names, true),
        )?;
    }
    for f in &anytime_figures {
        let e = &f.experiment;
        figures::push_drawn(
            &mut svgs,
            format!("anytime_{e}.svg"),
            figures::anytime_svg(
                &planner_names,
                &format!("{e}: best cost against iterations (median, 95% band over trials)"),
                "iterations",
                "best cost J",
                &f.cost,
                None,
                true,
            ),
        )?;
        figures::push_drawn(
            &mut svgs,
            format!("anytime_ratio_{e}.svg"),
            figures::anytime_svg(
                &planner_names,
                &format!("{e}: J / J*_QP(N) at the path's own N (median, 95% band)"),
                "iterations",
                "ratio to the optimum at the path's N",
                &f.ratio,
                Some(("optimum (ratio 1)".into(), 1.0)),
                true,
            ),
        )?;
        figures::push_drawn(
            &mut svgs,
            format!("anytime_time_{e}.svg"),
            figures::anytime_svg(
                &planner_names,
                &format!("{e}: best cost against wall time (median, 95% band)"),
                "wall time (s)",
                "best cost J",
                &f.cost_time,
                None,
                true,
            ),
        )?;
        if let Some(rec) = &rrd_recording {
            recording::log_anytime(rec.stream(), f)?;
        }
    }
    files.extend(svgs.iter().map(|(n, _)| n.clone()));
    if rrd_recording.is_some() {
        files.push(rrd_name.clone());
    }
    stages.lap("showcase, figures and recording");

    // 5. Files, each whole.
    let dir = staging.path();
    for (name, svg) in &svgs {
        write_atomic(&report_file(dir, name)?, svg.as_bytes())?;
    }
    if let Some(rec) = rrd_recording {
        rec.finish()?;
    }
    write_atomic(&dir.join("trials.csv"), &report::trials_csv(&rows)?)?;
    write_atomic(&dir.join("anytime.csv"), &report::anytime_csv(&rows)?)?;
    stages.lap("writing files");
    stages.0.push(StageTime {
        stage: "total".into(),
        seconds: started.elapsed().as_secs_f64(),
    });
    let summary = CompareSummary {
        problem: def.name.clone(),
        file: def.file.display().to_string(),
        spec: def.spec.clone(),
        versions: Versions::current(),
        experiments,
        showcase: showcase_desc,
        checks,
        timings: stages.0,
        files,
    };
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let command = format!("rrt-control compare {}", args.problem);
    write_atomic(
        &dir.join("report.md"),
        report::report_markdown(&summary, &command).as_bytes(),
    )?;
    staging.commit()?;

    print!("{}", terminal_table(&summary));
    println!(
        "wrote {}/ ({})",
        out_dir.display(),
        summary.files.join(", ")
    );
    let failed: Vec<_> = summary.checks.iter().filter(|c| !c.passed).collect();
    if args.check && !failed.is_empty() {
        for c in &failed {
            eprintln!("check failed: {}", c.describe());
        }
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

fn planner_result(
    exp: &str,
    planner: &str,
    rows: &[TrialRow],
    checkpoints: &[u64],
    reference_name: &str,
) -> PlannerResult {
    let mine: Vec<&TrialRow> = rows
        .iter()
        .filter(|r| r.record.planner == planner)
        .collect();
    let records: Vec<_> = mine.iter().map(|r| r.record.clone()).collect();
    let col = |f: fn(&TrialRow) -> Option<f64>| {
        Summary::of(&mine.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
    };
    let polish = polish_summary(&mine);
    let scp_cmp = |f: fn(f64, f64) -> bool| {
        mine.iter()
            .filter(
                |r| matches!((r.ref_naive, r.record.scp_from_path), (Some(a), Some(b)) if f(a, b)),
            )
            .count()
    };
    PlannerResult {
        checkpoints: checkpoints
            .iter()
            .map(|&k| anytime::checkpoint(&mine, k))
            .collect(),
        polish,
        summary: PlannerSummary::of(exp, planner, &records),
        gaps: GapSummary {
            ratio_own: col(|r| r.ratio_own),
            ratio_best: col(|r| r.ratio_best),
            qp_own_unsolved: mine
                .iter()
                .filter(|r| r.record.success && r.qp_own.is_none())
                .count(),
            best_unresolved: if reference_name == "qp" {
                mine.iter()
                    .filter(|r| r.record.success && r.qp_best.is_none())
                    .count()
            } else {
                0
            },
            zero_optimum: mine
                .iter()
                .filter(|r| r.qp_own.is_some_and(|j| j <= gaps::ZERO_OPTIMUM))
                .count(),
            reference: reference_name.to_string(),
            scp_same_optimum: scp_cmp(|a, b| (a - b).abs() <= 1e-6 * a.abs().max(b.abs())),
            scp_path_lower: scp_cmp(|naive, path| path < naive * (1.0 - 1e-6)),
            scp_naive_lower: scp_cmp(|naive, path| naive < path * (1.0 - 1e-6)),
            best_zero_optimum: mine
                .iter()
                .filter(|r| r.record.success && r.qp_best.is_some_and(|j| j <= gaps::ZERO_OPTIMUM))
                .count(),
        },
    }
}

/// The anytime curves of one experiment.
pub struct AnytimeFigures {
    /// Experiment name.
    pub experiment: String,
    /// Best cost against iterations, per planner.
    pub cost: Vec<anytime::Curve>,
    /// Ratio J / J*_QP(N) against iterations, per planner.
    pub ratio: Vec<anytime::Curve>,
    /// Best cost against wall time, per planner.
    pub cost_time: Vec<anytime::Curve>,
}

fn polish_summary(rows: &[&TrialRow]) -> Option<results::PolishSummary> {
    let polished: Vec<(&TrialRow, &crate::polish::Polished)> = rows
        .iter()
        .filter_map(|r| r.record.polished.as_ref().map(|p| (*r, p)))
        .collect();
    if polished.is_empty() {
        return None;
    }
    let mut rejections: Vec<(String, usize)> = Vec::new();
    for (_, p) in &polished {
        if let Some(why) = &p.rejected_because {
            // Group by the reason's first words, not its numbers.
            let key: String = why
                .split(|c: char| c.is_ascii_digit())
                .next()
                .unwrap_or(why)
                .trim()
                .to_string();
            match rejections.iter_mut().find(|(k, _)| *k == key) {
                Some((_, n)) => *n += 1,
                None => rejections.push((key, 1)),
            }
        }
    }
    Some(results::PolishSummary {
        polished: polished.len(),
        accepted: polished.iter().filter(|(_, p)| p.accepted).count(),
        raw_cost: Summary::of(&polished.iter().map(|(_, p)| p.raw_cost).collect::<Vec<_>>()),
        polished_cost: Summary::of(&polished.iter().map(|(_, p)| p.cost).collect::<Vec<_>>()),
        gap: Summary::of(
            &polished
                .iter()
                .filter_map(|(r, _)| r.polish_gap)
                .collect::<Vec<_>>(),
        ),
        solver: polished.first().map(|(_, p)| p.solver.to_string()),
        rejections,
    })
}

fn showcase_markdown(def: &ProblemDefinition, s: &results::ShowcaseRun) -> String {
    let mut md = format!(
        "# {}\n\nShowcase: experiment `{}`, trial {}, seed {}.\n\n| planner | steps | J |\n|---|---:|---:|\n",
        def.name, s.experiment, s.trial, s.seed
    );
    for p in &s.paths {
        md.push_str(&format!(
            "| {} | {} | {} |\n",
            p.planner,
            p.steps.map_or("-".into(), |v| v.to_string()),
            crate::cmd::opt(p.cost, 4)
        ));
    }
    md.push_str("\n| reference | terminal | N | J* |\n|---|---|---:|---:|\n");
    for r in &s.references {
        md.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.solver,
            r.terminal,
            r.steps,
            crate::cmd::opt(r.cost, 6)
        ));
    }
    md
}

/// The terminal summary: per experiment and planner, success, cost and gaps; then checks.
fn terminal_table(s: &CompareSummary) -> String {
    use crate::cmd::opt;
    let mut out = String::new();
    for e in &s.experiments {
        out.push_str(&format!(
            "experiment `{}` ({} trials per planner, seed {})\n",
            e.name, e.trials, e.seed
        ));
        out.push_str(&format!(
            "  {:<16} {:>17} {:>9} {:>7} {:>8} {:>13} {:>13}\n",
            "planner",
            "success (95% CI)",
            "it. mean",
            "steps",
            "J med",
            "ratio own med",
            "ratio best med"
        ));
        for p in &e.planners {
            let m = &p.summary;
            out.push_str(&format!(
                "  {:<16} {:>17} {:>9} {:>7} {:>8} {:>13} {:>13}\n",
                m.planner,
                format!(
                    "{:.1}% ({:.0}-{:.0})",
                    100.0 * m.success.rate,
                    100.0 * m.success.lower,
                    100.0 * m.success.upper
                ),
                opt(m.first_iteration.map(|v| v.mean), 1),
                opt(m.first_steps.map(|v| v.mean), 1),
                opt(m.best_cost.map(|v| v.median), 3),
                opt(p.gaps.ratio_own.map(|v| v.median), 3),
                opt(p.gaps.ratio_best.map(|v| v.median), 1),
            ));
        }
        for p in &e.planners {
            if let Some(x) = &p.polish {
                out.push_str(&format!(
                    "  {:<16} polished ({}): J med {} (raw {}), {}/{} accepted, max gap to the own-N reference {}\n",
                    p.summary.planner,
                    x.solver.as_deref().unwrap_or("-"),
                    opt(x.polished_cost.map(|v| v.median), 4),
                    opt(x.raw_cost.map(|v| v.median), 4),
                    x.accepted,
                    x.polished,
                    x.gap.map_or("-".into(), |g| format!("{:.1e}", g.max)),
                ));
            }
        }
        if let Some(p) = &e.paper {
            out.push_str(&format!(
                "  {:<16} {:>17} {:>9} {:>7} {:>8}\n",
                "(the paper)",
                p.success_rate
                    .map_or("-".into(), |r| format!("{:.0}%", 100.0 * r)),
                opt(p.iterations, 0),
                opt(p.steps, 0),
                opt(p.cost, 3)
            ));
        }
    }
    for c in &s.checks {
        out.push_str(&format!("{}\n", c.describe()));
    }
    let total = s
        .timings
        .iter()
        .find(|t| t.stage == "total")
        .map_or(0.0, |t| t.seconds);
    out.push_str(&format!("total {total:.2} s\n"));
    out
}
