//! A planner written outside the planners crate, measured by the same comparison as the
//! shipped ones: an RRT that tries `k` random controls from the nearest node and keeps the
//! child nearest the sample, with goal bias ("k-best RRT").
//!
//! It implements [`planners::Planner`] (one iteration) and [`planners::PlannerPlugin`]
//! (settings from the problem file, built for any system), is registered beside the shipped
//! algorithms, and runs on problems/oscillator.toml with a `[planners.k-best]` table added
//! to the file's experiments: the same report, CSVs, figures and recording, with its rows
//! beside `paper`'s.
//!
//! Its steps go through the framework's [`planners::Stepper`], built once in
//! `PlannerPlugin::build`: it integrates and rejects a child that leaves the state box or
//! whose checked states collide with the problem's obstacles, exactly as the shipped planners
//! do, and [`planners::Counters::reject`] counts why.
//!
//! ```text
//! cargo run --release --example custom_planner -- [--out DIR] [--trials N]
//! ```

use nalgebra::SVector;
use ocp::{Problem, System};
use planners::rand::Rng;
use planners::{
    ChaCha8Rng, Counters, DynPlanner, Iteration, KdTreeIndex, NearestIndex, Observer, Outcome,
    PlanError, Planner, PlannerEvent, PlannerPlugin, Registry, Solution, Step, Stepper,
    Termination, Tree,
};
use rrt_control::compare::{CompareOptions, compare, terminal_table};

// ANCHOR: settings
/// `[planners.NAME]` keys of `algorithm = "k-best-rrt"`.
#[derive(Debug, Clone, Copy, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct KBestSettings {
    /// Random controls tried per iteration.
    k: u32,
    /// Probability that the sample is the goal.
    #[serde(default)]
    goal_bias: f64,
}
// ANCHOR_END: settings

// ANCHOR: types
/// The planner for one problem.
struct KBestRrt<const NX: usize, const NU: usize, S: System<NX, NU>> {
    problem: Problem<NX, NU, S>,
    /// Integration, state box and obstacles: the framework's one validity rule.
    stepper: Stepper<NX, NU, S>,
    settings: KBestSettings,
}

/// One run: the tree, a k-d tree over its states, what was thrown away.
struct KBestSearch<const NX: usize, const NU: usize> {
    tree: Tree<NX, NU>,
    index: KdTreeIndex<NX>,
    counters: Counters,
}
// ANCHOR_END: types

// ANCHOR: planner
impl<const NX: usize, const NU: usize, S: System<NX, NU>> Planner<NX, NU> for KBestRrt<NX, NU, S> {
    type Search = KBestSearch<NX, NU>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        let mut index = KdTreeIndex::with_capacity(termination.node_capacity());
        index.insert(0, x0);
        KBestSearch {
            tree: Tree::with_root(*x0, termination.node_capacity()),
            index,
            counters: Counters::default(),
        }
    }

    fn tree(search: &Self::Search) -> &Tree<NX, NU> {
        &search.tree
    }

    fn step<O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut Self::Search,
        rng: &mut ChaCha8Rng,
        it: Iteration,
        observer: &mut O,
    ) -> Step {
        let p = &self.problem;
        let sample = if rng.random::<f64>() < self.settings.goal_bias {
            p.goal
        } else {
            p.state_box.sample(rng)
        };
        let near = search.index.nearest(&sample);
        let parent = *search.tree.node(near);
        let mut kept: Option<(f64, SVector<f64, NX>, f64, SVector<f64, NU>)> = None;
        for _ in 0..self.settings.k {
            let u = p.control_box.sample(rng);
            match self.stepper.step(&parent.x, parent.cost, &u) {
                Ok((x, s)) => {
                    let d = (x - sample).norm_squared();
                    if kept.is_none_or(|k| d < k.0) {
                        kept = Some((d, x, s, u));
                    }
                }
                // Out of the box, failed integration or a collision, each in its counter.
                Err(why) => search.counters.reject(why),
            }
        }
        let Some((_, x, s, u)) = kept else {
            return Step::Continue;
        };
        let new = search.tree.add_child(near, x, s, u);
        search.index.insert(new, &x);
        observer.observe(&PlannerEvent::NodeAdded {
            iteration: it.index,
            index: new,
            node: search.tree.node(new),
            parent: search.tree.node(near),
        });
        if p.goal_reached(&x) && s < it.best_cost {
            return Step::Improved {
                node: new,
                connected_steps: 0,
            };
        }
        Step::Continue
    }

    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        Outcome {
            tree: search.tree,
            best,
            counters: search.counters,
        }
    }
}
// ANCHOR_END: planner

// ANCHOR: plugin
/// The plugin: `algorithm = "k-best-rrt"` in a problem file.
struct KBestPlugin;

impl PlannerPlugin for KBestPlugin {
    type Settings = KBestSettings;

    fn algorithm(&self) -> &str {
        "k-best-rrt"
    }

    fn build<const NX: usize, const NU: usize, S: System<NX, NU> + 'static>(
        &self,
        problem: &Problem<NX, NU, S>,
        settings: &KBestSettings,
    ) -> Result<Box<dyn DynPlanner<NX, NU>>, PlanError> {
        if settings.k == 0 {
            return Err(PlanError::InvalidConfig {
                field: "k",
                reason: "must be at least 1 (got 0)".into(),
            });
        }
        if !(0.0..=1.0).contains(&settings.goal_bias) {
            return Err(PlanError::InvalidConfig {
                field: "goal_bias",
                reason: format!(
                    "must be a probability in [0, 1] (got {})",
                    settings.goal_bias
                ),
            });
        }
        Ok(Box::new(KBestRrt {
            problem: problem.clone(),
            stepper: Stepper::new(problem)?,
            settings: *settings,
        }))
    }
}
// ANCHOR_END: plugin

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let out = flag("--out").unwrap_or_else(|| "reports/custom_planner".into());
    let trials = flag("--trials").map(|t| t.parse()).transpose()?;

    // ANCHOR: register
    // Register the planner beside the shipped ones.
    let mut registry = Registry::shipped();
    registry.register(KBestPlugin)?;

    // problems/oscillator.toml, with the new planner in its experiments beside `paper`.
    let mut def = rrt_control::load("problems/oscillator.toml", &registry)?;
    let table = "algorithm = \"k-best-rrt\"\nk = 8\ngoal_bias = 0.05\nstop_at_first = true";
    def.spec.planners.insert("k-best".into(), table.parse()?);
    for name in ["single", "random_starts"] {
        if let Some(planners) = def
            .spec
            .experiments
            .get_mut(name)
            .and_then(|e| e.planners.as_mut())
        {
            planners.push("k-best".into());
        }
    }

    let mut options = CompareOptions::new(&out);
    options.trials = trials;
    options.command = "cargo run --release --example custom_planner".into();
    let outcome = compare(&def, &registry, &options)?;
    // ANCHOR_END: register
    print!("{}", terminal_table(&outcome.summary));
    println!("wrote {out}/ ({})", outcome.summary.files.join(", "));
    Ok(())
}
