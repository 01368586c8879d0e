//! Errors building a planner.

use ocp::integrator::NotLinear;

/// Why a planner could not be set up. Planning itself does not fail: rejected steps are
/// counted in the result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The problem's integrator cannot integrate its system.
    #[error(transparent)]
    Integrator(#[from] NotLinear),
    /// Integer controls are drawn (p < 1) but a control dimension contains no integer.
    #[error(
        "integer controls are drawn (p < 1) but [u_min[{dim}], u_max[{dim}]] = [{u_min}, {u_max}] \
         contains no integer"
    )]
    NoIntegerControl {
        /// Control dimension.
        dim: usize,
        /// Its lower bound.
        u_min: f64,
        /// Its upper bound.
        u_max: f64,
    },
    /// The planner's nearest-neighbour metric needs more dimensions than it is built for.
    #[error(
        "the {algorithm} planner's metric has {dims} dimensions ({nx} states plus time/cost); \
         at most 8 are supported"
    )]
    UnsupportedDimension {
        /// The algorithm's name.
        algorithm: &'static str,
        /// State dimension.
        nx: usize,
        /// Dimension of the metric space.
        dims: usize,
    },
    /// A configuration value is out of range.
    #[error("planner config `{field}`: {reason}")]
    InvalidConfig {
        /// The field, as named in problem files.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}
