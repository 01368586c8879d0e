//! The sampled-control RRT of Dmitrieva & Abbasov (Algorithm 1) and the pieces later
//! variants reuse.
//!
//! - [`sampler`]: the mixed continuous/integer control distribution and the schedule of its
//!   probability p;
//! - [`tree`]: nodes (x, s, u, parent) in insertion order;
//! - [`nearest`]: the paper's linear scan and a k-d tree, answering identically;
//! - [`observer`]: events a planner emits (it knows nothing of logging);
//! - [`config`], [`result`], [`seed`]: settings, outcomes, per-trial seeds;
//! - [`paper`]: Algorithm 1 itself;
//! - [`planner`]: AO-RRT and SST, and [`Planner`], any planner by its algorithm;
//! - [`search`]: their loop (also the paper's with goal bias, best of k controls or a fixed
//!   horizon), with the incumbent-horizon heuristic of `ao-rrt` and the goal connection
//!   (`steer`, linear systems); [`kd`]: its k-d tree in (x, t, c) space.
//!
//! ```no_run
//! # use std::path::Path;
//! let def = ocp::load_problem(Path::new("problems/oscillator.toml")).unwrap();
//! let ocp::AnyProblem::Oscillator(problem) = &def.problem else {
//!     panic!("not an oscillator problem")
//! };
//! let config = planners::PlannerConfig::from_spec(&def.spec.planners["paper"], problem.max_iter());
//! let result = planners::plan(problem, &config, 42, &mut planners::NoObserver).unwrap();
//! if let Some(best) = &result.best {
//!     println!("J = {:.3} in {} steps", best.cost, best.steps);
//! }
//! ```

pub mod config;
pub mod error;
pub mod kd;
pub mod nearest;
pub mod observer;
pub mod paper;
pub mod planner;
pub mod result;
pub mod sampler;
pub mod search;
pub mod seed;
pub(crate) mod steer;
pub mod tree;

pub use config::{AoRrtParams, PlannerConfig, SstParams};
pub use error::PlanError;
pub use nearest::{KdTreeIndex, LinearScan, NearestIndex};
pub use observer::{NoObserver, Observer, PlannerEvent};
pub use ocp::spec::RankingHeuristic;
pub use paper::PaperPlanner;
pub use planner::{AoRrtPlanner, Planner, SstPlanner};
pub use result::{FirstSolution, Improvement, PlanResult, Solution, StopReason};
pub use sampler::{DrawKind, MixedControlSampler, ProbSchedule};
pub use seed::trial_seed;
pub use tree::{Node, Tree};

use ocp::{Problem, System};

/// Plan `problem` once with `config` from its start `x0`, seeded with `seed`.
///
/// Validates `config` and builds the planner `config.algorithm` names each call; to plan
/// many trials, build a [`Planner`] once and call [`Planner::plan`] or [`Planner::plan_from`].
pub fn plan<const NX: usize, const NU: usize, S: System<NX, NU>, O: Observer<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    config: &PlannerConfig,
    seed: u64,
    observer: &mut O,
) -> Result<PlanResult<NX, NU>, PlanError> {
    Ok(Planner::new(problem, config)?.plan(seed, observer))
}
