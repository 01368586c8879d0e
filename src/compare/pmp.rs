//! Which systems have a Pontryagin reference: the oscillator family has one; others do not.

use ocp::{
    CartPole, DampedOscillator, Duffing, ExpressionSystem, Oscillator, Pendulum, Problem, System,
    Unicycle, VanDerPol,
};
use reference::{PmpSolution, ReferenceError, Terminal};

/// A system for which the comparison can ask for a Pontryagin optimum.
pub trait PontryaginReference<const NX: usize, const NU: usize>: System<NX, NU> {
    /// The Pontryagin optimum over horizon `t`, or None when the system has no such reference.
    fn pontryagin(
        _problem: &Problem<NX, NU, Self>,
        _t: f64,
        _terminal: Terminal,
    ) -> Option<Result<PmpSolution, ReferenceError>> {
        None
    }
}

impl PontryaginReference<2, 1> for Oscillator {
    fn pontryagin(
        problem: &Problem<2, 1, Self>,
        t: f64,
        terminal: Terminal,
    ) -> Option<Result<PmpSolution, ReferenceError>> {
        Some(reference::solve_pmp(problem, t, terminal))
    }
}

// No Pontryagin reference (yet) for the other built-in systems: the default returns None.
// The damped oscillator is linear and could have one; `reference::solve_pmp` covers the
// undamped oscillator only.
impl PontryaginReference<2, 1> for DampedOscillator {}
impl PontryaginReference<2, 1> for VanDerPol {}
impl PontryaginReference<2, 1> for Pendulum {}
impl PontryaginReference<2, 1> for Duffing {}
impl PontryaginReference<3, 2> for Unicycle {}
impl PontryaginReference<4, 1> for CartPole {}
impl<const NX: usize, const NU: usize> PontryaginReference<NX, NU> for ExpressionSystem<NX, NU> {}
