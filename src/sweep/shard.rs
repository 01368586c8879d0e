//! Shards: deterministic slices of a sweep's (cell, trial) list, each run on its own (one
//! Slurm array task) and written as one partial result file; [`collect`] reads the files of
//! every shard back for the merge, refusing missing, duplicated or foreign shards.
//!
//! Shard `i` of `n` (1-based) holds the items `j` of the list with `j mod n = i - 1`, so every
//! shard gets cells of every kind (the cost of a cell varies with its settings). Reals are
//! stored as their shortest round-trip text, so a merged report is bit for bit the one the
//! unsharded run writes.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use ocp::{Problem, System};
use planners::{Improvement, Registry, StopReason};
use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::plan::Sweep;
use crate::compare::ReferenceKind;
use crate::experiment::{TrialRecord, record_polished, run_trial, trial_setups};
use crate::polish::Polished;
use crate::roster::Roster;

/// The format tag of a shard file.
pub const FORMAT: &str = "rrt-control-sweep-shard/1";

/// `i/n`: which shard of how many.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// 1-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// Most shards a sweep may be split into.
pub const MAX_SHARDS: usize = 100_000;

impl std::str::FromStr for ShardSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}`: expected i/n, e.g. 1/4"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: the shard index `{i}` is not a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: the shard count `{n}` is not a whole number"))?;
        if count == 0 || count > MAX_SHARDS {
            return Err(format!(
                "`{s}`: the shard count must be in 1..={MAX_SHARDS}"
            ));
        }
        if index == 0 || index > count {
            return Err(format!("`{s}`: the shard index must be in 1..={count}"));
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl ShardSpec {
    /// The items of `items` in this shard.
    pub fn slice<T: Copy>(&self, items: &[T]) -> Vec<T> {
        items
            .iter()
            .enumerate()
            .filter(|(j, _)| j % self.count == self.index - 1)
            .map(|(_, &t)| t)
            .collect()
    }

    /// The file name of this shard's partial result.
    pub fn file_name(&self) -> String {
        let width = self.count.to_string().len();
        format!("shard-{:0width$}-of-{}.json", self.index, self.count)
    }
}

/// A real that survives the file exactly (its shortest round-trip text).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Exact(f64);

impl Serialize for Exact {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{:?}", self.0))
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse::<f64>()
            .map(Exact)
            .map_err(|_| serde::de::Error::custom(format!("`{text}` is not a real number")))
    }
}

fn exact(v: Option<f64>) -> Option<Exact> {
    v.map(Exact)
}

fn real(v: Option<Exact>) -> Option<f64> {
    v.map(|x| x.0)
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShardImprovement {
    iteration: usize,
    seconds: Exact,
    cost: Exact,
    steps: usize,
    connected_steps: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShardPolished {
    solver: ReferenceKind,
    status: String,
    cost: Exact,
    raw_cost: Exact,
    accepted: bool,
    rejected_because: Option<String>,
}

/// One trial of one cell, as the shard file holds it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShardTrial {
    cell: usize,
    trial: u64,
    seed: u64,
    start: Vec<Exact>,
    success: bool,
    first_iteration: Option<usize>,
    first_steps: Option<usize>,
    first_cost: Option<Exact>,
    best_steps: Option<usize>,
    best_cost: Option<Exact>,
    iterations: usize,
    tree_nodes: usize,
    seconds: Exact,
    stop_reason: StopReason,
    unfinished: bool,
    history: Vec<ShardImprovement>,
    polished: Option<ShardPolished>,
    scp_from_path: Option<Exact>,
}

impl ShardTrial {
    fn of(cell: usize, r: &TrialRecord) -> Self {
        Self {
            cell,
            trial: r.trial,
            seed: r.seed,
            start: r.start.iter().copied().map(Exact).collect(),
            success: r.success,
            first_iteration: r.first_iteration,
            first_steps: r.first_steps,
            first_cost: exact(r.first_cost),
            best_steps: r.best_steps,
            best_cost: exact(r.best_cost),
            iterations: r.iterations,
            tree_nodes: r.tree_nodes,
            seconds: Exact(r.seconds),
            stop_reason: r.stop_reason,
            unfinished: r.unfinished,
            history: r
                .history
                .iter()
                .map(|h| ShardImprovement {
                    iteration: h.iteration,
                    seconds: Exact(h.seconds),
                    cost: Exact(h.cost),
                    steps: h.steps,
                    connected_steps: h.connected_steps,
                })
                .collect(),
            polished: r.polished.as_ref().map(|p| ShardPolished {
                solver: p.solver,
                status: p.status.clone(),
                cost: Exact(p.cost),
                raw_cost: Exact(p.raw_cost),
                accepted: p.accepted,
                rejected_because: p.rejected_because.clone(),
            }),
            scp_from_path: exact(r.scp_from_path),
        }
    }

    fn record(&self, experiment: &str, planner: &str) -> TrialRecord {
        TrialRecord {
            experiment: experiment.to_string(),
            planner: planner.to_string(),
            trial: self.trial,
            seed: self.seed,
            start: self.start.iter().map(|x| x.0).collect(),
            success: self.success,
            first_iteration: self.first_iteration,
            first_steps: self.first_steps,
            first_cost: real(self.first_cost),
            best_steps: self.best_steps,
            best_cost: real(self.best_cost),
            iterations: self.iterations,
            tree_nodes: self.tree_nodes,
            seconds: self.seconds.0,
            stop_reason: self.stop_reason,
            unfinished: self.unfinished,
            history: self
                .history
                .iter()
                .map(|h| Improvement {
                    iteration: h.iteration,
                    seconds: h.seconds.0,
                    cost: h.cost.0,
                    steps: h.steps,
                    connected_steps: h.connected_steps,
                })
                .collect(),
            polished: self.polished.as_ref().map(|p| Polished {
                solver: p.solver,
                status: p.status.clone(),
                cost: p.cost.0,
                raw_cost: p.raw_cost.0,
                accepted: p.accepted,
                rejected_because: p.rejected_because.clone(),
                // The polished controls are not part of any report file.
                controls: Vec::new(),
            }),
            scp_from_path: real(self.scp_from_path),
            // A shard keeps no path: a merged sweep among obstacles has no planner incumbent
            // for the global reference and no homotopy class.
            obstacle_path: None,
        }
    }
}

/// A shard's partial result file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile {
    /// [`FORMAT`].
    format: String,
    /// The sweep's fingerprint (problem file, grid, trials).
    fingerprint: String,
    /// The problem argument of the sweep command.
    pub problem: String,
    /// The grid argument of the sweep command.
    pub grid: String,
    /// Trials per cell.
    pub trials: u32,
    /// 1-based shard index.
    pub shard: usize,
    /// Number of shards.
    pub shards: usize,
    /// Items (cell, trial) in the whole sweep.
    pub items: usize,
    /// Wall time of this shard's trials (s).
    pub seconds: f64,
    trials_run: Vec<ShardTrial>,
}

/// Run shard `spec` of `sweep` and write its partial file into `dir` (whole: temp file and
/// rename, so a requeued task never leaves a torn file); returns its path.
pub fn run_shard(
    sweep: &Sweep,
    registry: &Registry,
    budget: &crate::budget::Budget,
    spec: ShardSpec,
    problem_arg: &str,
    grid_arg: &str,
    dir: &Path,
) -> Result<PathBuf> {
    let started = std::time::Instant::now();
    let items = sweep.items();
    let mine = spec.slice(&items);
    let trials =
        ocp::with_problem!(&sweep.def.problem, p => run_items(sweep, p, registry, budget, &mine))?;
    let file = ShardFile {
        format: FORMAT.into(),
        fingerprint: sweep.fingerprint.clone(),
        problem: problem_arg.into(),
        grid: grid_arg.into(),
        trials: sweep.trials,
        shard: spec.index,
        shards: spec.count,
        items: items.len(),
        seconds: started.elapsed().as_secs_f64(),
        trials_run: trials,
    };
    let path = crate::output::report_file(dir, &spec.file_name())?;
    crate::output::write_atomic(&path, &serde_json::to_vec(&file)?)?;
    Ok(path)
}

fn run_items<const NX: usize, const NU: usize, S: System<NX, NU>>(
    sweep: &Sweep,
    problem: &Problem<NX, NU, S>,
    registry: &Registry,
    budget: &crate::budget::Budget,
    items: &[(usize, u64)],
) -> Result<Vec<ShardTrial>> {
    let roster = Roster::build(&sweep.def, problem, registry)?;
    let exp = &sweep.def.spec.experiments[&sweep.experiment];
    let setups = trial_setups(problem, exp, u64::from(sweep.trials))?;
    let planners = sweep
        .cells
        .iter()
        .map(|c| roster.get(&c.name))
        .collect::<Result<Vec<_>>>()?;
    // The same work per trial as the comparison pipeline's trial stage.
    Ok(items
        .par_iter()
        .map(|&(c, k)| {
            let planner = planners[c];
            let setup = &setups[k as usize];
            let termination = budget.trial_termination(&planner.entry.termination);
            let (result, seconds) = run_trial(planner.planner.as_ref(), &termination, setup);
            let record = record_polished(
                problem,
                &sweep.experiment,
                &planner.name,
                planner.entry.polish,
                setup,
                &result,
                seconds,
            );
            ShardTrial::of(c, &record)
        })
        .collect())
}

/// Read one shard file.
pub fn read_shard(path: &Path) -> Result<ShardFile> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file: ShardFile = serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a shard file of a sweep", path.display()))?;
    if file.format != FORMAT {
        bail!(
            "{}: format `{}`, expected `{FORMAT}`",
            path.display(),
            file.format
        );
    }
    Ok(file)
}

/// The shard files in `dirs` (each a folder of `shard-*-of-*.json` files, or one such file).
pub fn shard_paths(dirs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        if d.is_file() {
            out.push(d.clone());
            continue;
        }
        let entries = std::fs::read_dir(d)
            .with_context(|| format!("cannot read the folder {}", d.display()))?;
        let mut found: Vec<PathBuf> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
            })
            .collect();
        found.sort();
        out.extend(found);
    }
    if out.is_empty() {
        bail!(
            "no shard files (shard-*-of-*.json) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(out)
}

/// What the merge needs from the shard files.
#[derive(Debug)]
pub struct Collected {
    /// The problem argument of the sweep.
    pub problem: String,
    /// The grid argument of the sweep.
    pub grid: String,
    /// Trials per cell.
    pub trials: u32,
    /// Number of shards.
    pub shards: usize,
    /// Wall time of each shard's trials (s), by shard.
    pub shard_seconds: Vec<f64>,
    files: Vec<(PathBuf, ShardFile)>,
}

/// Read every shard file and check that they are the `n` shards of one sweep, each once.
pub fn collect(paths: &[PathBuf]) -> Result<Collected> {
    let files = paths
        .iter()
        .map(|p| read_shard(p).map(|f| (p.clone(), f)))
        .collect::<Result<Vec<_>>>()?;
    let (first_path, first) = &files[0];
    for (p, f) in &files[1..] {
        if f.fingerprint != first.fingerprint
            || f.shards != first.shards
            || f.trials != first.trials
        {
            bail!(
                "{} and {} are shards of different sweeps (problem file, grid, trials or shard count differ: {} {} x{} /{} against {} {} x{} /{})",
                first_path.display(),
                p.display(),
                first.problem,
                first.grid,
                first.trials,
                first.shards,
                f.problem,
                f.grid,
                f.trials,
                f.shards
            );
        }
    }
    let n = first.shards;
    let mut by_index: Vec<Vec<&Path>> = vec![Vec::new(); n];
    for (p, f) in &files {
        if f.shard == 0 || f.shard > n {
            bail!("{}: shard {} of {n} is out of range", p.display(), f.shard);
        }
        by_index[f.shard - 1].push(p);
    }
    let duplicated: Vec<String> = by_index
        .iter()
        .enumerate()
        .filter(|(_, ps)| ps.len() > 1)
        .map(|(i, ps)| {
            let files: Vec<String> = ps.iter().map(|p| p.display().to_string()).collect();
            format!("shard {}/{n} ({})", i + 1, files.join(", "))
        })
        .collect();
    let missing: Vec<String> = by_index
        .iter()
        .enumerate()
        .filter(|(_, ps)| ps.is_empty())
        .map(|(i, _)| format!("{}/{n}", i + 1))
        .collect();
    if !duplicated.is_empty() || !missing.is_empty() {
        let mut why = Vec::new();
        if !missing.is_empty() {
            why.push(format!("missing shards: {}", missing.join(", ")));
        }
        if !duplicated.is_empty() {
            why.push(format!("duplicated: {}", duplicated.join("; ")));
        }
        bail!(
            "refusing to merge {} shard files of {n}: {} (no report written)",
            files.len(),
            why.join("; ")
        );
    }
    let mut shard_seconds = vec![0.0; n];
    for (_, f) in &files {
        shard_seconds[f.shard - 1] = f.seconds;
    }
    Ok(Collected {
        problem: first.problem.clone(),
        grid: first.grid.clone(),
        trials: first.trials,
        shards: n,
        shard_seconds,
        files,
    })
}

impl Collected {
    /// The records of `sweep` from the shards, cell by cell and trial by trial (the
    /// comparison's order); an error when a shard's items are not its slice of the sweep.
    pub fn records(&self, sweep: &Sweep) -> Result<Vec<TrialRecord>> {
        let fingerprint = &self.files[0].1.fingerprint;
        if *fingerprint != sweep.fingerprint {
            bail!(
                "the shards were written for another version of {} or {} (fingerprint {fingerprint}, now {}); rerun the sweep",
                self.problem,
                self.grid,
                sweep.fingerprint
            );
        }
        let items = sweep.items();
        let mut slots: Vec<Option<TrialRecord>> = vec![None; items.len()];
        for (path, f) in &self.files {
            let spec = ShardSpec {
                index: f.shard,
                count: f.shards,
            };
            let expected = spec.slice(&items);
            let got: Vec<(usize, u64)> = f.trials_run.iter().map(|t| (t.cell, t.trial)).collect();
            if got != expected {
                bail!(
                    "{}: shard {spec} holds {} trials, not the {} of its slice of the sweep",
                    path.display(),
                    got.len(),
                    expected.len()
                );
            }
            for t in &f.trials_run {
                let cell = &sweep.cells[t.cell];
                let j = t.cell * sweep.trials as usize + t.trial as usize;
                slots[j] = Some(t.record(&sweep.experiment, &cell.name));
            }
        }
        slots
            .into_iter()
            .enumerate()
            .map(|(j, r)| r.with_context(|| format!("no shard holds item {j} of the sweep")))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs_parse_and_refuse_out_of_range() {
        let s: ShardSpec = "2/4".parse().unwrap();
        assert_eq!((s.index, s.count), (2, 4));
        for bad in ["0/4", "5/4", "1/0", "a/4", "1-4", "1/x"] {
            assert!(bad.parse::<ShardSpec>().is_err(), "{bad}");
        }
    }

    #[test]
    fn slices_partition_the_items() {
        let items: Vec<usize> = (0..23).collect();
        for n in [1, 3, 4, 23, 30] {
            let mut all: Vec<usize> = (1..=n)
                .flat_map(|i| ShardSpec { index: i, count: n }.slice(&items))
                .collect();
            all.sort_unstable();
            assert_eq!(all, items, "n = {n}");
        }
    }

    #[test]
    fn reals_survive_the_file_bit_for_bit() {
        let values = [
            0.1 + 0.2,
            1.0 / 3.0,
            5e-324,
            f64::MAX,
            -0.0,
            f64::INFINITY,
            123_456.789e-300,
        ];
        for v in values {
            let text = serde_json::to_string(&Exact(v)).unwrap();
            let back: Exact = serde_json::from_str(&text).unwrap();
            assert_eq!(back.0.to_bits(), v.to_bits(), "{v:?} -> {text}");
        }
        let nan: Exact =
            serde_json::from_str(&serde_json::to_string(&Exact(f64::NAN)).unwrap()).unwrap();
        assert!(nan.0.is_nan());
    }
}
