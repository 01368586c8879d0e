//! The crate's errors: input OMPL's reader would misread, and failures to write files.

use std::path::PathBuf;

use crate::model::Value;

/// Why a benchmark could not be written.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input cannot be written so that OMPL's reader reads it back unchanged.
    #[error("{at}: {problem}")]
    Invalid {
        /// Where: the experiment, planner, run or row.
        at: String,
        /// What is wrong.
        problem: Problem,
    },
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// SQLite failed while writing the database.
    #[error("cannot write database {}: {source}", path.display())]
    Sqlite {
        /// The database file (the temporary file while writing).
        path: PathBuf,
        /// The cause.
        #[source]
        source: rusqlite::Error,
    },
}

/// What is wrong with the input, as part of [`Error::Invalid`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// A field the reader splits on blanks is not a single word.
    #[error("`{field}` must be one word without blanks or control characters (got {value:?})")]
    NotOneWord {
        /// The field.
        field: &'static str,
        /// Its value.
        value: String,
    },
    /// A text field contains something that would change how the log is read.
    #[error("`{field}` must not {rule} (got {value:?})")]
    BadText {
        /// The field.
        field: &'static str,
        /// Its value.
        value: String,
        /// The rule broken.
        rule: &'static str,
    },
    /// A property or parameter name breaks the naming rule.
    #[error("name {name:?} must be {rule}")]
    BadName {
        /// The name.
        name: String,
        /// The rule.
        rule: &'static str,
    },
    /// SQLite does not accept the column name without quotes (as the reader writes it).
    #[error("column `{column}` is not a valid unquoted SQL column name: {reason}")]
    NotAnIdentifier {
        /// The column name.
        column: String,
        /// SQLite's message.
        reason: String,
    },
    /// The column name is one the OMPL database uses itself.
    #[error("column `{column}` is reserved in table `{table}`")]
    ReservedColumn {
        /// The column name.
        column: String,
        /// The table.
        table: &'static str,
    },
    /// Two names map to the same column (names compare without case, as in SQL).
    #[error("column `{column}` appears twice in table `{table}`")]
    DuplicateColumn {
        /// The column name.
        column: String,
        /// The table.
        table: &'static str,
    },
    /// The same column has different types (or spellings) in different places.
    #[error("column `{column}` of `{table}` is `{first}` in one place and `{second}` in another")]
    ConflictingColumn {
        /// The column name.
        column: String,
        /// The table.
        table: &'static str,
        /// The first declaration.
        first: String,
        /// The conflicting one.
        second: String,
    },
    /// A planner setting key appears twice.
    #[error("setting `{key}` appears twice")]
    DuplicateSetting {
        /// The key.
        key: String,
    },
    /// A row has the wrong number of values.
    #[error("{expected} values expected (one per property), got {got}")]
    ValueCount {
        /// Properties declared.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A value's variant does not match its property's kind.
    #[error("property `{property}` is {kind}, got {value:?}")]
    KindMismatch {
        /// The property.
        property: String,
        /// Its SQL type.
        kind: &'static str,
        /// The value.
        value: Value,
    },
    /// An enum value is not an index of the enum's labels.
    #[error("property `{property}` has {labels} labels, index {index} is out of range")]
    EnumOutOfRange {
        /// The property.
        property: String,
        /// Number of labels.
        labels: usize,
        /// The index given.
        index: usize,
    },
    /// An enum without labels.
    #[error("enum property `{property}` has no labels")]
    EmptyEnum {
        /// The property.
        property: String,
    },
    /// The same enum name has different labels in different places.
    #[error("enum `{name}` is declared with different labels in different places")]
    ConflictingEnum {
        /// The enum (column) name.
        name: String,
    },
    /// Progress properties without `time REAL`.
    #[error("progress properties must include `time` of kind REAL")]
    NoProgressTime,
    /// A progress row whose time is missing or not finite.
    #[error("progress time must be a finite real, got {value:?}")]
    BadProgressTime {
        /// The value.
        value: Value,
    },
    /// Two progress rows of a run with the same time (the reader keeps only the first).
    #[error("progress time {time} appears twice in the run")]
    DuplicateProgressTime {
        /// The time.
        time: f64,
    },
    /// Progress runs do not pair up with runs.
    #[error("{expected} progress runs expected (one per run), got {got}")]
    ProgressRunCount {
        /// Runs.
        expected: usize,
        /// Progress runs given.
        got: usize,
    },
}

impl Error {
    pub(crate) fn invalid(at: impl Into<String>, problem: Problem) -> Self {
        Self::Invalid {
            at: at.into(),
            problem,
        }
    }
}
