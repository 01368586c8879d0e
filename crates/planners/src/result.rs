//! What a planning run returns.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::tree::Tree;

/// Why planning stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// A first solution was found and the config says `stop_at_first`.
    FirstSolution,
    /// The iteration budget `max_iter` was used up.
    MaxIterations,
    /// The tree reached the configured `max_nodes`.
    MaxNodes,
    /// The wall-clock `time_limit` ran out.
    TimeLimit,
    /// Nothing was left to extend.
    Exhausted,
    /// A deadline set from outside the run (a command's `--time-limit`) passed: the run is
    /// unfinished (or, with 0 iterations, was never started).
    Deadline,
}

/// A path from the root into the goal ball, with the controls that drive it.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution<const NX: usize, const NU: usize> {
    /// Tree index of the path's last node.
    pub node: usize,
    /// States x_0 .. x_N (N + 1 entries).
    pub states: Vec<SVector<f64, NX>>,
    /// Accumulated costs s_0 .. s_N (s_0 = 0).
    pub costs: Vec<f64>,
    /// Controls u_0 .. u_{N-1}, each held for one dt.
    pub controls: Vec<SVector<f64, NU>>,
    /// J = s_N.
    pub cost: f64,
    /// N, the number of steps.
    pub steps: usize,
    /// 1-based iteration at which it was found.
    pub iteration: usize,
}

impl<const NX: usize, const NU: usize> Solution<NX, NU> {
    /// The path from the root to node `node` of `tree`, found at `iteration`.
    ///
    /// # Panics
    /// If `node` is not an index of `tree`.
    pub fn from_tree(tree: &Tree<NX, NU>, node: usize, iteration: usize) -> Self {
        let path = tree.path_to(node);
        let nodes = path.iter().map(|&i| tree.node(i));
        let states = nodes.clone().map(|n| n.x).collect();
        let costs = nodes.clone().map(|n| n.cost).collect();
        let controls = nodes.skip(1).map(|n| n.control).collect();
        Self {
            node,
            states,
            costs,
            controls,
            cost: tree.node(node).cost,
            steps: path.len() - 1,
            iteration,
        }
    }

    /// Duration N dt of the path.
    pub fn duration(&self, dt: f64) -> f64 {
        self.steps as f64 * dt
    }
}

/// Summary of the first solution found (kept even when later ones improve on it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FirstSolution {
    /// 1-based iteration at which it was found.
    pub iteration: usize,
    /// Its cost J.
    pub cost: f64,
    /// Its number of steps.
    pub steps: usize,
}

/// One improvement of the best cost: the anytime curve of a run is the list of these.
///
/// Equality ignores `seconds`: two runs with the same seed find the same improvements at the
/// same iterations, but never at the same wall time.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Improvement {
    /// 1-based iteration at which the cheaper path was found.
    pub iteration: usize,
    /// Wall time since the start of the run (s).
    pub seconds: f64,
    /// The new best cost J.
    pub cost: f64,
    /// Steps N of the new best path.
    pub steps: usize,
    /// How many of its last steps are a goal connection (the exact minimum-energy steering
    /// into the ball, not random controls); 0 without `goal_connection`.
    pub connected_steps: usize,
}

impl PartialEq for Improvement {
    fn eq(&self, other: &Self) -> bool {
        self.iteration == other.iteration
            && self.cost == other.cost
            && self.steps == other.steps
            && self.connected_steps == other.connected_steps
    }
}

/// The best path so far, the first one, and every improvement: what each planner's loop
/// keeps about its solutions, updated in one place.
#[derive(Debug)]
pub(crate) struct Incumbent<const NX: usize, const NU: usize> {
    best: Option<Solution<NX, NU>>,
    first: Option<FirstSolution>,
    history: Vec<Improvement>,
    started: std::time::Instant,
}

impl<const NX: usize, const NU: usize> Incumbent<NX, NU> {
    /// No solution yet; wall times count from now.
    pub(crate) fn new() -> Self {
        Self {
            best: None,
            first: None,
            history: Vec::new(),
            started: std::time::Instant::now(),
        }
    }

    /// The path to tree node `node` becomes the best (found at `iteration`; its last
    /// `connected_steps` steps a goal connection): record it as the first if it is, add it
    /// to the history and tell the observer.
    pub(crate) fn improve<O: crate::observer::Observer<NX, NU> + ?Sized>(
        &mut self,
        tree: &Tree<NX, NU>,
        node: usize,
        connected_steps: usize,
        iteration: usize,
        observer: &mut O,
    ) {
        let solution = Solution::from_tree(tree, node, iteration);
        self.first.get_or_insert(FirstSolution {
            iteration,
            cost: solution.cost,
            steps: solution.steps,
        });
        self.history.push(Improvement {
            iteration,
            seconds: self.started.elapsed().as_secs_f64(),
            cost: solution.cost,
            steps: solution.steps,
            connected_steps,
        });
        observer.observe(&crate::observer::PlannerEvent::SolutionImproved {
            iteration,
            solution: &solution,
        });
        self.best = Some(solution);
    }

    /// The best cost so far (+inf before the first solution).
    #[inline]
    pub(crate) fn best_cost(&self) -> f64 {
        self.best.as_ref().map_or(f64::INFINITY, |b| b.cost)
    }

    /// Wall time since the run started.
    pub(crate) fn elapsed(&self) -> std::time::Duration {
        self.started.elapsed()
    }

    /// The best path, the first solution and the history.
    pub(crate) fn into_parts(
        self,
    ) -> (
        Option<Solution<NX, NU>>,
        Option<FirstSolution>,
        Vec<Improvement>,
    ) {
        (self.best, self.first, self.history)
    }
}

/// The outcome of one planning run.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult<const NX: usize, const NU: usize> {
    /// The whole tree.
    pub tree: Tree<NX, NU>,
    /// The cheapest path into the goal ball, if any.
    pub best: Option<Solution<NX, NU>>,
    /// The first path found, if any.
    pub first: Option<FirstSolution>,
    /// Every improvement of the best cost, in order (costs strictly decrease).
    pub history: Vec<Improvement>,
    /// Iterations executed.
    pub iterations: usize,
    /// Children discarded because x left the state box.
    pub rejected_out_of_bounds: usize,
    /// Children discarded because the integration failed.
    pub rejected_integration: usize,
    /// Children discarded because a checked state of a step collides with an obstacle (0
    /// without obstacles): every colliding candidate of a best-of-k extension and every
    /// colliding goal connection counts (the two counters above count extensions all of
    /// whose candidates failed, by the last failure that was not a collision).
    pub rejected_collision: usize,
    /// Children discarded and nodes taken out of the search because they cannot lead to a
    /// better path: branch and bound against the best cost (`ao-rrt`, `sst`), SST's witness
    /// dominance and its removal of dominated leaves, a fixed horizon's last step outside the
    /// goal ball. 0 for the paper's planner at its defaults.
    pub pruned: usize,
    /// Why planning stopped.
    pub stop_reason: StopReason,
}

impl<const NX: usize, const NU: usize> PlanResult<NX, NU> {
    /// A run that never started: the root at `x0` alone, no iteration, stopped by `reason`.
    pub fn not_started(x0: SVector<f64, NX>, reason: StopReason) -> Self {
        Self {
            tree: Tree::with_root(x0, 1),
            best: None,
            first: None,
            history: Vec::new(),
            iterations: 0,
            rejected_out_of_bounds: 0,
            rejected_integration: 0,
            rejected_collision: 0,
            pruned: 0,
            stop_reason: reason,
        }
    }

    /// Whether a path to the goal was found.
    pub fn solved(&self) -> bool {
        self.best.is_some()
    }

    /// The last improvement found at or before iteration `iteration` (`None` before the
    /// first solution), read from [`Self::history`].
    pub fn best_at(&self, iteration: usize) -> Option<Improvement> {
        let k = self.history.partition_point(|h| h.iteration <= iteration);
        k.checked_sub(1).map(|k| self.history[k])
    }

    /// Cost of the best path (+inf without one).
    pub fn best_cost(&self) -> f64 {
        self.best.as_ref().map_or(f64::INFINITY, |s| s.cost)
    }
}
