//! The input: plain data describing benchmark experiments, independent of any planner.
//!
//! One [`Experiment`] is one OMPL benchmark log: a problem, the planners run on it and, for
//! each planner, one row of [`Value`]s per run and optionally progress rows during each run.

/// One experiment: one problem solved repeatedly by several planner configurations.
///
/// OMPL's reader keeps only the last whitespace-separated word of `name`, `host` and the
/// version line, so those must be single words (checked when writing).
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Experiment name, one word (e.g. `oscillator.random_starts`).
    pub name: String,
    /// Host name, one word.
    pub host: String,
    /// Start date as OMPL writes it, `YYYY-MM-DD HH:MM:SS` (see [`crate::ompl_date`]).
    pub date: String,
    /// Library that produced the results, one word; the database's `version` column is
    /// `"<library> <version>"`.
    pub library: String,
    /// Library version, one word.
    pub version: String,
    /// Free text describing the problem setup (OMPL: `SimpleSetup::print`); may span lines.
    pub setup: String,
    /// Free text describing the CPU, or `None` to leave it out (NULL in the database).
    pub cpu_info: Option<String>,
    /// The experiment's random seed.
    pub seed: u64,
    /// Time limit per run, seconds.
    pub time_limit: f64,
    /// Memory limit per run, MB.
    pub memory_limit: f64,
    /// Runs per planner requested.
    pub run_count: u32,
    /// Wall-clock seconds spent collecting the data.
    pub total_time: f64,
    /// Experiment parameters (horizon, dt, bounds, ...): extra columns of `experiments`.
    pub parameters: Vec<Parameter>,
    /// The planner configurations and their runs, in the order they ran.
    pub planners: Vec<PlannerRuns>,
}

/// An experiment parameter: a named value that becomes a column of the `experiments` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Words of `[A-Za-z0-9_-]` separated by single spaces. OMPL's reader drops the spaces
    /// and turns `-` into `_` to form the column name (`max horizon` -> `maxhorizon`).
    pub name: String,
    /// The value; its variant gives the column type.
    pub value: ParameterValue,
}

/// The value of an experiment [`Parameter`].
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// A `REAL` column.
    Real(f64),
    /// An `INTEGER` column.
    Integer(i64),
    /// A `BOOLEAN` column (stored as 0 or 1).
    Boolean(bool),
    /// A `TEXT` column: one line, no leading or trailing blanks, no ` = `.
    Text(String),
}

/// One planner configuration in an experiment and everything measured for it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerRuns {
    /// Configuration name, one line (OMPL's own are `control_RRT`, `geometric_PRM`, ...).
    pub name: String,
    /// The configuration's settings as key/value pairs (OMPL: "common properties").
    pub settings: Vec<(String, String)>,
    /// The properties measured once per run (columns of `runs`).
    pub run_properties: Vec<Property>,
    /// One row per run, one value per entry of `run_properties`, in that order.
    pub runs: Vec<Vec<Value>>,
    /// The properties sampled during a run (columns of `progress`); empty for none.
    /// When not empty it must contain `time` of kind [`PropertyKind::Real`].
    pub progress_properties: Vec<Property>,
    /// Per run (same order as `runs`), the progress rows, one value per entry of
    /// `progress_properties`. Times must be finite and unique within a run.
    /// Empty when `progress_properties` is empty.
    pub progress: Vec<Vec<Vec<Value>>>,
}

/// A measured property: its name and kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// Words of `[A-Za-z0-9_]` separated by single spaces; the column name joins them with
    /// `_` (`best cost` -> `best_cost`).
    pub name: String,
    /// The kind of value, which gives the column type.
    pub kind: PropertyKind,
}

/// The kind of a [`Property`] and its SQL type in the log and the database.
#[derive(Debug, Clone, PartialEq)]
pub enum PropertyKind {
    /// `REAL`: [`Value::Real`].
    Real,
    /// `INTEGER`: [`Value::Integer`].
    Integer,
    /// `BOOLEAN`: [`Value::Boolean`], stored as 0 or 1.
    Boolean,
    /// `ENUM`: [`Value::Enum`], an index into these labels; the labels go to the `enums`
    /// table under the property's column name (as OMPL's `status`).
    Enum(Vec<String>),
    /// `TEXT`: [`Value::Text`], kept verbatim (e.g. 64-bit seeds, which `INTEGER` cannot
    /// hold).
    Text,
}

/// One measured value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real number. NaN and +inf are stored as NULL, -inf as the text `-inf`, as OMPL's
    /// reader does.
    Real(f64),
    /// An integer.
    Integer(i64),
    /// A boolean.
    Boolean(bool),
    /// An index into the labels of a [`PropertyKind::Enum`].
    Enum(usize),
    /// Text without line breaks; no `; ` in runs, no `,` or `;` in progress rows, and not
    /// empty, `nan` or `inf` (which the reader would turn into NULL).
    Text(String),
    /// Not measured in this run: an empty field, NULL in the database.
    Missing,
}

impl Property {
    /// A `REAL` property.
    pub fn real(name: impl Into<String>) -> Self {
        Self::new(name, PropertyKind::Real)
    }

    /// An `INTEGER` property.
    pub fn integer(name: impl Into<String>) -> Self {
        Self::new(name, PropertyKind::Integer)
    }

    /// A `BOOLEAN` property.
    pub fn boolean(name: impl Into<String>) -> Self {
        Self::new(name, PropertyKind::Boolean)
    }

    /// A `TEXT` property.
    pub fn text(name: impl Into<String>) -> Self {
        Self::new(name, PropertyKind::Text)
    }

    /// An `ENUM` property with these labels (value `i` is `labels[i]`).
    pub fn enumeration<S: Into<String>>(
        name: impl Into<String>,
        labels: impl IntoIterator<Item = S>,
    ) -> Self {
        Self::new(
            name,
            PropertyKind::Enum(labels.into_iter().map(Into::into).collect()),
        )
    }

    fn new(name: impl Into<String>, kind: PropertyKind) -> Self {
        Self {
            name: name.into(),
            kind,
        }
    }
}

impl Parameter {
    /// A parameter with this name and value.
    pub fn new(name: impl Into<String>, value: ParameterValue) -> Self {
        Self {
            name: name.into(),
            value,
        }
    }
}

impl PropertyKind {
    /// The type word in the log, which the reader uses as the SQL column type.
    pub fn sql_type(&self) -> &'static str {
        match self {
            Self::Real => "REAL",
            Self::Integer => "INTEGER",
            Self::Boolean => "BOOLEAN",
            Self::Enum(_) => "ENUM",
            Self::Text => "TEXT",
        }
    }
}

impl ParameterValue {
    /// The type word in the log, which the reader uses as the SQL column type.
    pub fn sql_type(&self) -> &'static str {
        match self {
            Self::Real(_) => "REAL",
            Self::Integer(_) => "INTEGER",
            Self::Boolean(_) => "BOOLEAN",
            Self::Text(_) => "TEXT",
        }
    }
}
