//! A sweep made concrete: the problem file with one planner table per cell of the grid and
//! the one experiment it runs, so that the comparison pipeline runs it like any problem file.

use anyhow::{Context, Result, bail};
use ocp::ProblemDefinition;
use planners::Registry;

use super::grid::{Cell, Grid, set_key};

/// A sweep of a grid over one experiment of a problem file.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The problem file with the cells as its planners and the grid's experiment as its only
    /// experiment (its planners the cells, its trials and checkpoints the grid's); no checks.
    pub def: ProblemDefinition,
    /// The grid.
    pub grid: Grid,
    /// Its cells, in order (the experiment's planner order).
    pub cells: Vec<Cell>,
    /// The experiment's name.
    pub experiment: String,
    /// Trials per cell.
    pub trials: u32,
    /// The command that reproduces the whole sweep (quoted in the report).
    pub command: String,
    /// A hash of the problem file, the grid, the trial count and the program's version:
    /// shards of one sweep share it.
    pub fingerprint: String,
}

impl Sweep {
    /// The sweep of `grid` on `def` (`problem_arg` and `grid_arg` as given on the command
    /// line, for the report's command); every cell's planner table is built with `registry`
    /// so a bad value is refused before any work starts.
    pub fn new(
        def: &ProblemDefinition,
        grid: Grid,
        trials: Option<u32>,
        registry: &Registry,
        problem_arg: &str,
        grid_arg: &str,
    ) -> Result<Self> {
        let at = grid.file.display().to_string();
        crate::guard::check_trials(trials)?;
        let Some(exp) = def.spec.experiments.get(&grid.experiment) else {
            let known: Vec<&str> = def.spec.experiments.keys().map(String::as_str).collect();
            bail!(
                "{at}: key `experiment`: {} has no experiment `{}` (known: {})",
                def.file.display(),
                grid.experiment,
                known.join(", ")
            );
        };
        let cells = grid.cells();
        let mut spec = def.spec.clone();
        spec.planners.clear();
        for cell in &cells {
            let Some(base) = def.spec.planners.get(&cell.base) else {
                let known: Vec<&str> = def.spec.planners.keys().map(String::as_str).collect();
                bail!(
                    "{at}: key `planners`: {} has no planner `{}` (known: {})",
                    def.file.display(),
                    cell.base,
                    known.join(", ")
                );
            };
            let mut table = base.clone();
            for (key, value) in grid.set.iter().chain(&cell.values) {
                set_key(&mut table, key, value.clone()).with_context(|| {
                    format!("{at}: planner `{}` of {}", cell.base, def.file.display())
                })?;
            }
            spec.planners.insert(cell.name.clone(), table);
        }
        let mut exp = exp.clone();
        let trials = trials.or(grid.trials).unwrap_or(exp.trials);
        exp.trials = trials;
        exp.planners = Some(cells.iter().map(|c| c.name.clone()).collect());
        if let Some(checkpoints) = &grid.checkpoints {
            exp.checkpoints = checkpoints.clone();
        }
        // Peers and the paper's figures are about the file's own planners, not the cells.
        exp.peers.clear();
        spec.experiments.clear();
        spec.experiments.insert(grid.experiment.clone(), exp);
        spec.checks.clear();
        let sweep_def = ProblemDefinition {
            spec,
            ..def.clone()
        };
        crate::roster::check_all(&sweep_def, registry)
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("{at}: a cell of the grid does not build"))?;
        let problem_text = std::fs::read(&def.file)
            .with_context(|| format!("cannot read {}", def.file.display()))?;
        let mut h = Fnv::new();
        h.write(&problem_text);
        h.write(&[0]);
        h.write(grid.text.as_bytes());
        h.write(&trials.to_le_bytes());
        h.write(env!("CARGO_PKG_VERSION").as_bytes());
        Ok(Self {
            def: sweep_def,
            experiment: grid.experiment.clone(),
            command: format!("rrt-control sweep {problem_arg} --grid {grid_arg}"),
            fingerprint: format!("{:016x}", h.finish()),
            grid,
            cells,
            trials,
        })
    }

    /// The (cell, trial) list, cell by cell.
    pub fn items(&self) -> Vec<(usize, u64)> {
        (0..self.cells.len())
            .flat_map(|c| (0..u64::from(self.trials)).map(move |k| (c, k)))
            .collect()
    }
}

/// FNV-1a, 64 bits: a stable hash of the inputs (not for security).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn finish(&self) -> u64 {
        self.0
    }
}
