//! Timeline names and entity paths: the recording's layout, in one place.
//!
//! Names given by callers (planner and solver names) become a single path part each, so a
//! name containing `/` or spaces cannot create or escape a sub-tree.

use rerun::{EntityPath, EntityPathPart};

/// Sequence timeline of the anytime curves over trials (`anytime/cost`, `anytime/ratio`): the
/// planners' 1-based iteration, up to the experiments' largest budget.
pub const ITERATION: &str = "iteration";
/// Sequence timeline of the showcase trees (the planner's 1-based iteration): tree growth,
/// best paths, best cost and gap. It ends where the longest showcase run ends, so a tree of
/// 100 iterations fills the scrubber instead of its first 1% beside anytime curves of 10^4.
pub const TREE_ITERATION: &str = "tree_iteration";
/// Duration timeline in seconds along a trajectory; carries controls.
pub const TIME: &str = "time";

/// Root of the 2-D phase plane.
pub const PHASE: &str = "phase";
/// The state box, as a rectangle.
pub const STATE_BOX: &str = "phase/state_box";
/// The goal ball, as a closed line strip.
pub const GOAL: &str = "phase/goal";
/// The start state, as a point.
pub const START: &str = "phase/start";
/// Parent of the obstacles drawn in the phase plane (`phase/obstacles/<name>`).
pub const OBSTACLES: &str = "phase/obstacles";
/// The reference solver name of the QP at the best horizon (`phase/reference/<it>`,
/// `control/<it>`): logged, but kept out of the main views, whose scale it would set (see
/// [`crate::blueprint::comparison_layout`]).
pub const BEST_HORIZON_REFERENCE: &str = "qp_best_horizon";
/// Root of all control series.
pub const CONTROL: &str = "control";
/// Root of the static 2-D plots of u(t) (see [`crate::control_plane`]).
pub const CONTROLS_PLANE: &str = "controls_plane";
/// Root of all best-cost series.
pub const COST: &str = "cost";
/// Root of all gap series.
pub const GAP: &str = "gap";
/// A Markdown summary of the comparison.
pub const SUMMARY: &str = "summary";
/// Root of the anytime curves (median and band over trials, per experiment and planner).
pub const ANYTIME: &str = "anytime";
/// Anytime kind (see [`anytime`]): best cost against iteration.
pub const ANYTIME_COST: &str = "cost";
/// Anytime kind (see [`anytime`]): ratio J / J*(N) against iteration.
pub const ANYTIME_RATIO: &str = "ratio";
/// Anytime kind (see [`anytime`]): best cost against wall time, on [`PLAN_TIME`].
pub const ANYTIME_COST_TIME: &str = "cost_time";
/// Timeline of the wall-time anytime curves (seconds since the start of a plan).
pub const PLAN_TIME: &str = "plan_time";

/// `anytime/<kind>`: the root of one kind of anytime curve, the origin of its view.
pub fn anytime_root(kind: &str) -> EntityPath {
    join(&[ANYTIME], kind)
}

fn join(prefix: &[&str], name: &str) -> EntityPath {
    let mut parts: Vec<EntityPathPart> = prefix.iter().map(|p| EntityPathPart::new(*p)).collect();
    parts.push(EntityPathPart::new(name));
    EntityPath::new(parts)
}

/// `anytime/<kind>/<experiment>/<planner>/<stat>`: one line of an anytime curve; `kind` is
/// [`ANYTIME_COST`], [`ANYTIME_RATIO`] (both on `iteration`) or [`ANYTIME_COST_TIME`] (on
/// `plan_time`), `stat` is `median`, `p2.5` or `p97.5`.
pub fn anytime(kind: &str, experiment: &str, planner: &str, stat: &str) -> EntityPath {
    join(&[ANYTIME, kind, experiment, planner], stat)
}

/// `phase/tree/<planner>`: parent of the planner's edge batches.
pub fn tree(planner: &str) -> EntityPath {
    join(&["phase", "tree"], planner)
}

/// `phase/tree/<planner>/<batch>`: one batch of edges, logged once (see [`crate::tree`]).
pub fn tree_batch(planner: &str, batch: usize) -> EntityPath {
    tree(planner).join(&EntityPath::new(vec![EntityPathPart::new(format!(
        "{batch:05}"
    ))]))
}

/// `phase/final_tree/<planner>`: the tree a planner that removes nodes (SST) hands back, shown
/// from its last iteration on, when its edge batches are cleared.
pub fn final_tree(planner: &str) -> EntityPath {
    join(&["phase", "final_tree"], planner)
}

/// `phase/best/<planner>`: the planner's best path so far.
pub fn best(planner: &str) -> EntityPath {
    join(&["phase", "best"], planner)
}

/// `phase/obstacles/<name>`: an obstacle of the phase plane (see [`crate::obstacles`]).
pub fn obstacle(name: &str) -> EntityPath {
    join(&["phase", "obstacles"], name)
}

/// `phase/checked/<planner>`: the checked states between the knots of the planner's best path.
pub fn checked(planner: &str) -> EntityPath {
    join(&["phase", "checked"], planner)
}

/// `phase/polished/<planner>`: the polished best path of a planner that polishes its result.
pub fn polished(planner: &str) -> EntityPath {
    join(&["phase", "polished"], planner)
}

/// The child of a planner's `control/<planner>`, `cost/<planner>` and `gap/<planner>` (and
/// their `controls_plane` strip) that holds its polished result.
pub const POLISHED: &str = "polished";

/// `<entity>/polished` (see [`POLISHED`]).
pub fn polished_child(entity: &EntityPath) -> EntityPath {
    entity.join(&EntityPath::new(vec![EntityPathPart::new(POLISHED)]))
}

/// `phase/reference/<solver>`: a reference solver's optimal trajectory.
pub fn reference(solver: &str) -> EntityPath {
    join(&["phase", "reference"], solver)
}

/// `control/<solver>`: u(t) of a solver (a planner's best path or a reference).
pub fn control(solver: &str) -> EntityPath {
    join(&[CONTROL], solver)
}

/// `control/<solver>/u<k>`: component k of a multi-input control.
pub fn control_component(solver: &str, k: usize) -> EntityPath {
    control(solver).join(&EntityPath::new(vec![EntityPathPart::new(format!("u{k}"))]))
}

/// `controls_plane/<solver>`: u(t) of a solver as a static line strip, t horizontal.
pub fn controls_plane(solver: &str) -> EntityPath {
    join(&[CONTROLS_PLANE], solver)
}

/// `controls_plane/<solver>/u<k>`: component k of a multi-input control, as a line strip.
pub fn controls_plane_component(solver: &str, k: usize) -> EntityPath {
    controls_plane(solver).join(&EntityPath::new(vec![EntityPathPart::new(format!("u{k}"))]))
}

/// `cost/<planner>`: best cost over iterations.
pub fn cost(planner: &str) -> EntityPath {
    join(&[COST], planner)
}

/// `gap/<planner>`: gap to the reference over iterations.
pub fn gap(planner: &str) -> EntityPath {
    join(&[GAP], planner)
}

/// The child of a `cost/<planner>` or `gap/<planner>` series that marks each improvement
/// with a point (a series of one sample draws no line).
pub const IMPROVEMENTS: &str = "improvements";

/// `<series>/improvements`: the markers of `series` (see [`IMPROVEMENTS`]).
pub fn improvements(series: &EntityPath) -> EntityPath {
    series.join(&EntityPath::new(vec![EntityPathPart::new(IMPROVEMENTS)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_single_parts() {
        assert_eq!(tree("paper").to_string(), "/phase/tree/paper");
        assert_eq!(
            tree_batch("paper", 3).to_string(),
            "/phase/tree/paper/00003"
        );
        assert_eq!(control("qp").to_string(), "/control/qp");
        assert_eq!(
            improvements(&cost("paper")).to_string(),
            "/cost/paper/improvements"
        );
        assert_eq!(
            controls_plane_component("qp", 1).to_string(),
            "/controls_plane/qp/u1"
        );
        assert_eq!(obstacle("wall").to_string(), "/phase/obstacles/wall");
        assert_eq!(checked("sst").to_string(), "/phase/checked/sst");
        // A slash in a name stays inside one part instead of adding a level.
        assert_eq!(best("a/b").len(), 3);
    }
}
