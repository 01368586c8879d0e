//! Checks that an experiment can be written so that OMPL's reader reads back exactly what
//! was given: names the reader's unquoted SQL accepts, text that does not break its line
//! splitting, rows that fit their properties.

use std::collections::HashMap;

use crate::error::{Error, Problem};
use crate::model::{Experiment, ParameterValue, PlannerRuns, Property, PropertyKind, Value};
use crate::names::{self, IdentifierCheck, Table};

/// Checks one experiment on its own.
pub(crate) fn experiment(exp: &Experiment, ids: &IdentifierCheck) -> Result<(), Error> {
    let at = format!("experiment `{}`", exp.name);
    let fail = |problem| Error::invalid(&at, problem);
    one_word("name", &exp.name).map_err(fail)?;
    one_word("host", &exp.host).map_err(fail)?;
    one_word("library", &exp.library).map_err(fail)?;
    one_word("version", &exp.version).map_err(fail)?;
    if !exp.date.chars().all(|c| c == ' ' || c.is_ascii_graphic()) {
        return Err(fail(Problem::BadText {
            field: "date",
            value: exp.date.clone(),
            rule: "contain anything but printable ASCII and spaces",
        }));
    }
    block("setup", &exp.setup).map_err(fail)?;
    if let Some(cpu) = &exp.cpu_info {
        block("cpu_info", cpu).map_err(fail)?;
    }
    parameters(exp, ids).map_err(fail)?;
    for planner in &exp.planners {
        self::planner(planner, ids, &at)?;
    }
    Ok(())
}

/// Checks what must agree across experiments (and across the planners of one): a column
/// has one spelling and type per table, an enum one list of labels.
pub(crate) fn consistent(exps: &[Experiment]) -> Result<(), Error> {
    let mut columns: HashMap<(Table, String), (String, &'static str)> = HashMap::new();
    let mut enums: HashMap<String, &[String]> = HashMap::new();
    for exp in exps {
        let at = format!("experiment `{}`", exp.name);
        for p in &exp.parameters {
            let column = names::experiment_column(&p.name);
            same_column(&mut columns, Table::Experiments, column, p.value.sql_type())
                .map_err(|e| Error::invalid(&at, e))?;
        }
        for planner in &exp.planners {
            let at = format!("{at}, planner `{}`", planner.name);
            let tables = [
                (Table::Runs, &planner.run_properties),
                (Table::Progress, &planner.progress_properties),
            ];
            for (table, properties) in tables {
                for property in properties {
                    let column = names::run_column(&property.name);
                    if let PropertyKind::Enum(labels) = &property.kind {
                        let known = enums.entry(column.clone()).or_insert(labels);
                        if *known != labels.as_slice() {
                            return Err(Error::invalid(
                                &at,
                                Problem::ConflictingEnum { name: column },
                            ));
                        }
                    }
                    same_column(&mut columns, table, column, property.kind.sql_type())
                        .map_err(|e| Error::invalid(&at, e))?;
                }
            }
        }
    }
    Ok(())
}

fn same_column(
    columns: &mut HashMap<(Table, String), (String, &'static str)>,
    table: Table,
    column: String,
    sql_type: &'static str,
) -> Result<(), Problem> {
    let key = (table, column.to_ascii_lowercase());
    let (known, known_type) = columns
        .entry(key)
        .or_insert_with(|| (column.clone(), sql_type));
    if *known != column || *known_type != sql_type {
        return Err(Problem::ConflictingColumn {
            column: column.clone(),
            table: table.name(),
            first: format!("{known} {known_type}"),
            second: format!("{column} {sql_type}"),
        });
    }
    Ok(())
}

fn parameters(exp: &Experiment, ids: &IdentifierCheck) -> Result<(), Problem> {
    let mut seen = Vec::new();
    for p in &exp.parameters {
        names::check_parameter_name(&p.name)?;
        let column = names::experiment_column(&p.name);
        column_name(&column, Table::Experiments, ids, &mut seen)?;
        if let ParameterValue::Text(text) = &p.value {
            parameter_text(text)?;
        }
    }
    Ok(())
}

fn planner(planner: &PlannerRuns, ids: &IdentifierCheck, at: &str) -> Result<(), Error> {
    let at = format!("{at}, planner `{}`", planner.name);
    let fail = |problem| Error::invalid(&at, problem);
    if planner.name.is_empty() {
        return Err(fail(Problem::BadText {
            field: "planner name",
            value: String::new(),
            rule: "be empty",
        }));
    }
    one_line("planner name", &planner.name).map_err(fail)?;
    let mut keys = Vec::new();
    for (key, value) in &planner.settings {
        one_line("setting key", key).map_err(fail)?;
        one_line("setting value", value).map_err(fail)?;
        if keys.contains(&key) {
            return Err(fail(Problem::DuplicateSetting { key: key.clone() }));
        }
        keys.push(key);
    }
    properties(&planner.run_properties, Table::Runs, ids).map_err(fail)?;
    properties(&planner.progress_properties, Table::Progress, ids).map_err(fail)?;
    for (i, run) in planner.runs.iter().enumerate() {
        row(&planner.run_properties, run, "; ")
            .map_err(|e| Error::invalid(format!("{at}, run {i}"), e))?;
    }
    progress(planner, &at)
}

fn progress(planner: &PlannerRuns, at: &str) -> Result<(), Error> {
    let properties = &planner.progress_properties;
    if properties.is_empty() {
        if planner.progress.is_empty() {
            return Ok(());
        }
        return Err(Error::invalid(
            at,
            Problem::ProgressRunCount {
                expected: 0,
                got: planner.progress.len(),
            },
        ));
    }
    let time = properties
        .iter()
        .position(|p| p.name == "time" && p.kind == PropertyKind::Real)
        .ok_or_else(|| Error::invalid(at, Problem::NoProgressTime))?;
    if planner.progress.len() != planner.runs.len() {
        return Err(Error::invalid(
            at,
            Problem::ProgressRunCount {
                expected: planner.runs.len(),
                got: planner.progress.len(),
            },
        ));
    }
    for (i, rows) in planner.progress.iter().enumerate() {
        let mut times = Vec::with_capacity(rows.len());
        for (j, values) in rows.iter().enumerate() {
            let fail =
                |problem| Error::invalid(format!("{at}, progress of run {i}, row {j}"), problem);
            row(properties, values, ",").map_err(fail)?;
            match values[time] {
                Value::Real(t) if t.is_finite() => times.push((t, j)),
                ref other => {
                    return Err(fail(Problem::BadProgressTime {
                        value: other.clone(),
                    }));
                }
            }
        }
        times.sort_by(|a, b| a.0.total_cmp(&b.0));
        // -0 and 0 are one key to SQLite: compare with ==, not bit patterns.
        if let Some(pair) = times.windows(2).find(|w| w[0].0 == w[1].0) {
            let later_row = pair[0].1.max(pair[1].1);
            return Err(Error::invalid(
                format!("{at}, progress of run {i}, row {later_row}"),
                Problem::DuplicateProgressTime { time: pair[0].0 },
            ));
        }
    }
    Ok(())
}

fn properties(properties: &[Property], table: Table, ids: &IdentifierCheck) -> Result<(), Problem> {
    let mut seen = Vec::new();
    for property in properties {
        names::check_property_name(&property.name)?;
        let column = names::run_column(&property.name);
        column_name(&column, table, ids, &mut seen)?;
        if let PropertyKind::Enum(labels) = &property.kind {
            names::check_enum_name(&column)?;
            if labels.is_empty() {
                return Err(Problem::EmptyEnum {
                    property: property.name.clone(),
                });
            }
            for label in labels {
                one_line("enum label", label)?;
                if label.contains('|') {
                    return Err(Problem::BadText {
                        field: "enum label",
                        value: label.clone(),
                        rule: "contain `|`",
                    });
                }
            }
        }
    }
    Ok(())
}

/// A column: accepted by SQLite unquoted, not reserved, not repeated (without case).
fn column_name(
    column: &str,
    table: Table,
    ids: &IdentifierCheck,
    seen: &mut Vec<String>,
) -> Result<(), Problem> {
    ids.check(column)?;
    names::check_not_reserved(column, table)?;
    let lower = column.to_ascii_lowercase();
    if seen.contains(&lower) {
        return Err(Problem::DuplicateColumn {
            column: column.to_owned(),
            table: table.name(),
        });
    }
    seen.push(lower);
    Ok(())
}

/// One row of values against its properties; `separator` is what splits the row in the log.
fn row(properties: &[Property], values: &[Value], separator: &str) -> Result<(), Problem> {
    if values.len() != properties.len() {
        return Err(Problem::ValueCount {
            expected: properties.len(),
            got: values.len(),
        });
    }
    for (property, value) in properties.iter().zip(values) {
        let fits = match (&property.kind, value) {
            (_, Value::Missing)
            | (PropertyKind::Real, Value::Real(_))
            | (PropertyKind::Integer, Value::Integer(_))
            | (PropertyKind::Boolean, Value::Boolean(_)) => true,
            (PropertyKind::Enum(labels), Value::Enum(index)) => {
                if *index >= labels.len() {
                    return Err(Problem::EnumOutOfRange {
                        property: property.name.clone(),
                        labels: labels.len(),
                        index: *index,
                    });
                }
                true
            }
            (PropertyKind::Text, Value::Text(text)) => {
                value_text(text, separator)?;
                true
            }
            _ => false,
        };
        if !fits {
            return Err(Problem::KindMismatch {
                property: property.name.clone(),
                kind: property.kind.sql_type(),
                value: value.clone(),
            });
        }
    }
    Ok(())
}

/// A text value in a run (`separator` `; `) or progress row (`,`; rows also split on `;`).
fn value_text(text: &str, separator: &str) -> Result<(), Problem> {
    let bad = |rule| {
        Err(Problem::BadText {
            field: "text value",
            value: text.to_owned(),
            rule,
        })
    };
    if text.is_empty() || text == "nan" || text == "inf" {
        return bad("be empty, `nan` or `inf` (the reader stores NULL)");
    }
    if text.contains(separator) || (separator == "," && text.contains(';')) {
        return bad("contain the log's field separator");
    }
    one_line("text value", text)
}

fn parameter_text(text: &str) -> Result<(), Problem> {
    let bad = |rule| {
        Err(Problem::BadText {
            field: "parameter value",
            value: text.to_owned(),
            rule,
        })
    };
    if text.is_empty() || text.trim() != text || text.chars().any(char::is_control) {
        return bad("be empty, have blanks around it or control characters");
    }
    if text.contains(" = ") {
        return bad("contain ` = `");
    }
    Ok(())
}

/// A field the reader takes as one whitespace-separated token.
fn one_word(field: &'static str, value: &str) -> Result<(), Problem> {
    if value.is_empty() || value.chars().any(|c| c.is_whitespace() || c.is_control()) {
        return Err(Problem::NotOneWord {
            field,
            value: value.to_owned(),
        });
    }
    Ok(())
}

/// A field written on one line of its own.
fn one_line(field: &'static str, value: &str) -> Result<(), Problem> {
    if value.contains(['\n', '\r']) {
        return Err(Problem::BadText {
            field,
            value: value.to_owned(),
            rule: "contain a line break",
        });
    }
    Ok(())
}

/// A multi-line block between `<<<|` and `|>>>`.
fn block(field: &'static str, value: &str) -> Result<(), Problem> {
    let bad = |rule| {
        Err(Problem::BadText {
            field,
            value: value.to_owned(),
            rule,
        })
    };
    if value.contains('\r') {
        return bad("contain a carriage return");
    }
    if value.lines().any(|line| line.starts_with("|>>>")) {
        return bad("have a line starting with `|>>>`");
    }
    Ok(())
}
