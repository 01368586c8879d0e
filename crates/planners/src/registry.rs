//! Planners by algorithm name, as a problem file's `[planners.NAME]` tables name them: the
//! shipped ones and any a researcher registers ([`PlannerPlugin`]).
//!
//! A planner table is split by [`PlannerEntry::parse`] into the keys every planner has
//! (`algorithm`, `polish`, and the termination: `max_iter`, `max_nodes`, `stop_at_first`,
//! `time_limit`) and the rest, which the algorithm's plugin deserialises into its own
//! settings type and validates when it builds the planner for a problem.

use std::any::Any;
use std::time::Duration;

use ocp::{AnyProblem, Problem, System, with_problem};
use serde::de::DeserializeOwned;

use crate::error::PlanError;
use crate::executor::{MAX_ITERATIONS, Termination};
use crate::planner::DynPlanner;
use crate::settings::{PlannerAlgorithm, PlannerSettings};
use crate::shipped::ShippedPlanner;

/// Most seconds a `time_limit` may be (a year).
pub const MAX_TIME_LIMIT: f64 = 3.2e7;

/// A bad planner table: the key (relative to the table, e.g. `sst.max_steps`; `None` for
/// the table as a whole) and the reason.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{reason}", key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
pub struct SettingsError {
    /// The key, relative to the planner's table.
    pub key: Option<String>,
    /// What is wrong.
    pub reason: String,
}

impl SettingsError {
    fn at(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: Some(key.into()),
            reason: reason.into(),
        }
    }
}

impl From<PlanError> for SettingsError {
    fn from(e: PlanError) -> Self {
        let key = match &e {
            PlanError::InvalidConfig { field, reason } => {
                return Self::at(*field, reason.clone());
            }
            PlanError::NoIntegerControl { .. } => Some("prob_contr".to_string()),
            PlanError::Integrator(_) | PlanError::UnsupportedDimension { .. } => None,
        };
        Self {
            key,
            reason: e.to_string(),
        }
    }
}

/// One `[planners.NAME]` table, split into the keys every planner has and the algorithm's
/// own settings.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerEntry {
    /// `algorithm`: the name the planner's plugin is registered under.
    pub algorithm: String,
    /// `polish`: after planning, re-solve the best path's horizon locally (the QP for linear
    /// systems, SCP otherwise); the comparison reports raw and polished.
    pub polish: bool,
    /// `max_iter` (default: the problem's floor(t_max / dt)), `max_nodes`, `stop_at_first`,
    /// `time_limit` (s).
    pub termination: Termination,
    /// Every other key: the algorithm's settings.
    pub settings: toml::Table,
}

impl PlannerEntry {
    /// Split `table`; `default_max_iter` applies unless it sets `max_iter`.
    pub fn parse(table: &toml::Table, default_max_iter: usize) -> Result<Self, SettingsError> {
        let mut settings = table.clone();
        let algorithm = match settings.remove("algorithm") {
            Some(toml::Value::String(s)) => s,
            Some(v) => {
                return Err(SettingsError::at(
                    "algorithm",
                    format!("must be a string (got {})", v.type_str()),
                ));
            }
            None => return Err(SettingsError::at("algorithm", "is missing")),
        };
        let polish = take_bool(&mut settings, "polish")?.unwrap_or(false);
        let stop_at_first = take_bool(&mut settings, "stop_at_first")?.unwrap_or(false);
        let max_iter = match take_count(&mut settings, "max_iter", MAX_ITERATIONS)? {
            Some(m) => m,
            None => default_max_iter,
        };
        let max_nodes = take_count(&mut settings, "max_nodes", MAX_ITERATIONS)?;
        let time_limit = match settings.remove("time_limit") {
            None => None,
            Some(v) => {
                let t = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
                match t {
                    Some(t) if t > 0.0 && t <= MAX_TIME_LIMIT => Some(Duration::from_secs_f64(t)),
                    _ => {
                        return Err(SettingsError::at(
                            "time_limit",
                            format!(
                                "must be a number of seconds in (0, {MAX_TIME_LIMIT}] (got {v})"
                            ),
                        ));
                    }
                }
            }
        };
        let termination = Termination {
            max_iter,
            max_nodes,
            stop_at_first,
            time_limit,
            deadline: None,
        };
        termination.validate()?;
        Ok(Self {
            algorithm,
            polish,
            termination,
            settings,
        })
    }
}

fn take_bool(table: &mut toml::Table, key: &str) -> Result<Option<bool>, SettingsError> {
    match table.remove(key) {
        None => Ok(None),
        Some(toml::Value::Boolean(b)) => Ok(Some(b)),
        Some(v) => Err(SettingsError::at(
            key,
            format!("must be true or false (got {v})"),
        )),
    }
}

fn take_count(
    table: &mut toml::Table,
    key: &str,
    max: usize,
) -> Result<Option<usize>, SettingsError> {
    match table.remove(key) {
        None => Ok(None),
        Some(toml::Value::Integer(i)) if i >= 1 && (i as u64) <= max as u64 => Ok(Some(i as usize)),
        Some(v) => Err(SettingsError::at(
            key,
            format!("must be a whole number in 1..={max} (got {v})"),
        )),
    }
}

/// Deserialise an algorithm's settings from the rest of its table, the failing key named (a
/// nested table written as an array, e.g. `sst = [1.0, 0.1]`, is refused, not read by
/// position).
pub fn deserialize_settings<T: DeserializeOwned>(table: &toml::Table) -> Result<T, SettingsError> {
    let value = ocp::problem::tables_only::TablesOnly(toml::Value::Table(table.clone()));
    serde_path_to_error::deserialize(value).map_err(|e| {
        let key = e.path().to_string();
        SettingsError {
            key: (key != ".").then_some(key),
            reason: e.inner().message().trim_end().to_string(),
        }
    })
}

/// A planner algorithm, registered by name: deserialises its settings and builds the
/// planner for any problem. Implement it for a planner of your own (see
/// `examples/custom_planner.rs` of the workspace root) and [`Registry::register`] it.
pub trait PlannerPlugin: Send + Sync + 'static {
    /// Its settings (the planner table less the keys of [`PlannerEntry`]).
    type Settings: DeserializeOwned;

    /// The `algorithm` name in problem files.
    fn algorithm(&self) -> &str;

    /// The planner for `problem` with `settings` (checked here: a bad value is an error
    /// naming its key). Build its [`Stepper`](crate::Stepper) here, once
    /// (`Stepper::new(problem)?`): its `step` integrates and checks the state box and the
    /// problem's obstacles as the shipped planners do, and [`crate::Counters::reject`]
    /// counts what it discards.
    fn build<const NX: usize, const NU: usize, S: System<NX, NU> + 'static>(
        &self,
        problem: &Problem<NX, NU, S>,
        settings: &Self::Settings,
    ) -> Result<Box<dyn DynPlanner<NX, NU>>, PlanError>;
}

/// A planner built for one of the problem types of [`AnyProblem`]; [`Self::downcast`] gives
/// it back with its dimensions.
pub struct BuiltPlanner(Box<dyn Any + Send + Sync>);

impl std::fmt::Debug for BuiltPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("BuiltPlanner")
    }
}

impl BuiltPlanner {
    /// The planner, if it was built for a problem of NX states and NU controls.
    pub fn downcast<const NX: usize, const NU: usize>(self) -> Option<Box<dyn DynPlanner<NX, NU>>> {
        self.0
            .downcast::<Box<dyn DynPlanner<NX, NU>>>()
            .ok()
            .map(|b| *b)
    }
}

/// What the registry keeps of a plugin: its name, and a builder over [`AnyProblem`].
trait ErasedPlugin: Send + Sync {
    fn algorithm(&self) -> &str;
    fn build_any(
        &self,
        problem: &AnyProblem,
        settings: &toml::Table,
    ) -> Result<BuiltPlanner, SettingsError>;
}

struct Erased<P>(P);

impl<P: PlannerPlugin> ErasedPlugin for Erased<P> {
    fn algorithm(&self) -> &str {
        self.0.algorithm()
    }

    fn build_any(
        &self,
        problem: &AnyProblem,
        settings: &toml::Table,
    ) -> Result<BuiltPlanner, SettingsError> {
        let settings: P::Settings = deserialize_settings(settings)?;
        with_problem!(problem, p => {
            let planner = self.0.build(p, &settings)?;
            Ok(BuiltPlanner(Box::new(planner)))
        })
    }
}

/// A shipped algorithm as a plugin.
struct Shipped(PlannerAlgorithm);

impl PlannerPlugin for Shipped {
    type Settings = PlannerSettings;

    fn algorithm(&self) -> &str {
        self.0.name()
    }

    fn build<const NX: usize, const NU: usize, S: System<NX, NU> + 'static>(
        &self,
        problem: &Problem<NX, NU, S>,
        settings: &PlannerSettings,
    ) -> Result<Box<dyn DynPlanner<NX, NU>>, PlanError> {
        Ok(Box::new(ShippedPlanner::new(self.0, problem, settings)?))
    }
}

/// Planner algorithms by name.
pub struct Registry {
    plugins: Vec<Box<dyn ErasedPlugin>>,
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.algorithms()).finish()
    }
}

impl Default for Registry {
    fn default() -> Self {
        Self::shipped()
    }
}

impl Registry {
    /// The shipped algorithms: `paper`, `ao-rrt`, `sst`, `krrt-star`, `kfmt-star`.
    pub fn shipped() -> Self {
        let mut r = Self {
            plugins: Vec::new(),
        };
        for a in PlannerAlgorithm::ALL {
            r.plugins.push(Box::new(Erased(Shipped(a))));
        }
        r
    }

    /// Add `plugin` under its algorithm name; an error if the name is taken.
    pub fn register<P: PlannerPlugin>(&mut self, plugin: P) -> Result<&mut Self, SettingsError> {
        let name = plugin.algorithm().to_string();
        if self.plugins.iter().any(|p| p.algorithm() == name) {
            return Err(SettingsError::at(
                "algorithm",
                format!("`{name}` is registered already"),
            ));
        }
        self.plugins.push(Box::new(Erased(plugin)));
        Ok(self)
    }

    /// The registered algorithm names, in order.
    pub fn algorithms(&self) -> Vec<&str> {
        self.plugins.iter().map(|p| p.algorithm()).collect()
    }

    /// Build the planner `entry` describes for `problem`.
    pub fn build(
        &self,
        entry: &PlannerEntry,
        problem: &AnyProblem,
    ) -> Result<BuiltPlanner, SettingsError> {
        let Some(plugin) = self
            .plugins
            .iter()
            .find(|p| p.algorithm() == entry.algorithm)
        else {
            return Err(SettingsError::at(
                "algorithm",
                format!(
                    "unknown algorithm `{}` (known: {})",
                    entry.algorithm,
                    self.algorithms().join(", ")
                ),
            ));
        };
        plugin.build_any(problem, &entry.settings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[test]
    fn entries_split_the_common_keys_from_the_settings() {
        let e = PlannerEntry::parse(
            &table("algorithm = \"sst\"\npolish = true\nmax_iter = 50\nstop_at_first = true\ngoal_bias = 0.1"),
            1000,
        )
        .unwrap();
        assert_eq!(e.algorithm, "sst");
        assert!(e.polish);
        assert_eq!(e.termination, Termination::iterations(50).stop_at_first());
        assert_eq!(e.settings, table("goal_bias = 0.1"));
        let e = PlannerEntry::parse(&table("algorithm = \"paper\""), 1000).unwrap();
        assert_eq!(e.termination, Termination::iterations(1000));
        assert!(!e.polish);
    }

    #[test]
    fn bad_tables_name_the_key() {
        let key = |text: &str| PlannerEntry::parse(&table(text), 10).unwrap_err().key;
        assert_eq!(key("polish = true"), Some("algorithm".into()));
        assert_eq!(key("algorithm = 3"), Some("algorithm".into()));
        assert_eq!(
            key("algorithm = \"paper\"\nmax_iter = 0"),
            Some("max_iter".into())
        );
        assert_eq!(
            key("algorithm = \"paper\"\nmax_iter = -5"),
            Some("max_iter".into())
        );
        assert_eq!(
            key("algorithm = \"paper\"\npolish = 1"),
            Some("polish".into())
        );
        assert_eq!(
            key("algorithm = \"paper\"\ntime_limit = 0"),
            Some("time_limit".into())
        );
        let e: SettingsError =
            deserialize_settings::<PlannerSettings>(&table("sst = { max_stepz = 3 }")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("sst.max_stepz"));
        assert!(e.reason.contains("unknown field"), "{}", e.reason);
        let e = deserialize_settings::<PlannerSettings>(&table("goal_bias = \"x\"")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("goal_bias"));
        // A nested table written as an array is refused, not read by position.
        for (text, key) in [
            ("sst = [1.0, 0.1]", "sst"),
            ("schedule = [0.1, 0.9]", "schedule"),
        ] {
            let e = deserialize_settings::<PlannerSettings>(&table(text)).unwrap_err();
            assert_eq!(e.key.as_deref(), Some(key));
            assert!(
                e.reason.contains("must be a table, not an array"),
                "{}",
                e.reason
            );
        }
    }

    #[test]
    fn names_are_unique_and_unknown_ones_are_refused() {
        let mut r = Registry::shipped();
        assert_eq!(
            r.algorithms(),
            ["paper", "ao-rrt", "sst", "krrt-star", "kfmt-star"]
        );
        assert!(r.register(Shipped(PlannerAlgorithm::Sst)).is_err());
        let entry = PlannerEntry::parse(&table("algorithm = \"rrt-star\""), 10).unwrap();
        let problem = AnyProblem::Oscillator(crate::steer::tests::problem(2.0));
        let e = r.build(&entry, &problem).unwrap_err();
        assert!(
            e.reason
                .contains("known: paper, ao-rrt, sst, krrt-star, kfmt-star"),
            "{e}"
        );
        let entry =
            PlannerEntry::parse(&table("algorithm = \"sst\"\ngoal_connection = 5"), 10).unwrap();
        let built = r.build(&entry, &problem).unwrap();
        assert!(built.downcast::<3, 1>().is_none());
        let entry = PlannerEntry::parse(&table("algorithm = \"sst\""), 10).unwrap();
        let planner = r
            .build(&entry, &problem)
            .unwrap()
            .downcast::<2, 1>()
            .unwrap();
        let x0 = nalgebra::Vector2::zeros();
        let result = planner.plan_dyn(&x0, 1, &entry.termination, &mut crate::NoObserver);
        assert_eq!(result.iterations, 10);
    }
}
