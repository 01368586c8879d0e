//! Benchmark results in OMPL's formats, for the tools motion-planning researchers already
//! use (Planner Arena, `ompl_benchmark_statistics.py`):
//!
//! - [`write_log`]: the benchmark log of one [`Experiment`], as OMPL's
//!   `Benchmark::saveResultsToStream` writes it;
//! - [`write_db`]: the SQLite database that `ompl_benchmark_statistics.py` builds from the
//!   logs (tables `experiments`, `plannerConfigs`, `enums`, `runs`, `progress`, and its two
//!   views), with the same schema text, column order, row ids and stored values.
//!
//! The input is plain data ([`Experiment`], [`PlannerRuns`], [`Property`], [`Value`]),
//! independent of any planner. Input OMPL's reader would misread (a name SQL rejects, a
//! field separator inside a value, a row of the wrong length) is an [`Error`], never a
//! silently different database. Reals are written in the shortest text that reads back as the
//! same `f64`.
//!
//! Conventions of OMPL's reader that shape the data:
//! - one log holds one experiment (the reader stops after its last planner); give the reader
//!   the logs in the order [`write_db`] gets the experiments;
//! - a run or progress column is the property's words joined by `_` ([`run_column`]); an
//!   experiment parameter's column runs the words together and turns `-` into `_`
//!   ([`experiment_column`]); parameters, settings and properties are sorted by `name TYPE`;
//! - an empty field, `nan` and `inf` become NULL; `-inf` stays the text `-inf`; booleans are
//!   `1`/`0`; an enum is an index whose labels go to `enums` under the column's name;
//! - a column's type is the type word of the log, so `BOOLEAN` and `ENUM` columns hold
//!   integers and `TEXT` keeps digits as text (a 64-bit seed does not fit `INTEGER`).
//!
//! Checked against the reader of the `ompl` 2.0.1 Python package by `.ci/ompl_check/check.sh`.

#![warn(missing_docs)]

mod atomic;
mod date;
mod db;
mod error;
mod layout;
mod log;
mod model;
mod names;
mod number;
mod sql;
mod validate;

pub use date::ompl_date;
pub use db::write_db;
pub use error::{Error, Problem};
pub use log::{render_log, write_log};
pub use model::{
    Experiment, Parameter, ParameterValue, PlannerRuns, Property, PropertyKind, Value,
};
pub use names::{experiment_column, run_column};
pub use number::format_real;
