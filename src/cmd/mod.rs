//! The subcommands.

pub mod compare;
pub mod experiment;
pub mod merge;
pub mod reference;
pub mod run;
pub mod sweep;

use anyhow::Result;
use ocp::ProblemDefinition;
use planners::Registry;

pub use rrt_control::fmt::opt;

/// Resolve and load the problem named by a `<problem>` argument, its planners checked
/// against the shipped ones.
pub fn load(arg: &str) -> Result<ProblemDefinition> {
    rrt_control::load(arg, &Registry::shipped())
}
