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
//! # Running a shipped planner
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
//!
//! # Writing a planner
//!
//! A planner is a type that implements [`Planner`]: [`Planner::start`] makes the state of
//! one run (its `Search`: the tree and whatever indices it keeps), [`Planner::step`] does one
//! iteration and says whether it found a cheaper path into the goal ball, [`Planner::finish`]
//! hands back the tree. The [`Executor`] owns the loop, the termination, the seeded random
//! stream, the incumbent (first and best path, every improvement) and the observer. Take every
//! step through a [`Stepper`], built once: it integrates (x, s) over `dt` and applies the
//! problem's validity rule (state box, obstacles at the checked instants) exactly as the
//! shipped planners do. To run it through the comparison, implement [`PlannerPlugin`] (its
//! settings from a `[planners.NAME]` table) and [`Registry::register`] it: the workspace's
//! `examples/custom_planner.rs` does this end to end (the root crate's docs show it in full,
//! and the book's chapter *Adding a planner or a system* walks through it).
//!
//! A random-control RRT in full, run on the paper's problem; the test re-simulates the best
//! path's controls and gets its states and cost back bit for bit:
//!
//! ```
//! use nalgebra::SVector;
//! use ocp::{Problem, System};
//! use planners::rand::Rng;
//! use planners::{
//!     ChaCha8Rng, Counters, Executor, Iteration, KdTreeIndex, NearestIndex, NoObserver,
//!     Observer, Outcome, Planner, PlannerEvent, Solution, Step, Stepper, Termination, Tree,
//! };
//!
//! /// Nearest node to a uniform sample, one uniform random control, keep the child if valid.
//! struct RandomControlRrt<const NX: usize, const NU: usize, S: System<NX, NU>> {
//!     problem: Problem<NX, NU, S>,
//!     stepper: Stepper<NX, NU, S>,
//! }
//!
//! /// One run: the tree, a k-d tree over its states (both reserved up front), the rejections.
//! struct Search<const NX: usize, const NU: usize> {
//!     tree: Tree<NX, NU>,
//!     index: KdTreeIndex<NX>,
//!     counters: Counters,
//! }
//!
//! impl<const NX: usize, const NU: usize, S: System<NX, NU>> Planner<NX, NU>
//!     for RandomControlRrt<NX, NU, S>
//! {
//!     type Search = Search<NX, NU>;
//!
//!     fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Search<NX, NU> {
//!         let capacity = termination.node_capacity();
//!         let mut index = KdTreeIndex::with_capacity(capacity);
//!         index.insert(0, x0);
//!         let tree = Tree::with_root(*x0, capacity);
//!         Search { tree, index, counters: Counters::default() }
//!     }
//!
//!     fn tree(search: &Search<NX, NU>) -> &Tree<NX, NU> {
//!         &search.tree
//!     }
//!
//!     fn step<O: Observer<NX, NU> + ?Sized>(
//!         &self,
//!         search: &mut Search<NX, NU>,
//!         rng: &mut ChaCha8Rng,
//!         it: Iteration,
//!         observer: &mut O,
//!     ) -> Step {
//!         let p = &self.problem;
//!         let target = if rng.random::<f64>() < 0.05 { p.goal } else { p.state_box.sample(rng) };
//!         let near = search.index.nearest(&target);
//!         let parent = *search.tree.node(near);
//!         let u = p.control_box.sample(rng);
//!         let (x, s) = match self.stepper.step(&parent.x, parent.cost, &u) {
//!             Ok(child) => child,
//!             Err(why) => {
//!                 search.counters.reject(why); // out of the box, integration or collision
//!                 return Step::Continue;
//!             }
//!         };
//!         let new = search.tree.add_child(near, x, s, u);
//!         search.index.insert(new, &x);
//!         observer.observe(&PlannerEvent::NodeAdded {
//!             iteration: it.index,
//!             index: new,
//!             node: search.tree.node(new),
//!             parent: search.tree.node(near),
//!         });
//!         if p.goal_reached(&x) && s < it.best_cost {
//!             return Step::Improved { node: new, connected_steps: 0 };
//!         }
//!         Step::Continue
//!     }
//!
//!     fn finish(&self, search: Search<NX, NU>, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
//!         Outcome { tree: search.tree, best, counters: search.counters }
//!     }
//! }
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../problems/oscillator.toml");
//! let def = ocp::load_problem(std::path::Path::new(path)).unwrap();
//! let ocp::AnyProblem::Oscillator(problem) = &def.problem else { unreachable!() };
//! let planner = RandomControlRrt { problem: problem.clone(), stepper: Stepper::new(problem)? };
//! let termination = Termination::iterations(20_000);
//! let result = Executor::new(termination).run(&planner, &problem.x0, 7, &mut NoObserver);
//!
//! let best = result.best.as_ref().expect("a path into the goal ball");
//! assert!(problem.goal_reached(best.states.last().unwrap()));
//! assert_eq!((best.controls.len(), best.states.len()), (best.steps, best.steps + 1));
//! let (mut x, mut s) = (problem.x0, 0.0);
//! for (k, u) in best.controls.iter().enumerate() {
//!     (x, s) = planner.stepper.step(&x, s, u).expect("a valid step");
//!     assert_eq!((x, s), (best.states[k + 1], best.costs[k + 1]));
//! }
//! assert_eq!(s, best.cost);
//! // Costs of successive improvements strictly decrease; the last is the best path's.
//! assert!(result.history.windows(2).all(|w| w[1].cost < w[0].cost));
//! assert_eq!(result.history.last().unwrap().cost, best.cost);
//! # Ok::<(), planners::PlanError>(())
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
    AoRrtParams, NearRule, NearestKind, PlannerAlgorithm, PlannerSettings, RankingHeuristic,
    ScheduleSettings, SstParams, SteeringParams,
};
pub use shipped::ShippedPlanner;
pub use sst::SstPlanner;
pub use tree::{Node, Tree};

/// The random stream a [`Planner`] step draws from (re-exported so a planner written
/// elsewhere names the same types).
pub use rand;
pub use rand_chacha::ChaCha8Rng;
