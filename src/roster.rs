//! The problem file's planners, built once with a [`Registry`]: for each `[planners.NAME]`
//! table its entry (algorithm, polish, termination) and the planner itself, behind
//! [`DynPlanner`], so the shipped planners and a researcher's own run through the same
//! trials, references, gaps and report.

use std::path::Path;

use ocp::{AnyProblem, Problem, ProblemDefinition, SpecError, System};
use planners::{
    DynPlanner, PlannerAlgorithm, PlannerEntry, PlannerSettings, Registry, SettingsError,
};

/// One named planner of the problem file, built for a problem of NX states and NU controls.
pub struct RosterEntry<const NX: usize, const NU: usize> {
    /// Its name (the key of `[planners.NAME]`).
    pub name: String,
    /// Its algorithm, polish flag and termination.
    pub entry: PlannerEntry,
    /// The planner.
    pub planner: Box<dyn DynPlanner<NX, NU>>,
}

impl<const NX: usize, const NU: usize> std::fmt::Debug for RosterEntry<NX, NU> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RosterEntry")
            .field("name", &self.name)
            .field("entry", &self.entry)
            .finish_non_exhaustive()
    }
}

/// Every planner of a problem file, in the file's (alphabetical) order.
#[derive(Debug)]
pub struct Roster<const NX: usize, const NU: usize> {
    entries: Vec<RosterEntry<NX, NU>>,
}

/// A planner table's error as a problem-file error: the file, `planners.NAME.KEY`, the reason.
pub fn settings_error(file: &Path, name: &str, e: SettingsError) -> SpecError {
    let key = match e.key {
        Some(k) => format!("planners.{name}.{k}"),
        None => format!("planners.{name}"),
    };
    SpecError::invalid(file, key, e.reason)
}

/// Split and check the planner table `name` of `def`.
pub fn parse_entry(def: &ProblemDefinition, name: &str) -> Result<PlannerEntry, SpecError> {
    let table = def.spec.planners.get(name).ok_or_else(|| {
        let known: Vec<&str> = def.spec.planners.keys().map(String::as_str).collect();
        SpecError::invalid(
            &def.file,
            "planners",
            format!("no planner `{name}` (known: {})", known.join(", ")),
        )
    })?;
    let max_iter = ocp::with_problem!(&def.problem, p => p.max_iter());
    PlannerEntry::parse(table, max_iter).map_err(|e| settings_error(&def.file, name, e))
}

/// Build every planner of `def` with `registry` (whatever the problem's dimensions), so a
/// bad table is refused before any work starts.
pub fn check_all(def: &ProblemDefinition, registry: &Registry) -> Result<(), SpecError> {
    for name in def.spec.planners.keys() {
        let entry = parse_entry(def, name)?;
        registry
            .build(&entry, &def.problem)
            .map_err(|e| settings_error(&def.file, name, e))?;
    }
    Ok(())
}

impl<const NX: usize, const NU: usize> Roster<NX, NU> {
    /// Build every planner of `def`, whose typed problem is `problem`.
    pub fn build<S: System<NX, NU>>(
        def: &ProblemDefinition,
        _problem: &Problem<NX, NU, S>,
        registry: &Registry,
    ) -> Result<Self, SpecError> {
        let entries = def
            .spec
            .planners
            .keys()
            .map(|name| Self::build_one(def, &def.problem, registry, name))
            .collect::<Result<_, _>>()?;
        Ok(Self { entries })
    }

    fn build_one(
        def: &ProblemDefinition,
        problem: &AnyProblem,
        registry: &Registry,
        name: &str,
    ) -> Result<RosterEntry<NX, NU>, SpecError> {
        let entry = parse_entry(def, name)?;
        let built = registry
            .build(&entry, problem)
            .map_err(|e| settings_error(&def.file, name, e))?;
        let planner = built.downcast::<NX, NU>().ok_or_else(|| {
            SpecError::invalid(
                &def.file,
                format!("planners.{name}"),
                format!("was built for another problem than {NX} states and {NU} controls"),
            )
        })?;
        Ok(RosterEntry {
            name: name.to_string(),
            entry,
            planner,
        })
    }

    /// The planner `name`, or an error naming the known ones.
    pub fn get(&self, name: &str) -> anyhow::Result<&RosterEntry<NX, NU>> {
        self.entries.iter().find(|e| e.name == name).ok_or_else(|| {
            anyhow::anyhow!(
                "no planner `{name}` in [planners] (known: {})",
                self.names().join(", ")
            )
        })
    }

    /// Every planner's name, in order.
    pub fn names(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.name.as_str()).collect()
    }

    /// Every planner, in order.
    pub fn entries(&self) -> &[RosterEntry<NX, NU>] {
        &self.entries
    }

    /// Refuse, before any trial runs, planners among `names` whose trees (`trials` of them,
    /// as many at once as there are worker threads) would take more than the budget's
    /// memory; the error names the file, the planner and the estimate.
    pub fn check_memory(
        &self,
        file: &Path,
        names: &[String],
        trials: u64,
        budget: &crate::budget::Budget,
    ) -> anyhow::Result<()> {
        let concurrent = trials.min(rayon::current_num_threads() as u64);
        for name in names {
            let e = self.get(name)?;
            let bytes = planners::footprint::tree_bytes::<NX, NU>(&e.entry.termination);
            budget.check_trees(
                &format!("{}: planners.{name} (max_iter, max_nodes)", file.display()),
                bytes,
                concurrent,
            )?;
        }
        Ok(())
    }
}

/// A planner table of a shipped algorithm, read: its entry and settings (`None` for another
/// algorithm or a table that does not parse). For the report's descriptions.
pub fn shipped_settings(
    table: &toml::Table,
) -> Option<(PlannerAlgorithm, PlannerEntry, PlannerSettings)> {
    let entry = PlannerEntry::parse(table, 1).ok()?;
    let algorithm = PlannerAlgorithm::from_name(&entry.algorithm)?;
    let settings = planners::registry::deserialize_settings(&entry.settings).ok()?;
    Some((algorithm, entry, settings))
}

/// A planner table as one line of TOML (`algorithm = "sst", goal_bias = 0.1, ...`).
pub fn table_line(table: &toml::Table) -> String {
    table
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
