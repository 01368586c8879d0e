//! The benchmark log, line for line as OMPL's `Benchmark::saveResultsToStream` writes it
//! (OMPL 1.5 and later: version line, experiment properties, CPU block).

use std::fmt::Write as _;
use std::path::Path;

use crate::atomic;
use crate::error::Error;
use crate::layout::{Layout, PlannerLayout, property_key};
use crate::model::{Experiment, Property, Value};
use crate::names::IdentifierCheck;
use crate::number::{format_parameter, format_real, format_value};
use crate::validate;

/// The log text of one experiment.
///
/// OMPL's reader reads one experiment per file (it stops after the last planner), so an
/// experiment is a log of its own; pass every log of a benchmark to the reader at once.
pub fn render_log(exp: &Experiment) -> Result<String, Error> {
    let ids = IdentifierCheck::new().map_err(|source| Error::Sqlite {
        path: ":memory:".into(),
        source,
    })?;
    validate::consistent(std::slice::from_ref(exp))?;
    let layout = Layout::of(exp, &ids)?;
    Ok(render(&layout))
}

/// Writes the log of one experiment to `path` (whole: temporary file, then rename).
pub fn write_log(exp: &Experiment, path: impl AsRef<Path>) -> Result<(), Error> {
    let text = render_log(exp)?;
    atomic::write_file(path.as_ref(), text.as_bytes())
}

fn render(layout: &Layout) -> String {
    let exp = layout.exp;
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(out, "{} version {}", exp.library, exp.version);
    let _ = writeln!(out, "Experiment {}", exp.name);
    let _ = writeln!(out, "{} experiment properties", exp.parameters.len());
    for &i in &layout.parameters {
        let p = &exp.parameters[i];
        let value = format_parameter(&p.value);
        let _ = writeln!(out, "{} {} = {value}", p.name, p.value.sql_type());
    }
    let _ = writeln!(out, "Running on {}", exp.host);
    let _ = writeln!(out, "Starting at {}", exp.date);
    let _ = writeln!(out, "<<<|\n{}|>>>", layout.setup());
    if let Some(cpu) = layout.cpu_info() {
        let _ = writeln!(out, "<<<|\n{cpu}|>>>");
    }
    let _ = writeln!(out, "{} is the random seed", exp.seed);
    let _ = writeln!(out, "{} seconds per run", format_real(exp.time_limit));
    let _ = writeln!(out, "{} MB per run", format_real(exp.memory_limit));
    let _ = writeln!(out, "{} runs per planner", exp.run_count);
    let total = format_real(exp.total_time);
    let _ = writeln!(out, "{total} seconds spent to collect the data");
    let _ = writeln!(out, "{} enum type", layout.enums.len());
    for (name, labels) in &layout.enums {
        let _ = writeln!(out, "{name}|{}", labels.join("|"));
    }
    let _ = writeln!(out, "{} planners", exp.planners.len());
    for planner in &layout.planners {
        render_planner(planner, &mut out);
    }
    out
}

fn render_planner(pl: &PlannerLayout, out: &mut String) {
    let planner = pl.planner;
    let _ = writeln!(out, "{}", planner.name);
    let _ = writeln!(out, "{} common properties", pl.settings.len());
    for setting in pl.setting_lines() {
        let _ = writeln!(out, "{setting}");
    }
    let _ = writeln!(out, "{} properties for each run", pl.run_order.len());
    property_lines(&planner.run_properties, &pl.run_order, out);
    let _ = writeln!(out, "{} runs", planner.runs.len());
    for run in &planner.runs {
        for &k in &pl.run_order {
            let _ = write!(out, "{}; ", format_value(&run[k]));
        }
        out.push('\n');
    }
    if pl.has_progress {
        let _ = writeln!(
            out,
            "{} progress properties for each run",
            pl.progress_order.len()
        );
        property_lines(&planner.progress_properties, &pl.progress_order, out);
        let _ = writeln!(out, "{} runs", planner.progress.len());
        for rows in &planner.progress {
            for row in rows {
                progress_row(row, &pl.progress_order, out);
            }
            out.push('\n');
        }
    }
    out.push_str(".\n");
}

fn property_lines(properties: &[Property], order: &[usize], out: &mut String) {
    for &k in order {
        let _ = writeln!(out, "{}", property_key(&properties[k]));
    }
}

fn progress_row(row: &[Value], order: &[usize], out: &mut String) {
    for &k in order {
        let _ = write!(out, "{},", format_value(&row[k]));
    }
    out.push(';');
}
