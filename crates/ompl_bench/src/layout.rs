//! The order and spelling OMPL gives an experiment's parts in the log, which the reader
//! carries into the database: parameters, settings and properties sorted by their
//! `name TYPE` keys (OMPL keeps them in `std::map`s), enum types in order of first use.
//! The log writer and the database writer both follow this one layout.

use crate::error::Error;
use crate::model::{Experiment, PlannerRuns, Property, PropertyKind};
use crate::names::{self, IdentifierCheck};
use crate::validate;

/// A validated experiment with the order of its parts.
pub(crate) struct Layout<'a> {
    pub(crate) exp: &'a Experiment,
    /// Indices of `exp.parameters` in log order.
    pub(crate) parameters: Vec<usize>,
    /// Enum types (column name, labels) in order of first use.
    pub(crate) enums: Vec<(String, &'a [String])>,
    /// One per planner, in `exp.planners` order.
    pub(crate) planners: Vec<PlannerLayout<'a>>,
}

/// A planner's parts in log order.
pub(crate) struct PlannerLayout<'a> {
    pub(crate) planner: &'a PlannerRuns,
    /// Indices of `settings` in log order.
    pub(crate) settings: Vec<usize>,
    /// Indices of `run_properties` in log order.
    pub(crate) run_order: Vec<usize>,
    /// Indices of `progress_properties` in log order.
    pub(crate) progress_order: Vec<usize>,
    /// Whether the log has a progress section (OMPL writes one only when there are runs).
    pub(crate) has_progress: bool,
}

impl<'a> Layout<'a> {
    /// Validates `exp` and lays it out.
    pub(crate) fn of(exp: &'a Experiment, ids: &IdentifierCheck) -> Result<Self, Error> {
        validate::experiment(exp, ids)?;
        let parameters = sorted_by(&exp.parameters, |p| {
            format!("{} {}", p.name, p.value.sql_type())
        });
        let planners: Vec<_> = exp.planners.iter().map(PlannerLayout::of).collect();
        let mut enums: Vec<(String, &[String])> = Vec::new();
        for pl in &planners {
            let runs = pl.run_order.iter().map(|&i| &pl.planner.run_properties[i]);
            let progress = pl
                .progress_order
                .iter()
                .map(|&i| &pl.planner.progress_properties[i]);
            for property in runs.chain(progress) {
                if let PropertyKind::Enum(labels) = &property.kind {
                    let column = names::run_column(&property.name);
                    if !enums.iter().any(|(name, _)| *name == column) {
                        enums.push((column, labels));
                    }
                }
            }
        }
        Ok(Self {
            exp,
            parameters,
            enums,
            planners,
        })
    }

    /// The setup block's text as the reader returns it: ends with a line break unless empty.
    pub(crate) fn setup(&self) -> String {
        block_text(&self.exp.setup)
    }

    /// The CPU block's text as the reader returns it.
    pub(crate) fn cpu_info(&self) -> Option<String> {
        self.exp.cpu_info.as_deref().map(block_text)
    }
}

impl<'a> PlannerLayout<'a> {
    fn of(planner: &'a PlannerRuns) -> Self {
        Self {
            planner,
            settings: sorted_by(&planner.settings, |(key, _)| key.clone()),
            run_order: sorted_by(&planner.run_properties, property_key),
            progress_order: sorted_by(&planner.progress_properties, property_key),
            has_progress: !planner.progress_properties.is_empty() && !planner.runs.is_empty(),
        }
    }

    /// The settings lines `key = value`, in log order.
    pub(crate) fn setting_lines(&self) -> impl Iterator<Item = String> + '_ {
        self.settings.iter().map(|&i| {
            let (key, value) = &self.planner.settings[i];
            format!("{key} = {value}")
        })
    }

    /// The `plannerConfigs.settings` text the reader builds: each line with its line break,
    /// then `;`.
    pub(crate) fn settings_text(&self) -> String {
        self.setting_lines().map(|line| line + "\n;").collect()
    }
}

/// A property's line in the log and its sort key: `name TYPE`.
pub(crate) fn property_key(property: &Property) -> String {
    format!("{} {}", property.name, property.kind.sql_type())
}

fn block_text(text: &str) -> String {
    if text.is_empty() || text.ends_with('\n') {
        text.to_owned()
    } else {
        format!("{text}\n")
    }
}

/// Indices of `items` sorted by `key` (byte order, as `std::map<std::string, ...>`).
fn sorted_by<T>(items: &[T], key: impl Fn(&T) -> String) -> Vec<usize> {
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by_cached_key(|&i| key(&items[i]));
    order
}
