//! The TOML problem file, as written by users (see `problems/oscillator.toml`).
//!
//! Every table denies unknown keys. [`crate::load_problem`] turns a [`ProblemFile`] into a
//! validated, typed problem.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::integrator::IntegratorKind;

mod experiment;

pub use experiment::{
    CheckMetric, CheckSpec, ExperimentSpec, PaperFigures, PeerFigures, StartsSpec,
};

/// A whole problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// Short name (defaults to the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// One-line description.
    #[serde(default)]
    pub description: Option<String>,
    /// Assumptions the file makes where its source is silent: key -> why.
    #[serde(default)]
    pub assumptions: BTreeMap<String, String>,
    /// The dynamical system and its parameters.
    pub system: SystemSpec,
    /// Start, goal, bounds, time step and horizon.
    pub problem: ProblemSection,
    /// The one-step integrator.
    #[serde(default)]
    pub integrator: IntegratorKind,
    /// Planner tables by name, as written: the planners crate reads them (its registry
    /// splits off `algorithm`, `polish` and the termination keys, and each algorithm
    /// deserialises and validates its own settings).
    #[serde(default)]
    pub planners: BTreeMap<String, toml::Table>,
    /// Experiment configurations by name.
    #[serde(default)]
    pub experiments: BTreeMap<String, ExperimentSpec>,
    /// Gap checks that `compare --check` enforces.
    #[serde(default)]
    pub checks: Vec<CheckSpec>,
    /// What the plots and the recording show.
    #[serde(default)]
    pub plot: Option<PlotSpec>,
    /// The `[[obstacles]]`: open sets of the state space the paths must avoid. Left out of
    /// the serialised file when empty, so reports of obstacle-free problems do not change.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// The `[collision]` table: how densely each step is checked against the obstacles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<CollisionSpec>,
}

/// One `[[obstacles]]` entry: exactly one shape (a box by `min`/`max`, a disc by
/// `center`/`radius`, a convex polygon by `vertices`) in the plane of two states.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Label for reports and the viewer (default `obstacle<k>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The two states (names or 0-based indices) it lives in (default the first two).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<Vec<AxisRef>>,
    /// A box's lower corner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Vec<f64>>,
    /// A box's upper corner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Vec<f64>>,
    /// A disc's centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<Vec<f64>>,
    /// A disc's radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A convex polygon's points (the obstacle is their hull).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<Vec<f64>>>,
}

/// A state named by its name or its 0-based index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AxisRef {
    /// A state name.
    Name(String),
    /// A 0-based state index.
    Index(i64),
}

/// The `[collision]` table.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSpec {
    /// Each step is checked at t_k + j dt / m, j = 1..m (default
    /// [`crate::obstacles::DEFAULT_CHECKS_PER_STEP`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checks_per_step: Option<u32>,
    /// Among obstacles, the best horizon is searched over N <= this many steps (a branch and
    /// bound per N; with the energy cost alone the best horizon is the longest, where none
    /// closes). Absent: no best-horizon reference among obstacles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_horizon_max_steps: Option<u32>,
}

/// The `[plot]` table.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// The two state coordinates, by state name, of the phase plane and the Rerun recording
    /// (default: the first two). Validated into [`crate::ProblemDefinition::plane`].
    #[serde(default)]
    pub plane: Option<Vec<String>>,
    /// Units of the state coordinates by state name (e.g. `{ x = "m", v = "m/s" }`), shown
    /// after the names on the figures' axes. States left out are shown without a unit.
    #[serde(default)]
    pub units: Option<BTreeMap<String, String>>,
    /// Units of the controls, one per control in order (e.g. `["N"]`).
    #[serde(default)]
    pub control_units: Option<Vec<String>>,
}

macro_rules! define_system_spec {
    ([] $($ty:ident $spec:ident $module:ident $nx:literal $nu:literal,)*) => {
        /// The `[system]` table: `kind` and the system's parameters (a built-in system's
        /// table is defined in its file, `crate::systems::<module>`).
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
        pub enum SystemSpec {
            $(
                #[doc = concat!(
                    "The built-in [`", stringify!($ty), "`](crate::systems::", stringify!($ty), ")."
                )]
                $ty(crate::systems::$spec),
            )*
            /// Dynamics written in the file: one expression per state (see [`crate::expression`]).
            Expression {
                /// State names, in order.
                states: Vec<String>,
                /// Control names, in order.
                controls: Vec<String>,
                /// Named constants the expressions use.
                #[serde(default)]
                parameters: BTreeMap<String, f64>,
                /// The time derivative of each state, in the order of `states`.
                dynamics: Vec<String>,
                /// State names that are angles (plots wrap them to (-pi, pi]).
                #[serde(default)]
                angles: Vec<String>,
            },
        }
    };
}
crate::builtin_systems!([define_system_spec]);

/// The `[problem]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSection {
    /// Start state.
    pub x0: Vec<f64>,
    /// Goal state.
    pub goal: Vec<f64>,
    /// Radius of the goal ball (Euclidean, on x).
    pub goal_tol: f64,
    /// Lower corner of the state box.
    pub state_min: Vec<f64>,
    /// Upper corner of the state box.
    pub state_max: Vec<f64>,
    /// Lower control bounds.
    pub u_min: Vec<f64>,
    /// Upper control bounds.
    pub u_max: Vec<f64>,
    /// Integration step (s).
    pub dt: f64,
    /// Time budget T_max (s); the paper's planner runs floor(t_max / dt) iterations.
    pub t_max: f64,
    /// Weights r of the control-energy cost 1/2 Σ r_i u_i^2 (default all 1).
    #[serde(default)]
    pub cost_weights: Option<Vec<f64>>,
    /// Weight rho >= 0 of time in the cost J = ∫ (rho + 1/2 Σ r_i u_i^2) dt (default 0: energy
    /// only). Left out of the serialised file when absent, so reports of energy-only problems
    /// do not change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_weight: Option<f64>,
}
