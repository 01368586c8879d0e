//! rrt-control as a library: load a problem file, build its planners (the shipped ones and
//! any registered in a [`planners::Registry`]), run the comparison with the references and
//! write its report ([`compare`]).
//!
//! The `rrt-control` binary is a thin command line over this; a Rust program can run the
//! same pipeline with planners of its own.
//!
//! - [`load`]: a problem file, validated, its planner tables checked against a registry;
//! - [`compare`]: the comparison (trials, polish, anytime curves, references, gaps, report,
//!   figures, recording, OMPL export) and its options;
//! - [`sweep`]: grids of planner settings, shards, merge and Slurm scripts;
//! - [`roster`], [`planner_selection`], [`experiment`], [`references`], [`polish`],
//!   [`stats`]: the pieces the pipeline is built from; [`budget`], [`cancel`], [`guard`],
//!   [`output`], [`progress`], [`problem_path`], [`fmt`]: the command line's plumbing.
//!
//! # A planner of your own
//!
//! A planner implements [`planners::Planner`] (one iteration; the planners crate's docs
//! show a complete one) and [`planners::PlannerPlugin`] (its settings from a
//! `[planners.NAME]` table, built for any system); registered in a [`planners::Registry`]
//! beside the shipped algorithms and named in a problem's experiments, it runs through the
//! same trials, references, gaps, report, CSVs, figures and recording. The workspace's
//! `examples/custom_planner.rs` does exactly that; run it with
//! `cargo run --release --example custom_planner` (it writes `reports/custom_planner/`).
//! Here it is in full (compiled as a doctest, so it keeps up with the API):
//!
//! ```no_run
#![doc = include_str!("../examples/custom_planner.rs")]
//! ```

#![warn(missing_docs)]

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
