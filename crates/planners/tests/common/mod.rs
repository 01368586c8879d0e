//! Shared helpers of the integration tests.
#![allow(dead_code)]

use std::path::Path;

use ocp::{IntegratorKind, Oscillator, Problem};
use planners::{Node, PlannerAlgorithm, PlannerEntry, PlannerSettings, Termination, Tree};

/// The paper's problem as `problems/oscillator.toml` states it, and the file's planner tables.
pub fn oscillator() -> (Problem<2, 1, Oscillator>, ocp::spec::ProblemFile) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let ocp::AnyProblem::Oscillator(p) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    (p, def.spec)
}

/// The paper's problem with another integrator.
pub fn oscillator_with(integrator: IntegratorKind) -> Problem<2, 1, Oscillator> {
    Problem {
        integrator,
        ..oscillator().0
    }
}

/// A `[planners.NAME]` table of the file, read as the comparison reads it: a shipped
/// algorithm, its settings and its termination.
#[derive(Debug, Clone, Copy)]
pub struct FileConfig {
    /// `algorithm`.
    pub algorithm: PlannerAlgorithm,
    /// The rest of the table less `polish` and the termination keys.
    pub settings: PlannerSettings,
    /// `max_iter` (default floor(t_max / dt)), `stop_at_first`, ...
    pub termination: Termination,
}

/// The file's `[planners.NAME]` configuration.
pub fn file_config(name: &str) -> FileConfig {
    let (p, spec) = oscillator();
    let entry = PlannerEntry::parse(&spec.planners[name], p.max_iter())
        .unwrap_or_else(|e| panic!("planners.{name}: {e}"));
    let settings = planners::registry::deserialize_settings(&entry.settings)
        .unwrap_or_else(|e| panic!("planners.{name}: {e}"));
    FileConfig {
        algorithm: PlannerAlgorithm::from_name(&entry.algorithm).expect("a shipped algorithm"),
        settings,
        termination: entry.termination,
    }
}

/// Whether two nodes are equal bit for bit (f64 `==` would equate 0.0 and -0.0).
pub fn node_bits_eq<const NX: usize, const NU: usize>(a: &Node<NX, NU>, b: &Node<NX, NU>) -> bool {
    a.x.iter()
        .zip(b.x.iter())
        .all(|(p, q)| p.to_bits() == q.to_bits())
        && a.cost.to_bits() == b.cost.to_bits()
        && a.control
            .iter()
            .zip(b.control.iter())
            .all(|(p, q)| p.to_bits() == q.to_bits())
        && a.parent == b.parent
        && a.depth == b.depth
}

/// Panics with the first differing node unless the trees are bitwise identical.
pub fn assert_trees_bitwise_equal<const NX: usize, const NU: usize>(
    a: &Tree<NX, NU>,
    b: &Tree<NX, NU>,
    what: &str,
) {
    assert_eq!(a.len(), b.len(), "{what}: tree sizes differ");
    for (i, (p, q)) in a.nodes().iter().zip(b.nodes()).enumerate() {
        assert!(
            node_bits_eq(p, q),
            "{what}: node {i} differs: {p:?} vs {q:?}"
        );
    }
}

/// Nodes whose state equals an earlier node's state exactly (ties for the nearest search).
pub fn exact_duplicates<const NX: usize, const NU: usize>(t: &Tree<NX, NU>) -> usize {
    let mut seen = std::collections::HashSet::new();
    t.nodes()
        .iter()
        .filter(|n| !seen.insert(n.x.iter().map(|v| (v + 0.0).to_bits()).collect::<Vec<_>>()))
        .count()
}

/// A start uniform in the state box and outside the goal ball.
pub fn random_start<R: rand::Rng>(
    p: &Problem<2, 1, Oscillator>,
    rng: &mut R,
) -> nalgebra::Vector2<f64> {
    loop {
        let x = p.state_box.sample(rng);
        if !p.goal_reached(&x) {
            return x;
        }
    }
}
