//! How much memory a run's tree may take, estimated before the run (so a command can refuse
//! a budget that would exhaust the machine instead of aborting half-way).
//!
//! The estimate is an upper bound per node, measured against a counting allocator in
//! `tests/footprint.rs`: the node itself, its point in the nearest-neighbour index (the
//! k-d tree's leaf entry and its share of the bounding boxes), the search planners' status
//! and bookkeeping, all doubled for the amortised growth of the vectors (a vector's capacity
//! is at most twice its length).

use crate::executor::Termination;
use crate::tree::Node;

/// Upper estimate of the bytes one tree node costs, with `NX` states and `NU` controls.
pub fn bytes_per_node<const NX: usize, const NU: usize>() -> u64 {
    let node = std::mem::size_of::<Node<NX, NU>>();
    // The metric point (states, cost, time) as the index stores it, its id, and a share of
    // the bounding boxes (two corners) of the leaf and the stems above it.
    let dim = NX + 2;
    let index = 8 * dim + 4 + 2 * 8 * dim;
    // Status, witness or child links of the search planners.
    let bookkeeping = 16;
    2 * (node + index + bookkeeping) as u64
}

/// The most nodes a run under `termination` can grow: the root and one per iteration, or
/// `max_nodes` when that is smaller. (A goal connection adds its chain of nodes at once, at
/// most a few hundred per solution, which the doubling slack of [`bytes_per_node`] covers.)
pub fn node_bound(termination: &Termination) -> u64 {
    let by_iterations = termination.max_iter as u64 + 1;
    termination
        .max_nodes
        .map_or(by_iterations, |m| by_iterations.min(m as u64))
}

/// Upper estimate of the bytes of one run's tree under `termination`.
pub fn tree_bytes<const NX: usize, const NU: usize>(termination: &Termination) -> u64 {
    node_bound(termination).saturating_mul(bytes_per_node::<NX, NU>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_takes_the_smaller_limit() {
        let t = Termination::iterations(1000);
        assert_eq!(node_bound(&t), 1001);
        assert_eq!(node_bound(&t.with_max_nodes(10)), 10);
        assert_eq!(
            node_bound(&Termination::iterations(5).with_max_nodes(10)),
            6
        );
        // A 2-state, 1-control node is 48 bytes; the estimate is well above it.
        assert!(bytes_per_node::<2, 1>() > 2 * 48);
        assert_eq!(tree_bytes::<2, 1>(&t), 1001 * bytes_per_node::<2, 1>());
    }
}
