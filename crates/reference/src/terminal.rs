//! The terminal condition of a reference problem.

use serde::{Deserialize, Serialize};

use crate::error::ReferenceError;

/// What the final state must satisfy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Terminal {
    /// x(T) = x_goal exactly.
    Exact,
    /// ||x(T) - x_goal|| <= tol (Euclidean), the planner's goal test.
    Ball {
        /// Radius of the goal ball (> 0).
        tol: f64,
    },
}

impl Terminal {
    /// The goal ball of a problem: `Ball { tol: goal_tol }`.
    pub fn goal_ball(goal_tol: f64) -> Self {
        Self::Ball { tol: goal_tol }
    }

    /// The ball radius (0 for the exact hit).
    pub fn radius(&self) -> f64 {
        match *self {
            Self::Exact => 0.0,
            Self::Ball { tol } => tol,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), ReferenceError> {
        match *self {
            Self::Exact => Ok(()),
            Self::Ball { tol } if tol.is_finite() && tol > 0.0 => Ok(()),
            Self::Ball { tol } => Err(ReferenceError::BadGoalTolerance(tol)),
        }
    }
}
