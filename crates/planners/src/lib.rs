//! The sampled-control RRT of Dmitrieva & Abbasov (Algorithm 1), AO-RRT, SST and, for linear
//! systems, kinodynamic RRT* and FMT* on exact steering, behind one [`Planner`] trait and one
//! [`Executor`].
//!
//! - [`planner`]: the [`Planner`] trait (one iteration: sample, select, extend, admit) and
//!   [`DynPlanner`], any planner behind a pointer;
//! - [`executor`]: the one loop: termination ([`Termination`]: iterations, nodes, first
//!   solution, wall time), the random stream, the incumbent, the observer;
//! - one file per algorithm: [`paper`] (Algorithm 1), [`ao_rrt`], [`sst`], sharing
//!   `search` (the search state and the pieces of an iteration), `bounds` (cost-to-go
//!   lower bounds of linear systems), the goal connection (`steer`) and the indices
//!   ([`kd`], [`nearest`]);
//! - [`krrt_star`] and [`kfmt_star`]: kinodynamic RRT* and FMT* for linear systems on the
//!   exact steering of [`steering`] (the least-energy ZOH transfer between two states),
//!   sharing `kino` (the graph of rewirable vertices and the run's tree);
//! - [`settings`]: the one settings type of the shipped planners, deserialised from a problem
//!   file's `[planners.NAME]` table and validated once;
//! - [`registry`]: planners by algorithm name, the shipped ones and a researcher's own
//!   ([`PlannerPlugin`]);
//! - [`sampler`], [`tree`], [`observer`], [`result`], [`seed`].
//!
//! ```no_run
//! # use std::path::Path;
//! use planners::{NoObserver, PaperPlanner, PlannerSettings, Termination};
//! let def = ocp::load_problem(Path::new("problems/oscillator.toml")).unwrap();
//! let ocp::AnyProblem::Oscillator(problem) = &def.problem else {
//!     panic!("not an oscillator problem")
//! };
//! let planner = PaperPlanner::new(problem, &PlannerSettings::default()).unwrap();
//! let termination = Termination::iterations(problem.max_iter()).stop_at_first();
//! let result = planner.plan(42, &termination, &mut NoObserver);
//! if let Some(best) = &result.best {
//!     println!("J = {:.3} in {} steps", best.cost, best.steps);
//! }
//! ```

#![warn(missing_docs)]

pub mod ao_rrt;
pub(crate) mod bounds;
pub mod error;
pub mod executor;
pub mod footprint;
mod index;
pub mod kd;
pub mod kfmt_star;
pub(crate) mod kino;
pub mod krrt_star;
pub mod nearest;
pub mod observer;
pub mod paper;
pub mod planner;
pub mod registry;
pub mod result;
pub mod sampler;
pub(crate) mod search;
pub use search::MAX_METRIC_DIM;
pub mod seed;
pub mod settings;
pub mod shipped;
pub mod sst;
pub(crate) mod steer;
pub mod steering;
pub mod tree;

pub use ao_rrt::AoRrtPlanner;
pub use error::PlanError;
pub use executor::{Executor, Iteration, Termination};
pub use kfmt_star::KfmtStarPlanner;
pub use krrt_star::KrrtStarPlanner;
pub use nearest::{KdTreeIndex, LinearScan, NearestIndex};
pub use observer::{NoObserver, Observer, PlannerEvent};
pub use paper::PaperPlanner;
pub use planner::{Counters, DynPlanner, Outcome, Planner, Rejection, Step, Stepper};
pub use registry::{BuiltPlanner, PlannerEntry, PlannerPlugin, Registry, SettingsError};
pub use result::{FirstSolution, Improvement, PlanResult, Solution, StopReason};
pub use sampler::{DrawKind, MixedControlSampler, ProbSchedule};
pub use seed::trial_seed;
pub use settings::{
    AoRrtParams, NearestKind, PlannerAlgorithm, PlannerSettings, RankingHeuristic,
    ScheduleSettings, SstParams, SteeringParams,
};
pub use shipped::ShippedPlanner;
pub use sst::SstPlanner;
pub use tree::{Node, Tree};

/// The random stream a [`Planner`] step draws from (re-exported so a planner written
/// elsewhere names the same types).
pub use rand;
pub use rand_chacha::ChaCha8Rng;
