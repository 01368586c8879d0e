//! Names: the column names OMPL's reader makes of property and parameter names, and the
//! rules a name must follow for the reader's unquoted SQL to accept it.

use rusqlite::Connection;

use crate::error::Problem;

/// The tables whose columns come from names in the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Table {
    Experiments,
    Runs,
    Progress,
}

impl Table {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::Experiments => "experiments",
            Self::Runs => "runs",
            Self::Progress => "progress",
        }
    }

    /// Columns the schema defines itself (`progress.time` is reused, not reserved).
    fn reserved(self) -> &'static [&'static str] {
        match self {
            Self::Experiments => &[
                "id",
                "name",
                "totaltime",
                "timelimit",
                "memorylimit",
                "runcount",
                "version",
                "hostname",
                "cpuinfo",
                "date",
                "seed",
                "setup",
            ],
            Self::Runs => &["id", "experimentid", "plannerid"],
            Self::Progress => &["runid"],
        }
    }
}

/// The names SQLite gives every rowid table.
const ROWID_ALIASES: [&str; 3] = ["rowid", "oid", "_rowid_"];

/// The columns of `enums`: the reader looks enums up with `name IS "<enum>"`, so an enum
/// spelled like one of these would compare a column with itself.
const ENUM_TABLE_COLUMNS: [&str; 3] = ["name", "value", "description"];

/// The `runs` or `progress` column of a property: its words joined by `_`
/// (the reader: `"_".join(line.split()[:-1])`).
pub fn run_column(name: &str) -> String {
    name.split_whitespace().collect::<Vec<_>>().join("_")
}

/// The `experiments` column of a parameter: its words run together, `-` turned into `_`
/// (the reader: `"".join(key.split(" ")[:-1]).replace("-", "_")`).
pub fn experiment_column(name: &str) -> String {
    name.split(' ').collect::<String>().replace('-', "_")
}

/// A property name: words of `[A-Za-z0-9_]` separated by single spaces.
pub(crate) fn check_property_name(name: &str) -> Result<(), Problem> {
    check_words(
        name,
        |c| c.is_ascii_alphanumeric() || c == '_',
        "words of [A-Za-z0-9_] separated by single spaces",
    )
}

/// A parameter name: words of `[A-Za-z0-9_-]` separated by single spaces.
pub(crate) fn check_parameter_name(name: &str) -> Result<(), Problem> {
    check_words(
        name,
        |c| c.is_ascii_alphanumeric() || c == '_' || c == '-',
        "words of [A-Za-z0-9_-] separated by single spaces",
    )
}

fn check_words(
    name: &str,
    allowed: impl Fn(char) -> bool,
    rule: &'static str,
) -> Result<(), Problem> {
    let ok = name
        .split(' ')
        .all(|word| !word.is_empty() && word.chars().all(&allowed));
    if ok {
        Ok(())
    } else {
        Err(Problem::BadName {
            name: name.to_owned(),
            rule,
        })
    }
}

/// A column name must not be one the schema or SQLite uses itself.
pub(crate) fn check_not_reserved(column: &str, table: Table) -> Result<(), Problem> {
    let taken = table
        .reserved()
        .iter()
        .chain(ROWID_ALIASES.iter())
        .any(|r| r.eq_ignore_ascii_case(column));
    if taken {
        Err(Problem::ReservedColumn {
            column: column.to_owned(),
            table: table.name(),
        })
    } else {
        Ok(())
    }
}

/// An enum's name must not be spelled like a column of `enums`.
pub(crate) fn check_enum_name(column: &str) -> Result<(), Problem> {
    if ENUM_TABLE_COLUMNS
        .iter()
        .any(|r| r.eq_ignore_ascii_case(column))
    {
        Err(Problem::ReservedColumn {
            column: column.to_owned(),
            table: "enums",
        })
    } else {
        Ok(())
    }
}

/// Asks SQLite whether a column name is accepted unquoted, as the reader's
/// `ALTER TABLE t ADD <name> <type>` writes it (SQL keywords such as `order` are not).
pub(crate) struct IdentifierCheck {
    conn: Connection,
}

impl IdentifierCheck {
    pub(crate) fn new() -> rusqlite::Result<Self> {
        let conn = Connection::open_in_memory()?;
        conn.execute_batch("CREATE TABLE t (x REAL)")?;
        Ok(Self { conn })
    }

    /// `column` must already be made of `[A-Za-z0-9_]` (checked by the name rules), so it
    /// cannot inject SQL.
    pub(crate) fn check(&self, column: &str) -> Result<(), Problem> {
        match self
            .conn
            .prepare(&format!("ALTER TABLE t ADD {column} REAL"))
        {
            Ok(_) => Ok(()),
            Err(e) => Err(Problem::NotAnIdentifier {
                column: column.to_owned(),
                reason: e.to_string(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_made_as_the_reader_makes_them() {
        assert_eq!(run_column("best cost"), "best_cost");
        assert_eq!(run_column("time"), "time");
        assert_eq!(experiment_column("max horizon"), "maxhorizon");
        assert_eq!(experiment_column("u-max"), "u_max");
    }

    #[test]
    fn names_follow_the_rules() {
        assert!(check_property_name("graph states").is_ok());
        assert!(check_property_name("graph  states").is_err());
        assert!(check_property_name(" time").is_err());
        assert!(check_property_name("ratio-own").is_err());
        assert!(check_property_name("").is_err());
        assert!(check_parameter_name("u-max").is_ok());
        assert!(check_not_reserved("PlannerID", Table::Runs).is_err());
        assert!(check_not_reserved("rowid", Table::Progress).is_err());
        assert!(check_not_reserved("time", Table::Progress).is_ok());
        assert!(check_enum_name("Value").is_err());
        assert!(check_enum_name("status").is_ok());
    }

    #[test]
    fn sqlite_rejects_keywords_but_not_every_keyword() {
        let check = IdentifierCheck::new().unwrap();
        assert!(check.check("order").is_err());
        assert!(check.check("values").is_err());
        assert!(check.check("1st").is_err());
        assert!(check.check("key").is_ok());
        assert!(check.check("best_cost").is_ok());
    }
}
