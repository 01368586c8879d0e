//! Which Pontryagin reference a system has, for generic callers (the comparison pipeline, the
//! `reference` command): every system gets one from the blanket implementation of
//! [`PontryaginReference`], so a system's own file never mentions it.
//!
//! - the oscillator family ([`ocp::Oscillator`]): the closed form, with shooting when a bound
//!   is active ([`crate::solve_pmp`]);
//! - any other linear system (a built-in such as the damped oscillator, or an expression
//!   system found linear): the general Gramian solution ([`crate::solve_linear_pmp`]);
//! - a nonlinear system: none (`None`).

use std::any::Any;

use ocp::{Oscillator, Problem, System};

use crate::error::ReferenceError;
use crate::pontryagin::PmpSolution;
use crate::terminal::Terminal;

/// A system for which the comparison can ask for a Pontryagin optimum.
pub trait PontryaginReference<const NX: usize, const NU: usize>: System<NX, NU> {
    /// The Pontryagin optimum over horizon `t`, or None when the system has no such reference.
    fn pontryagin(
        problem: &Problem<NX, NU, Self>,
        t: f64,
        terminal: Terminal,
    ) -> Option<Result<PmpSolution<NX, NU>, ReferenceError>>;
}

impl<const NX: usize, const NU: usize, S: System<NX, NU> + 'static> PontryaginReference<NX, NU>
    for S
{
    fn pontryagin(
        problem: &Problem<NX, NU, S>,
        t: f64,
        terminal: Terminal,
    ) -> Option<Result<PmpSolution<NX, NU>, ReferenceError>> {
        // The oscillator keeps its closed form and bounded case: picked by type (Rust has no
        // specialisation), and its PmpSolution<2, 1> is this function's type when S is it.
        if let Some(oscillator) = (problem as &dyn Any).downcast_ref::<Problem<2, 1, Oscillator>>()
        {
            let solved: Box<dyn Any> = Box::new(crate::solve_pmp(oscillator, t, terminal));
            return solved
                .downcast::<Result<PmpSolution<NX, NU>, ReferenceError>>()
                .ok()
                .map(|b| *b);
        }
        problem
            .system
            .linear_form()
            .map(|_| crate::solve_linear_pmp(problem, t, terminal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pontryagin::PmpMethod;
    use nalgebra::{Vector1, Vector2};
    use ocp::{BoxBounds, DampedOscillator, IntegratorKind, Pendulum, RunningCost};

    fn problem<S: System<2, 1>>(system: S) -> Problem<2, 1, S> {
        Problem {
            system,
            cost: RunningCost::control_energy(),
            x0: Vector2::zeros(),
            goal: Vector2::new(1.0, 1.0),
            goal_tol: 0.1,
            state_box: BoxBounds::new(Vector2::repeat(-10.0), Vector2::repeat(10.0)),
            control_box: BoxBounds::new(Vector1::new(-3.0), Vector1::new(3.0)),
            dt: 0.1,
            t_max: 100.0,
            integrator: IntegratorKind::Exact,
            obstacles: Default::default(),
        }
    }

    #[test]
    fn each_kind_of_system_gets_its_reference() {
        let osc = Oscillator::pontryagin(&problem(Oscillator { omega: 1.0 }), 1.8, Terminal::Exact);
        assert_eq!(osc.unwrap().unwrap().method, PmpMethod::ClosedForm);
        let damped = DampedOscillator {
            omega: 1.0,
            zeta: 0.1,
        };
        let lin = DampedOscillator::pontryagin(&problem(damped), 1.8, Terminal::Exact);
        assert_eq!(lin.unwrap().unwrap().method, PmpMethod::Gramian);
        let pendulum = Pendulum {
            g: 9.81,
            l: 1.0,
            b: 0.0,
        };
        assert!(Pendulum::pontryagin(&problem(pendulum), 1.8, Terminal::Exact).is_none());
    }
}
