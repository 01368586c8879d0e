//! The subcommands.

pub mod experiment;
pub mod reference;
pub mod run;

use anyhow::Result;
use ocp::ProblemDefinition;

use crate::problem_path::resolve_problem;

/// Resolve and load the problem named by a `<problem>` argument.
pub fn load(arg: &str) -> Result<ProblemDefinition> {
    let path = resolve_problem(arg)?;
    Ok(ocp::load_problem(&path)?)
}

/// Format an optional number with `digits` decimals, or a dash.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"))
}
