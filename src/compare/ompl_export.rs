//! The comparison in OMPL's benchmark formats, for Planner Arena and
//! `ompl_benchmark_statistics.py`: one benchmark log per experiment of the problem file and
//! the SQLite database OMPL's reader builds from them (see the `ompl_bench` crate).
//!
//! Files, in the report folder:
//! - `<problem>.<i>.<experiment>.log`, `i` the experiment's position in the file (zero-padded
//!   to the same width), so that a shell glob (`<problem>.*.log`) lists the logs in the order
//!   the database holds the experiments: OMPL's reader numbers experiments in the order it
//!   reads the logs, and one log holds one experiment;
//! - `<problem>.db`: the database of every experiment, the one
//!   `ompl_benchmark_statistics.py -d <problem>.db <problem>.*.log` builds.
//!
//! Each OMPL experiment is named `<problem>.<experiment>`; its planner configurations are
//! the experiment's planners, with their settings as resolved (defaults included); a run is a
//! trial (the columns of trials.csv that OMPL's tools can plot), and its progress rows are
//! the trial's anytime history: (time, best cost, iterations) at each improvement.

use std::path::Path;

use anyhow::{Context, Result};
use ocp::{Problem, ProblemDefinition, System};
use ompl_bench::{
    Experiment, Parameter, ParameterValue, PlannerRuns, Property, Value, ompl_date, write_db,
    write_log,
};
use planners::StopReason;

use super::results::{ExperimentResult, TrialRow};
use crate::output::report_file;

/// Labels of the `status` enum: why the run stopped, as the planners crate names its stop
/// reasons; a reason not listed here is `other`.
pub const STATUS_LABELS: [&str; 7] = [
    "first-solution",
    "max-iterations",
    "max-nodes",
    "time-limit",
    "exhausted",
    "deadline",
    "other",
];

/// The `status` value (an index into [`STATUS_LABELS`]) of a stop reason.
pub fn status_index(reason: StopReason) -> usize {
    let name = serde_json::to_value(reason)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default();
    STATUS_LABELS
        .iter()
        .position(|&l| l == name)
        .unwrap_or(STATUS_LABELS.len() - 1)
}

/// What the export needs of one experiment.
#[derive(Debug, Clone)]
pub struct ExportExperiment {
    /// The experiment's name in the problem file.
    pub name: String,
    /// `x0` or `uniform`.
    pub starts: String,
    /// Trials per planner.
    pub trials: u32,
    /// The experiment's seed.
    pub seed: u64,
    /// Its planners, in order.
    pub planners: Vec<String>,
}

impl ExportExperiment {
    /// The export's view of a comparison's experiment.
    pub fn of(e: &ExperimentResult) -> Self {
        Self {
            name: e.name.clone(),
            starts: e.starts.clone(),
            trials: e.trials,
            seed: e.seed,
            planners: e
                .planners
                .iter()
                .map(|p| p.summary.planner.clone())
                .collect(),
        }
    }
}

/// The file names the export writes for `def`, in order: the logs, then the database.
pub fn file_names(def: &ProblemDefinition, experiments: &[ExportExperiment]) -> Vec<String> {
    let width = experiments.len().saturating_sub(1).to_string().len();
    let mut names: Vec<String> = experiments
        .iter()
        .enumerate()
        .map(|(i, e)| format!("{}.{i:0width$}.{}.log", def.name, e.name))
        .collect();
    names.push(format!("{}.db", def.name));
    names
}

/// Write the logs and the database of the comparison into `dir`; returns the file names.
pub fn write<const NX: usize, const NU: usize, S: System<NX, NU>>(
    dir: &Path,
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    experiments: &[ExperimentResult],
    rows: &[TrialRow],
) -> Result<Vec<String>> {
    let exps: Vec<ExportExperiment> = experiments.iter().map(ExportExperiment::of).collect();
    write_rows(dir, def, problem, &exps, rows)
}

/// Write the logs and the database of `experiments` (their trials in `rows`) into `dir`;
/// returns the file names.
pub fn write_rows<const NX: usize, const NU: usize, S: System<NX, NU>>(
    dir: &Path,
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    experiments: &[ExportExperiment],
    rows: &[TrialRow],
) -> Result<Vec<String>> {
    let context = ExportContext::of(def, problem);
    let exps: Vec<Experiment> = experiments
        .iter()
        .map(|e| context.experiment(def, e, rows))
        .collect::<Result<_>>()?;
    let names = file_names(def, experiments);
    for (exp, name) in exps.iter().zip(&names) {
        write_log(exp, report_file(dir, name)?)
            .with_context(|| format!("OMPL benchmark log of experiment `{}`", exp.name))?;
    }
    let db = names.last().context("no database name")?;
    write_db(&exps, report_file(dir, db)?).context("OMPL benchmark database")?;
    Ok(names)
}

/// `experiment --out DIR`: the OMPL log and database of one experiment's trials, without
/// references (the ratio, optimum and polished columns are empty), written whole into
/// `out` (staged and swapped in like a report). Returns the file names.
pub fn write_experiment_report<const NX: usize, const NU: usize, S: System<NX, NU>>(
    out: &Path,
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    experiment: ExportExperiment,
    records: Vec<crate::experiment::TrialRecord>,
) -> Result<Vec<String>> {
    let staging = crate::output::ReportDir::prepare(out)?;
    let rows: Vec<TrialRow> = records
        .into_iter()
        .map(TrialRow::without_references)
        .collect();
    let names = write_rows(staging.path(), def, problem, &[experiment], &rows)?;
    staging.commit()?;
    Ok(names)
}

/// What every experiment of one problem shares.
struct ExportContext {
    host: String,
    date: String,
    setup: String,
    cpu_info: String,
    parameters: Vec<Parameter>,
}

impl ExportContext {
    fn of<const NX: usize, const NU: usize, S: System<NX, NU>>(
        def: &ProblemDefinition,
        problem: &Problem<NX, NU, S>,
    ) -> Self {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| i64::try_from(d.as_secs()).unwrap_or(i64::MAX));
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        Self {
            host: one_word(&host_name()),
            date: ompl_date(now),
            setup: setup_text(def),
            cpu_info: format!(
                "{cores} logical cores, {} rayon threads\n",
                rayon::current_num_threads()
            ),
            parameters: problem_parameters(problem),
        }
    }

    fn experiment(
        &self,
        def: &ProblemDefinition,
        e: &ExportExperiment,
        rows: &[TrialRow],
    ) -> Result<Experiment> {
        let mine: Vec<&TrialRow> = rows
            .iter()
            .filter(|r| r.record.experiment == e.name)
            .collect();
        let mut parameters = self.parameters.clone();
        parameters.push(Parameter::new(
            "starts",
            ParameterValue::Text(e.starts.clone()),
        ));
        let planners = e
            .planners
            .iter()
            .map(|name| {
                let runs: Vec<&TrialRow> = mine
                    .iter()
                    .copied()
                    .filter(|r| &r.record.planner == name)
                    .collect();
                planner_runs(def, name, &runs)
            })
            .collect::<Result<Vec<_>>>()?;
        let time_limit = e
            .planners
            .iter()
            .map(|p| planner_time_limit(def, p))
            .fold(0.0_f64, f64::max);
        Ok(Experiment {
            name: one_word(&format!("{}.{}", def.name, e.name)),
            host: self.host.clone(),
            date: self.date.clone(),
            library: "rrt-control".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            setup: self.setup.clone(),
            cpu_info: Some(self.cpu_info.clone()),
            seed: e.seed,
            time_limit,
            // No memory limit is enforced.
            memory_limit: f64::INFINITY,
            run_count: e.trials,
            // The plans' wall time, summed (the references and files are not data collection).
            total_time: mine.iter().map(|r| r.record.seconds).sum(),
            parameters,
            planners,
        })
    }
}

/// A planner's wall-time limit per run (s), +inf without one.
fn planner_time_limit(def: &ProblemDefinition, planner: &str) -> f64 {
    crate::roster::parse_entry(def, planner)
        .ok()
        .and_then(|e| e.termination.time_limit)
        .map_or(f64::INFINITY, |d| d.as_secs_f64())
}

/// The run properties, in the order of [`run_values`].
fn run_properties() -> Vec<Property> {
    vec![
        Property::real("time"),
        Property::boolean("solved"),
        Property::enumeration("status", STATUS_LABELS),
        Property::real("best cost"),
        Property::real("first cost"),
        Property::integer("iterations"),
        Property::integer("graph states"),
        Property::integer("steps"),
        Property::integer("first steps"),
        Property::integer("first iteration"),
        Property::real("ratio own"),
        Property::real("ratio best"),
        Property::real("qp own cost"),
        Property::real("qp best cost"),
        Property::real("polished cost"),
        Property::integer("trial"),
        Property::text("seed"),
        Property::text("start"),
    ]
}

fn integer(v: Option<usize>) -> Value {
    v.map_or(Value::Missing, |v| {
        Value::Integer(i64::try_from(v).unwrap_or(i64::MAX))
    })
}

fn real(v: Option<f64>) -> Value {
    v.map_or(Value::Missing, Value::Real)
}

/// One trial as a run.
fn run_values(row: &TrialRow) -> Vec<Value> {
    let r = &row.record;
    let start: Vec<String> = r.start.iter().map(|v| v.to_string()).collect();
    vec![
        Value::Real(r.seconds),
        Value::Boolean(r.success),
        Value::Enum(status_index(r.stop_reason)),
        real(r.best_cost),
        real(r.first_cost),
        integer(Some(r.iterations)),
        integer(Some(r.tree_nodes)),
        integer(r.best_steps),
        integer(r.first_steps),
        integer(r.first_iteration),
        real(row.ratio_own),
        real(row.ratio_best),
        real(row.qp_own),
        real(row.qp_best),
        real(r.polished.as_ref().map(|p| p.cost)),
        Value::Integer(i64::try_from(r.trial).unwrap_or(i64::MAX)),
        Value::Text(r.seed.to_string()),
        Value::Text(start.join(" ")),
    ]
}

/// The anytime history as progress rows (time, best cost, iterations); of improvements at
/// the same wall time (the clock's resolution) the last is kept, so times are unique.
fn progress_rows(row: &TrialRow) -> Vec<Vec<Value>> {
    let mut out: Vec<Vec<Value>> = Vec::with_capacity(row.record.history.len());
    let mut last_time = f64::NEG_INFINITY;
    for h in &row.record.history {
        let values = vec![
            Value::Real(h.seconds),
            Value::Real(h.cost),
            integer(Some(h.iteration)),
        ];
        if h.seconds == last_time {
            if let Some(last) = out.last_mut() {
                *last = values;
            }
        } else {
            out.push(values);
        }
        last_time = h.seconds;
    }
    out
}

fn planner_runs(def: &ProblemDefinition, name: &str, rows: &[&TrialRow]) -> Result<PlannerRuns> {
    Ok(PlannerRuns {
        name: name.to_string(),
        settings: planner_settings(def, name),
        run_properties: run_properties(),
        runs: rows.iter().map(|r| run_values(r)).collect(),
        progress_properties: vec![
            Property::real("time"),
            Property::real("best cost"),
            Property::integer("iterations"),
        ],
        progress: rows.iter().map(|r| progress_rows(r)).collect(),
    })
}

/// A planner's settings as (key, value) pairs: the algorithm, polish and termination, then
/// for a shipped algorithm every setting as resolved (defaults included), else the table as
/// written. Nested keys are joined with `.`.
pub fn planner_settings(def: &ProblemDefinition, name: &str) -> Vec<(String, String)> {
    let Some(table) = def.spec.planners.get(name) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let max_iter = ocp::with_problem!(&def.problem, p => p.max_iter());
    let Ok(entry) = planners::PlannerEntry::parse(table, max_iter) else {
        flatten("", &toml::Value::Table(table.clone()), &mut out);
        return out;
    };
    let t = &entry.termination;
    out.push(("algorithm".into(), entry.algorithm.clone()));
    out.push(("polish".into(), entry.polish.to_string()));
    out.push(("max_iter".into(), t.max_iter.to_string()));
    out.push((
        "max_nodes".into(),
        t.max_nodes.map_or("none".into(), |n| n.to_string()),
    ));
    out.push(("stop_at_first".into(), t.stop_at_first.to_string()));
    out.push((
        "time_limit".into(),
        t.time_limit
            .map_or("none".into(), |d| d.as_secs_f64().to_string()),
    ));
    let resolved = crate::roster::shipped_settings(table)
        .and_then(|(_, _, settings)| toml::Value::try_from(settings).ok());
    match resolved {
        Some(value) => flatten("", &value, &mut out),
        None => flatten("", &toml::Value::Table(entry.settings.clone()), &mut out),
    }
    out
}

fn flatten(prefix: &str, value: &toml::Value, out: &mut Vec<(String, String)>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        toml::Value::String(s) => out.push((prefix.to_string(), one_line(s))),
        other => out.push((prefix.to_string(), one_line(&other.to_string()))),
    }
}

/// The problem's horizon, step, iteration budget, goal and bounds, as experiment parameters.
fn problem_parameters<const NX: usize, const NU: usize, S: System<NX, NU>>(
    p: &Problem<NX, NU, S>,
) -> Vec<Parameter> {
    let real = |name: String, v: f64| Parameter::new(name, ParameterValue::Real(v));
    let mut out = vec![
        real("horizon".into(), p.t_max),
        real("dt".into(), p.dt),
        Parameter::new(
            "max iterations",
            ParameterValue::Integer(i64::try_from(p.max_iter()).unwrap_or(i64::MAX)),
        ),
        real("goal tol".into(), p.goal_tol),
        Parameter::new(
            "integrator",
            ParameterValue::Text(one_line(&format!("{:?}", p.integrator))),
        ),
    ];
    for i in 0..NX {
        out.push(real(format!("x{i} min"), p.state_box.min[i]));
        out.push(real(format!("x{i} max"), p.state_box.max[i]));
        out.push(real(format!("x{i} start"), p.x0[i]));
        out.push(real(format!("x{i} goal"), p.goal[i]));
    }
    for i in 0..NU {
        out.push(real(format!("u{i} min"), p.control_box.min[i]));
        out.push(real(format!("u{i} max"), p.control_box.max[i]));
    }
    out
}

/// The setup text: the problem's name, description, file and its system and problem tables.
fn setup_text(def: &ProblemDefinition) -> String {
    let mut text = format!("problem {}\n", def.name);
    if let Some(d) = &def.spec.description {
        text.push_str(&format!("{}\n", one_line(d)));
    }
    text.push_str(&format!("file {}\n", def.file.display()));
    let table = |name: &str, v: Result<String, toml::ser::Error>| match v {
        Ok(t) => format!("[{name}]\n{t}"),
        Err(_) => String::new(),
    };
    text.push_str(&table("system", toml::to_string(&def.spec.system)));
    text.push_str(&table("problem", toml::to_string(&def.spec.problem)));
    text.replace('\r', "")
}

/// `text` on one line (line breaks become spaces).
fn one_line(text: &str) -> String {
    text.replace(['\n', '\r'], " ")
}

/// `text` as one word (blanks become `_`), as OMPL's reader keeps only the last word.
fn one_word(text: &str) -> String {
    let word: String = text
        .chars()
        .map(|c| {
            if c.is_whitespace() || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if word.is_empty() {
        "unknown".into()
    } else {
        word
    }
}

/// This machine's host name (`unknown` when it cannot be read).
fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: `buf` is valid for `buf.len()` bytes; gethostname writes at most that many.
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    if rc != 0 {
        return "unknown".into();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use planners::Improvement;

    fn row_with_history(history: &[(f64, f64, usize)]) -> TrialRow {
        let record = crate::experiment::TrialRecord {
            experiment: "e".into(),
            planner: "p".into(),
            trial: 0,
            seed: 1,
            start: vec![0.0, 0.0],
            success: true,
            first_iteration: Some(1),
            first_steps: Some(1),
            first_cost: Some(1.0),
            best_steps: Some(1),
            best_cost: Some(0.5),
            iterations: 10,
            tree_nodes: 10,
            seconds: 0.1,
            stop_reason: StopReason::MaxIterations,
            unfinished: false,
            history: history
                .iter()
                .map(|&(seconds, cost, iteration)| Improvement {
                    iteration,
                    seconds,
                    cost,
                    steps: 1,
                    connected_steps: 0,
                })
                .collect(),
            polished: None,
            scp_from_path: None,
            obstacle_path: None,
        };
        TrialRow::without_references(record)
    }

    #[test]
    fn progress_times_are_unique_and_keep_the_last_cost_at_a_time() {
        let row = row_with_history(&[(0.1, 3.0, 5), (0.1, 2.0, 6), (0.2, 1.0, 9)]);
        let rows = progress_rows(&row);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0][1], Value::Real(2.0));
        assert_eq!(rows[0][2], Value::Integer(6));
        assert_eq!(rows[1][0], Value::Real(0.2));
    }

    #[test]
    fn every_stop_reason_has_its_own_label() {
        let reasons = [
            StopReason::FirstSolution,
            StopReason::MaxIterations,
            StopReason::MaxNodes,
            StopReason::TimeLimit,
            StopReason::Exhausted,
            StopReason::Deadline,
        ];
        let mut seen: Vec<usize> = reasons.iter().map(|&r| status_index(r)).collect();
        assert!(
            seen.iter().all(|&i| i < STATUS_LABELS.len() - 1),
            "{seen:?}"
        );
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), reasons.len());
    }

    #[test]
    fn one_word_replaces_blanks() {
        assert_eq!(one_word("a b\tc"), "a_b_c");
        assert_eq!(one_word(""), "unknown");
    }
}
