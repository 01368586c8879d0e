//! The optimal-control problem model of rrt-control.
//!
//! A problem is a [`System`] (dynamics with compile-time state and control dimensions),
//! a [`RunningCost`], a state box, control bounds, a start, a goal ball, a time step and a
//! horizon. [`Propagator`] integrates the cost-augmented state z = (x, s) over one `dt` with
//! the control held constant. Problems are read from TOML ([`spec`]) and validated into a
//! typed [`Problem`] ([`load_problem`]); every error names the file, the key and the reason.
//!
//! Built-in systems ([`systems`]): the paper's [`Oscillator`], the [`DampedOscillator`] (both
//! linear), [`VanDerPol`], [`Pendulum`], [`Duffing`], the kinematic [`Unicycle`] (3 states,
//! 2 controls) and the frictionless [`CartPole`] (4 states). Each gives analytic Jacobians and
//! marks its angle coordinates ([`System::angle_coordinates`]), which plots wrap with
//! [`wrap_angle`]. A file may instead write its own dynamics (`kind = "expression"`, see
//! [`expression`]): an [`ExpressionSystem`], linear (with the same [`LinearForm`] as a
//! built-in linear system) when every Jacobian entry is a constant. A validated file resolves
//! to an [`AnyProblem`]; [`with_problem!`] runs generic code on whichever system it holds.

#![warn(missing_docs)]

pub mod bounds;
pub mod collision;
pub mod cost;
pub mod error;
pub mod expression;
pub mod integrator;
pub mod limits;
pub mod obstacles;
pub mod problem;
pub mod spec;
pub mod system;
pub mod systems;
mod validate;

pub use bounds::BoxBounds;
pub use collision::CollisionChecker;
pub use cost::RunningCost;
pub use error::{SpecError, SpecErrorKind};
pub use expression::{ExpressionModel, ExpressionSystem};
pub use integrator::{IntegrationFailure, IntegratorKind, Propagator};
pub use obstacles::{Face, Obstacle, Obstacles, Shape};
pub use problem::{
    AnyProblem, EXPRESSION_DIMS, ExpressionProblem, Problem, ProblemDefinition, load_problem,
    parse_problem, with_unit,
};
pub use system::{LinearForm, System, wrap_angle};
pub use systems::*;

/// Re-exported so downstream crates name the same nalgebra types.
pub use nalgebra;
