//! Observers: planners report what happens to an [`Observer`] and know nothing of logging.

use crate::result::{Solution, StopReason};
use crate::tree::Node;

/// Something that happened while planning.
#[derive(Debug, Clone, Copy)]
pub enum PlannerEvent<'a, const NX: usize, const NU: usize> {
    /// A node was added to the tree.
    NodeAdded {
        /// 1-based iteration.
        iteration: usize,
        /// Tree index of the new node.
        index: usize,
        /// The new node.
        node: &'a Node<NX, NU>,
        /// Its parent.
        parent: &'a Node<NX, NU>,
    },
    /// A cheaper path to the goal was found.
    SolutionImproved {
        /// 1-based iteration.
        iteration: usize,
        /// The new best path.
        solution: &'a Solution<NX, NU>,
    },
    /// Planning ended.
    Finished {
        /// Iterations executed.
        iterations: usize,
        /// Why it stopped.
        reason: StopReason,
    },
}

/// Receives planner events (argmin's `observe_iter`, OMPL's progress properties).
pub trait Observer<const NX: usize, const NU: usize> {
    /// Called for every event, in order.
    fn observe(&mut self, event: &PlannerEvent<'_, NX, NU>);
}

/// An observer that ignores everything (compiles away).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl<const NX: usize, const NU: usize> Observer<NX, NU> for NoObserver {
    #[inline(always)]
    fn observe(&mut self, _event: &PlannerEvent<'_, NX, NU>) {}
}

impl<const NX: usize, const NU: usize, O: Observer<NX, NU> + ?Sized> Observer<NX, NU> for &mut O {
    #[inline]
    fn observe(&mut self, event: &PlannerEvent<'_, NX, NU>) {
        (**self).observe(event);
    }
}

/// Both observers see every event, the first one first.
impl<const NX: usize, const NU: usize, A: Observer<NX, NU>, B: Observer<NX, NU>> Observer<NX, NU>
    for (A, B)
{
    #[inline]
    fn observe(&mut self, event: &PlannerEvent<'_, NX, NU>) {
        self.0.observe(event);
        self.1.observe(event);
    }
}
