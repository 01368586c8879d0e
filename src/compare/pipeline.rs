//! The stages of one comparison, in order: trials, references and gaps, anytime curves,
//! checks, the showcase (figures and recording), the files.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use ocp::spec::{ExperimentSpec, StartsSpec};
use ocp::{Problem, ProblemDefinition, System};
use planners::Registry;

use super::report::{self, CompareSummary, Versions};
use super::results::{ExperimentResult, ShowcaseRun, StageTime, TrialRow};
use super::{AnytimeFigures, anytime, checks, figures, gaps, local_ref, planner_result};
use super::{CompareOptions, recording, showcase, showcase_markdown};
use crate::experiment::{
    TrialRecord, TrialSetup, experiment_planners, record_polished, run_planner_trials, trial_setups,
};
use crate::output::{report_file, write_atomic};
use crate::progress::Progress;
use crate::roster::Roster;
use reference::PontryaginReference;

/// Wall time per stage.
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

/// What every stage reads.
struct Ctx<'a, const NX: usize, const NU: usize, S: System<NX, NU>> {
    def: &'a ProblemDefinition,
    problem: &'a Problem<NX, NU, S>,
    roster: Roster<NX, NU>,
    options: &'a CompareOptions,
    axes: viz::Axes,
    /// Where the files go (the staging folder of the output folder).
    dir: &'a Path,
}

/// One experiment's trials.
struct ExperimentRun<'a, const NX: usize> {
    name: String,
    spec: &'a ExperimentSpec,
    trials: u32,
    setups: Vec<TrialSetup<NX>>,
    records: Vec<TrialRecord>,
}

/// The figures and recording of the showcase trial.
struct Showcase {
    svgs: Vec<(String, String)>,
    description: Option<ShowcaseRun>,
    recording: Option<viz::ComparisonRecording>,
}

/// Run the whole comparison on the typed problem.
pub(super) fn run<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    registry: &Registry,
    options: &CompareOptions,
    dir: &Path,
    hooks: &super::CompareHooks<'_>,
) -> Result<CompareSummary> {
    let started = Instant::now();
    let mut stages = Stages(Vec::new(), started);
    let angles = problem.system.angle_coordinates();
    let ctx = Ctx {
        def,
        problem,
        roster: Roster::build(def, problem, registry)?,
        options,
        axes: viz::Axes::new(def.plane[0], def.plane[1])
            .with_wrap([angles[def.plane[0]], angles[def.plane[1]]]),
        dir,
    };
    // A stop requested from outside (crate::cancel) ends the run between stages.
    let runs = run_trials(&ctx, hooks.records.as_deref())?;
    crate::cancel::check()?;
    stages.lap("planner trials");
    // The global references among obstacles, shared by the gaps and the showcase.
    let global_cache = super::obstacle_gaps::GlobalCache::default();
    let (experiments, rows) = evaluate(&ctx, &runs, &global_cache)?;
    crate::cancel::check()?;
    stages.lap("references and gaps");
    let anytime_figures = anytime_figures(def, &experiments, &rows);
    crate::cancel::check()?;
    let checks = checks::evaluate(&def.spec.checks, |e, p| {
        experiments
            .iter()
            .find(|x| x.name == e)
            .and_then(|x| x.planners.iter().find(|r| r.summary.planner == p))
    });
    let mut show = showcase(&ctx, &runs, &global_cache)?;
    show.svgs.extend(super::summary_figures::summary_figures(
        def,
        local_ref::ReferenceKind::of(problem),
        &experiments,
        &rows,
        &anytime_figures,
    )?);
    if let Some(rec) = &show.recording {
        for f in &anytime_figures {
            recording::log_anytime(rec.stream(), f)?;
        }
    }
    stages.lap("showcase, figures and recording");
    let mut files: Vec<String> = ["report.md", "trials.csv", "anytime.csv", "summary.json"]
        .map(String::from)
        .to_vec();
    files.extend(show.svgs.iter().map(|(n, _)| n.clone()));
    if show.recording.is_some() {
        files.push(rrd_name(def));
    }
    write_data_files(&ctx, show.svgs, show.recording, &rows)?;
    files.extend(super::ompl_export::write(
        dir,
        def,
        problem,
        &experiments,
        &rows,
    )?);
    if let Some(extra) = hooks.extra_files {
        files.extend(extra(dir, &experiments, &rows)?);
    }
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
        showcase: show.description,
        checks,
        timings: stages.0,
        files,
    };
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    write_atomic(
        &dir.join("report.md"),
        report::report_markdown(&summary, &options.command).as_bytes(),
    )?;
    Ok(summary)
}

fn rrd_name(def: &ProblemDefinition) -> String {
    format!("{}.rrd", def.name)
}

/// Stage 1: trials of every planner in every experiment.
fn run_trials<'a, const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    ctx: &Ctx<'a, NX, NU, S>,
    given: Option<&[Vec<TrialRecord>]>,
) -> Result<Vec<ExperimentRun<'a, NX>>> {
    for (exp_name, exp) in &ctx.def.spec.experiments {
        let trials = u64::from(ctx.options.trials.unwrap_or(exp.trials));
        ctx.roster
            .check_memory(
                &ctx.def.file,
                &experiment_planners(ctx.def, exp),
                trials,
                &ctx.options.budget,
            )
            .with_context(|| format!("experiment `{exp_name}`"))?;
    }
    let mut runs = Vec::new();
    for (i, (exp_name, exp)) in ctx.def.spec.experiments.iter().enumerate() {
        let trials = ctx.options.trials.unwrap_or(exp.trials);
        let setups = trial_setups(ctx.problem, exp, u64::from(trials))
            .with_context(|| format!("{}: experiment `{exp_name}`", ctx.def.file.display()))?;
        let mut records = Vec::new();
        if let Some(given) = given {
            let planners = experiment_planners(ctx.def, exp).len();
            let records = given.get(i).cloned().unwrap_or_default();
            anyhow::ensure!(
                records.len() == planners * setups.len(),
                "experiment `{exp_name}`: {} trial records given, {planners} planners x {} trials expected",
                records.len(),
                setups.len()
            );
            runs.push(ExperimentRun {
                name: exp_name.clone(),
                spec: exp,
                trials,
                setups,
                records,
            });
            continue;
        }
        for name in experiment_planners(ctx.def, exp) {
            crate::cancel::check()?;
            let planner = ctx.roster.get(&name)?;
            let progress = Progress::new(
                &format!("{exp_name}/{name}"),
                setups.len() as u64,
                !ctx.options.progress,
            );
            records.extend(run_planner_trials(
                planner,
                &setups,
                &ctx.options.budget,
                &progress,
                |s, r, t| {
                    record_polished(ctx.problem, exp_name, &name, planner.entry.polish, s, r, t)
                },
            ));
            progress.finish();
        }
        runs.push(ExperimentRun {
            name: exp_name.clone(),
            spec: exp,
            trials,
            setups,
            records,
        });
    }
    Ok(runs)
}

/// The iterations at which an experiment's anytime tables and checks read its trials: its
/// checkpoints and the checks' `at_iteration`, sorted, once each.
fn checkpoint_iterations<const NX: usize>(
    def: &ProblemDefinition,
    run: &ExperimentRun<'_, NX>,
) -> Vec<u64> {
    let mut iterations: Vec<u64> = run.spec.checkpoints.clone();
    iterations.extend(
        def.spec
            .checks
            .iter()
            .filter(|c| c.experiment == run.name)
            .filter_map(|c| c.at_iteration),
    );
    iterations.sort_unstable();
    iterations.dedup();
    iterations
}

/// The file's `[collision] best_horizon_max_steps`.
fn best_horizon_max_steps(def: &ProblemDefinition) -> Option<usize> {
    def.spec
        .collision
        .as_ref()
        .and_then(|c| c.best_horizon_max_steps)
        .map(|n| n as usize)
}

/// Stage 2: gaps to the reference at each trial's own horizon and at the best horizon, and
/// each experiment's result. The global references among obstacles of every experiment are
/// solved first, in one parallel batch into `global_cache` (see
/// `obstacle_gaps::prefetch`); each experiment's gaps then read them.
fn evaluate<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    ctx: &Ctx<'_, NX, NU, S>,
    runs: &[ExperimentRun<'_, NX>],
    global_cache: &super::obstacle_gaps::GlobalCache<NX, NU>,
) -> Result<(Vec<ExperimentResult>, Vec<TrialRow>)> {
    let (def, problem) = (ctx.def, ctx.problem);
    let mut rows: Vec<TrialRow> = Vec::new();
    let mut experiments = Vec::new();
    let checkpoints: Vec<Vec<u64>> = runs.iter().map(|r| checkpoint_iterations(def, r)).collect();
    let needs: Vec<(&[crate::experiment::TrialRecord], &[u64])> = runs
        .iter()
        .zip(&checkpoints)
        .map(|(r, c)| (r.records.as_slice(), c.as_slice()))
        .collect();
    super::obstacle_gaps::prefetch(problem, &needs, best_horizon_max_steps(def), global_cache)
        .context("global references among the obstacles")?;
    for (run, iterations) in runs.iter().zip(&checkpoints) {
        let exp = run.spec;
        let among_obstacles = gaps::ObstacleGapOptions {
            best_horizon_max_steps: best_horizon_max_steps(def),
            checkpoints: iterations,
            cache: Some(global_cache),
        };
        let exp_rows = gaps::with_gaps(problem, run.records.clone(), &among_obstacles)
            .with_context(|| format!("references for experiment `{}`", run.name))?;
        let names = experiment_planners(def, exp);
        let reference = local_ref::ReferenceKind::of(problem);
        let planners = names
            .iter()
            .map(|name| planner_result(&run.name, name, &exp_rows, iterations, reference))
            .collect();
        // The fixed horizons of its planners, compared with the references at that T.
        let mut horizons: Vec<usize> = names
            .iter()
            .filter_map(|n| ctx.roster.get(n).ok())
            .filter_map(|p| p.planner.horizon_steps())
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
            name: run.name.clone(),
            description: exp.description.clone(),
            starts: match exp.starts {
                StartsSpec::X0 => "x0".into(),
                StartsSpec::Uniform => "uniform".into(),
            },
            trials: run.trials,
            seed: exp.seed,
            paper: exp.paper.clone(),
            planners,
        });
        rows.extend(exp_rows);
    }
    Ok((experiments, rows))
}

/// Stage 2b: anytime curves of the experiments that have checkpoints.
fn anytime_figures(
    def: &ProblemDefinition,
    experiments: &[ExperimentResult],
    rows: &[TrialRow],
) -> Vec<AnytimeFigures> {
    experiments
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
        .collect()
}

/// The showcase trial: the experiment marked `showcase`, else the first from x0, else the
/// first; its first planner's first successful trial.
fn showcase_trial<'r, const NX: usize>(
    def: &ProblemDefinition,
    runs: &'r [ExperimentRun<'_, NX>],
) -> Option<(&'r str, Vec<String>, TrialSetup<NX>)> {
    let run = runs
        .iter()
        .find(|r| r.spec.showcase)
        .or_else(|| runs.iter().find(|r| r.spec.starts == StartsSpec::X0))
        .or(runs.first())?;
    let planners = experiment_planners(def, run.spec);
    let first = planners.first()?;
    let k = run
        .records
        .iter()
        .find(|r| &r.planner == first && r.success)
        .map(|r| r.trial)?;
    Some((&run.name, planners, run.setups[k as usize]))
}

/// Stage 4: the showcase run, every planner of its experiment re-run with the recorder
/// attached; the references at its horizon (those among obstacles from `global_cache` when the
/// gaps solved them); the phase and controls figures.
fn showcase<const NX: usize, const NU: usize, S: PontryaginReference<NX, NU>>(
    ctx: &Ctx<'_, NX, NU, S>,
    runs: &[ExperimentRun<'_, NX>],
    global_cache: &super::obstacle_gaps::GlobalCache<NX, NU>,
) -> Result<Showcase> {
    let mut show = Showcase {
        svgs: Vec::new(),
        description: None,
        recording: None,
    };
    let Some((exp_name, planner_names, setup)) = showcase_trial(ctx.def, runs) else {
        return Ok(show);
    };
    let (def, problem, axes) = (ctx.def, ctx.problem, ctx.axes);
    let planners = planner_names
        .iter()
        .map(|n| ctx.roster.get(n))
        .collect::<Result<Vec<_>>>()?;
    let p = problem.with_start(setup.start);
    let mut rec = if ctx.options.rrd {
        Some(viz::ComparisonRecording::create(
            &format!("rrt-control/{}", def.name),
            report_file(ctx.dir, &rrd_name(def))?,
        )?)
    } else {
        None
    };
    let mut recorders = Vec::new();
    let runs = showcase::run_planners(
        &planners,
        &setup,
        |planner| {
            recording::MaybeRecorder(rec.as_ref().map(|r| {
                let max_iter = planner.entry.termination.max_iter;
                recording::recorder(r.stream(), &p, &planner.name, max_iter, axes)
            }))
        },
        |observer| {
            recorders.extend(observer.0);
            Ok(())
        },
    )?;
    let span = recording::finish_recorders(recorders, &runs)?;
    if let (Some(r), Some(span)) = (&mut rec, span) {
        r.set_tree_span(span);
    }
    let best = runs
        .first()
        .and_then(|r| r.result.best.as_ref())
        .context("the showcase trial has no path")?;
    let refs = showcase::references(
        problem,
        setup.start,
        best.steps,
        &best.controls,
        best_horizon_max_steps(def),
        Some(global_cache),
    )?;
    let desc = showcase::describe(exp_name, &setup, &runs, &refs);
    if let Some(rec) = &rec {
        recording::log_static(
            rec.stream(),
            &p,
            &refs,
            &showcase_markdown(def, &desc),
            axes,
        )?;
    }
    let paths = figures::showcase_paths(&p, &planners, &runs, &refs)?;
    if let Some(rec) = &rec {
        recording::log_polished(rec.stream(), &paths, &runs, p.dt, axes)?;
    }
    show.svgs.push((
        "phase.svg".into(),
        figures::phase_svg(def, &p, axes, &runs[0], &paths, &refs)?,
    ));
    show.svgs.push((
        "controls.svg".into(),
        figures::controls_svg(def, &p, &paths, &refs)?,
    ));
    show.description = Some(desc);
    show.recording = rec;
    Ok(show)
}

/// Stage 5: the figures, the recording and the CSVs, each file whole.
fn write_data_files<const NX: usize, const NU: usize, S: System<NX, NU>>(
    ctx: &Ctx<'_, NX, NU, S>,
    svgs: Vec<(String, String)>,
    recording: Option<viz::ComparisonRecording>,
    rows: &[TrialRow],
) -> Result<()> {
    let dir = ctx.dir;
    for (name, svg) in &svgs {
        write_atomic(&report_file(dir, name)?, svg.as_bytes())?;
    }
    if let Some(rec) = recording {
        rec.finish()?;
    }
    write_atomic(&dir.join("trials.csv"), &report::trials_csv(rows)?)?;
    write_atomic(&dir.join("anytime.csv"), &report::anytime_csv(rows)?)?;
    Ok(())
}
