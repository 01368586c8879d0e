//! rrt-control as a library: load a problem file, build its planners (the shipped ones and
//! any registered in a [`planners::Registry`]), run the comparison with the references and
//! write its report ([`compare`]).
//!
//! The `rrt-control` binary is a thin command line over this; a Rust program can run the
//! same pipeline with planners of its own (see `examples/custom_planner.rs`).

pub mod budget;
pub mod cancel;
pub mod compare;
pub mod experiment;
pub mod fmt;
pub mod guard;
pub mod output;
pub mod planner_selection;
pub mod polish;
pub mod problem_path;
pub mod progress;
pub mod references;
pub mod roster;
pub mod stats;
pub mod sweep;

use anyhow::Result;
use ocp::ProblemDefinition;
use planners::Registry;

/// Resolve `arg` (a path, or a name in problems/), load and validate the problem file, and
/// check that every planner table builds with `registry`.
pub fn load(arg: &str, registry: &Registry) -> Result<ProblemDefinition> {
    let path = problem_path::resolve_problem(arg)?;
    let def = ocp::load_problem(&path)?;
    roster::check_all(&def, registry)?;
    Ok(def)
}
