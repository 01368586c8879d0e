//! The SQLite database, as `ompl_benchmark_statistics.py` builds it from the logs.
//!
//! The writer replays the reader (`readBenchmarkLog`, then `computeViews`) step by step on
//! the values themselves instead of their log text: the same statements in the same order,
//! so tables, column order, row ids, `sqlite_sequence` and the views come out the same.
//! What the reader stores for a field is mirrored too: an empty field, `nan` and `inf` are
//! NULL; `-inf` stays the text `-inf` (the reader does not test for it and SQLite keeps text
//! that is not a number); booleans are 0 or 1.

use std::path::Path;

use rusqlite::types::Value as Sql;
use rusqlite::{Connection, OptionalExtension, Transaction, params_from_iter};

use crate::atomic;
use crate::error::Error;
use crate::layout::{Layout, PlannerLayout};
use crate::model::{Experiment, ParameterValue, Property, Value};
use crate::names::{self, IdentifierCheck};
use crate::number::format_real;
use crate::sql;
use crate::validate;

/// Writes the database of these experiments to `path` (whole: temporary file, then rename),
/// the same database OMPL's reader builds from their logs.
pub fn write_db(exps: &[Experiment], path: impl AsRef<Path>) -> Result<(), Error> {
    let path = path.as_ref();
    let ids = IdentifierCheck::new().map_err(|source| Error::Sqlite {
        path: ":memory:".into(),
        source,
    })?;
    validate::consistent(exps)?;
    let layouts = exps
        .iter()
        .map(|exp| Layout::of(exp, &ids))
        .collect::<Result<Vec<_>, _>>()?;
    let tmp = atomic::temp_path(path)?;
    atomic::discard(&tmp);
    if let Err(source) = fill(&tmp, &layouts) {
        atomic::discard(&tmp);
        return Err(Error::Sqlite { path: tmp, source });
    }
    atomic::commit(&tmp, path)
}

fn fill(file: &Path, layouts: &[Layout]) -> rusqlite::Result<()> {
    let mut conn = Connection::open(file)?;
    conn.execute_batch("PRAGMA FOREIGN_KEYS = ON")?;
    let tx = conn.transaction()?;
    tx.execute_batch(sql::SCHEMA)?;
    for layout in layouts {
        experiment(&tx, layout)?;
    }
    let simplification = columns(&tx, "runs")?
        .iter()
        .any(|c| c == "simplification_time");
    for statement in sql::views(simplification) {
        tx.execute_batch(&statement)?;
    }
    tx.commit()?;
    conn.close().map_err(|(_, e)| e)
}

fn experiment(tx: &Transaction, layout: &Layout) -> rusqlite::Result<()> {
    let exp = layout.exp;
    // Parameter columns: added in sorted order, filled in log order.
    let parameters: Vec<_> = layout
        .parameters
        .iter()
        .map(|&i| &exp.parameters[i])
        .map(|p| (names::experiment_column(&p.name), p))
        .collect();
    let mut sorted: Vec<_> = parameters.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    let existing = columns(tx, "experiments")?;
    for (column, p) in sorted {
        if !existing.contains(column) {
            let sql_type = p.value.sql_type();
            tx.execute_batch(&format!("ALTER TABLE experiments ADD {column} {sql_type}"))?;
        }
    }
    for (name, labels) in &layout.enums {
        let known: Option<i64> = tx
            .query_row("SELECT value FROM enums WHERE name IS ?1", [name], |r| {
                r.get(0)
            })
            .optional()?;
        if known.is_none() {
            for (value, label) in labels.iter().enumerate() {
                tx.execute(
                    "INSERT INTO enums VALUES (?,?,?)",
                    (name, index(value), label),
                )?;
            }
        }
    }
    let mut column_names: Vec<&str> = sql::EXPERIMENT_COLUMNS.to_vec();
    column_names.extend(parameters.iter().map(|(column, _)| column.as_str()));
    let mut values = vec![
        Sql::Text(exp.name.clone()),
        Sql::Real(exp.total_time),
        Sql::Real(exp.time_limit),
        Sql::Real(exp.memory_limit),
        Sql::Integer(i64::from(exp.run_count)),
        Sql::Text(format!("{} {}", exp.library, exp.version)),
        Sql::Text(exp.host.clone()),
        layout.cpu_info().map_or(Sql::Null, Sql::Text),
        Sql::Text(exp.date.split_whitespace().collect::<Vec<_>>().join(" ")),
        Sql::Text(exp.seed.to_string()),
        Sql::Text(layout.setup()),
    ];
    values.extend(parameters.iter().map(|(_, p)| stored_parameter(&p.value)));
    tx.execute(
        &insert("experiments", &column_names),
        params_from_iter(values),
    )?;
    let experiment_id = tx.last_insert_rowid();
    for planner in &layout.planners {
        self::planner(tx, planner, experiment_id)?;
    }
    Ok(())
}

fn planner(tx: &Transaction, pl: &PlannerLayout, experiment_id: i64) -> rusqlite::Result<()> {
    let planner = pl.planner;
    let settings = pl.settings_text();
    let known: Option<i64> = tx
        .query_row(
            "SELECT id FROM plannerConfigs WHERE (name=? AND settings=?)",
            (&planner.name, &settings),
            |r| r.get(0),
        )
        .optional()?;
    let planner_id = match known {
        Some(id) => id,
        None => {
            tx.execute(
                "INSERT INTO plannerConfigs VALUES (?,?,?)",
                (Sql::Null, &planner.name, &settings),
            )?;
            tx.last_insert_rowid()
        }
    };
    let run_columns = add_columns(tx, "runs", &planner.run_properties, &pl.run_order)?;
    let mut column_names = vec!["experimentid", "plannerid"];
    column_names.extend(run_columns.iter().map(String::as_str));
    let mut insert_run = tx.prepare(&insert("runs", &column_names))?;
    let mut run_ids = Vec::with_capacity(planner.runs.len());
    for run in &planner.runs {
        let values = [Sql::Integer(experiment_id), Sql::Integer(planner_id)]
            .into_iter()
            .chain(pl.run_order.iter().map(|&k| stored(&run[k])));
        insert_run.execute(params_from_iter(values))?;
        run_ids.push(tx.last_insert_rowid());
    }
    if !pl.has_progress {
        return Ok(());
    }
    let progress_columns = add_columns(
        tx,
        "progress",
        &planner.progress_properties,
        &pl.progress_order,
    )?;
    let mut column_names = vec!["runid"];
    column_names.extend(progress_columns.iter().map(String::as_str));
    let mut insert_row = tx.prepare(&insert("progress", &column_names))?;
    for (run_id, rows) in run_ids.iter().zip(&planner.progress) {
        for row in rows {
            let values = std::iter::once(Sql::Integer(*run_id))
                .chain(pl.progress_order.iter().map(|&k| stored(&row[k])));
            insert_row.execute(params_from_iter(values))?;
        }
    }
    Ok(())
}

/// Adds the columns of `properties` (in `order`) that `table` lacks, as the reader does;
/// returns the column names in that order.
fn add_columns(
    tx: &Transaction,
    table: &str,
    properties: &[Property],
    order: &[usize],
) -> rusqlite::Result<Vec<String>> {
    let existing = columns(tx, table)?;
    let mut names = Vec::with_capacity(order.len());
    for &k in order {
        let property = &properties[k];
        let column = names::run_column(&property.name);
        if !existing.contains(&column) {
            let sql_type = property.kind.sql_type();
            tx.execute_batch(&format!("ALTER TABLE {table} ADD {column} {sql_type}"))?;
        }
        names.push(column);
    }
    Ok(names)
}

/// The column names of `table` (`PRAGMA table_info`).
fn columns(tx: &Transaction, table: &str) -> rusqlite::Result<Vec<String>> {
    let mut statement = tx.prepare(&format!("PRAGMA table_info({table})"))?;
    let names = statement.query_map([], |row| row.get::<_, String>(1))?;
    names.collect()
}

/// `INSERT INTO table (a,b) VALUES (?,?)`, as the reader spells it.
fn insert(table: &str, columns: &[&str]) -> String {
    let marks = vec!["?"; columns.len()].join(",");
    format!(
        "INSERT INTO {table} ({}) VALUES ({marks})",
        columns.join(",")
    )
}

/// What the reader stores for a run or progress value.
fn stored(value: &Value) -> Sql {
    match value {
        Value::Missing => Sql::Null,
        Value::Real(x) if x.is_nan() || *x == f64::INFINITY => Sql::Null,
        Value::Real(x) if *x == f64::NEG_INFINITY => Sql::Text(format_real(*x)),
        Value::Real(x) => Sql::Real(*x),
        Value::Integer(i) => Sql::Integer(*i),
        Value::Boolean(b) => Sql::Integer(i64::from(*b)),
        Value::Enum(i) => Sql::Integer(index(*i)),
        Value::Text(text) => Sql::Text(text.clone()),
    }
}

/// What the reader stores for an experiment parameter: its text under the column's type,
/// so a non-finite real stays the text `nan`, `inf` or `-inf`.
fn stored_parameter(value: &ParameterValue) -> Sql {
    match value {
        ParameterValue::Real(x) if x.is_finite() => Sql::Real(*x),
        ParameterValue::Real(x) => Sql::Text(format_real(*x)),
        ParameterValue::Integer(i) => Sql::Integer(*i),
        ParameterValue::Boolean(b) => Sql::Integer(i64::from(*b)),
        ParameterValue::Text(text) => Sql::Text(text.clone()),
    }
}

/// An enum index as an SQL integer (indices are below the label count, far below i64::MAX).
fn index(i: usize) -> i64 {
    i64::try_from(i).unwrap_or(i64::MAX)
}
