//! An expression system as parsed and checked: names, compiled dynamics, angles, and the
//! linear form when every Jacobian entry is a constant.

use std::fmt;

use super::compiled::{Compiled, MAX_SLOTS};
use super::syntax::{self, CONSTANTS, Func, Names};
use crate::limits::MAX_PARAMETER_MAGNITUDE;

/// Most states of an expression system (the planners' metric space has at most 8
/// dimensions).
pub const MAX_EXPRESSION_STATES: usize = 8;

/// Most controls of an expression system.
pub const MAX_EXPRESSION_CONTROLS: usize = 4;

/// Longest state, control or parameter name.
pub const MAX_SYMBOL_LEN: usize = 32;

/// The `[system]` keys of an expression system, as written (see [`ExpressionModel::new`]).
#[derive(Debug, Clone, Copy)]
pub struct ExpressionSource<'a> {
    /// State names, in order.
    pub states: &'a [String],
    /// Control names, in order.
    pub controls: &'a [String],
    /// Parameter names and values.
    pub parameters: &'a [(String, f64)],
    /// One expression per state: its time derivative.
    pub dynamics: &'a [String],
    /// State names that are angles.
    pub angles: &'a [String],
}

/// What is wrong with an expression system: the key (relative to `[system]`, e.g.
/// `dynamics[1]`) and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExpressionError {
    /// Key under `[system]`: `states[0]`, `parameters.omega`, `dynamics[1]`, ...
    pub key: String,
    /// Why, with the expression and the column where it applies.
    pub reason: String,
}

impl fmt::Display for ExpressionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "key `system.{}`: {}", self.key, self.reason)
    }
}

impl std::error::Error for ExpressionError {}

fn error(key: impl Into<String>, reason: impl Into<String>) -> ExpressionError {
    ExpressionError {
        key: key.into(),
        reason: reason.into(),
    }
}

/// A parsed, compiled expression system of any dimension (the typed
/// [`super::ExpressionSystem`] fixes them).
pub struct ExpressionModel {
    states: Vec<String>,
    controls: Vec<String>,
    parameters: Vec<(String, f64)>,
    dynamics: Vec<String>,
    rows: Vec<Compiled>,
    angles: Vec<bool>,
    /// (A row-major NX x NX, B row-major NX x NU) when every Jacobian entry is a constant
    /// and f(0, 0) = 0.
    linear: Option<(Vec<f64>, Vec<f64>)>,
}

impl fmt::Debug for ExpressionModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ExpressionModel")
            .field("states", &self.states)
            .field("controls", &self.controls)
            .field("parameters", &self.parameters)
            .field("dynamics", &self.dynamics)
            .field("linear", &self.linear.is_some())
            .finish()
    }
}

/// Check one name: an identifier that is not a function or a constant.
fn check_symbol(key: &str, name: &str) -> Result<(), ExpressionError> {
    let mut chars = name.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if !first_ok || !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(error(
            key,
            format!(
                "`{}` is not a name: use ASCII letters, digits and `_`, starting with a letter \
                 or `_`",
                name.escape_debug()
            ),
        ));
    }
    if name.len() > MAX_SYMBOL_LEN {
        return Err(error(
            key,
            format!("`{name}` is longer than {MAX_SYMBOL_LEN} characters (MAX_SYMBOL_LEN)"),
        ));
    }
    if Func::from_name(name).is_some() {
        return Err(error(
            key,
            format!("`{name}` is a function name; choose another"),
        ));
    }
    if CONSTANTS.iter().any(|(c, _)| *c == name) {
        return Err(error(
            key,
            format!("`{name}` is a constant; choose another name"),
        ));
    }
    Ok(())
}

impl ExpressionModel {
    /// Check the names, parse and compile every expression, and find whether the system is
    /// linear. Errors name the key under `[system]`, the expression and the column.
    pub fn new(src: ExpressionSource<'_>) -> Result<Self, ExpressionError> {
        let (nx, nu) = (src.states.len(), src.controls.len());
        if nx == 0 || nx > MAX_EXPRESSION_STATES {
            return Err(error(
                "states",
                format!(
                    "an expression system has 1 to {MAX_EXPRESSION_STATES} states \
                     (MAX_EXPRESSION_STATES), got {nx}"
                ),
            ));
        }
        if nu == 0 || nu > MAX_EXPRESSION_CONTROLS {
            return Err(error(
                "controls",
                format!(
                    "an expression system has 1 to {MAX_EXPRESSION_CONTROLS} controls \
                     (MAX_EXPRESSION_CONTROLS), got {nu}"
                ),
            ));
        }
        debug_assert!(nx + nu <= MAX_SLOTS);
        // Every name once, across states, controls and parameters.
        let mut seen: Vec<(&str, String)> = Vec::new();
        let keyed = src
            .states
            .iter()
            .enumerate()
            .map(|(i, n)| (format!("states[{i}]"), n.as_str()))
            .chain(
                src.controls
                    .iter()
                    .enumerate()
                    .map(|(i, n)| (format!("controls[{i}]"), n.as_str())),
            )
            .chain(
                src.parameters
                    .iter()
                    .map(|(n, _)| (format!("parameters.{n}"), n.as_str())),
            );
        for (key, name) in keyed {
            check_symbol(&key, name)?;
            if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
                return Err(error(
                    &key,
                    format!("`{name}` is already used by system.{first}: every name once"),
                ));
            }
            seen.push((name, key));
        }
        for (name, v) in src.parameters {
            if !v.is_finite() || v.abs() > MAX_PARAMETER_MAGNITUDE {
                return Err(error(
                    format!("parameters.{name}"),
                    format!(
                        "must be a finite number within ±{MAX_PARAMETER_MAGNITUDE:e} \
                         (MAX_PARAMETER_MAGNITUDE, see ocp::limits), got {v}"
                    ),
                ));
            }
        }
        if src.dynamics.len() != nx {
            return Err(error(
                "dynamics",
                format!(
                    "has {} expression(s) but there are {nx} states: one time derivative per \
                     state, in the order of `states`",
                    src.dynamics.len()
                ),
            ));
        }
        let variables: Vec<&str> = src
            .states
            .iter()
            .chain(src.controls)
            .map(String::as_str)
            .collect();
        let parameters: Vec<(&str, f64)> = src
            .parameters
            .iter()
            .map(|(n, v)| (n.as_str(), *v))
            .collect();
        let names = Names {
            variables: &variables,
            parameters: &parameters,
        };
        let mut rows = Vec::with_capacity(nx);
        for (i, text) in src.dynamics.iter().enumerate() {
            let key = format!("dynamics[{i}]");
            let expr = syntax::parse(text, &names).map_err(|e| {
                error(
                    &key,
                    format!(
                        "`{}`, column {}: {}",
                        text.escape_debug(),
                        e.column,
                        e.reason
                    ),
                )
            })?;
            let row = Compiled::new(&expr, &variables).map_err(|e| error(&key, e.0))?;
            rows.push(row);
        }
        // A parameter no expression names is a typo or a leftover: refused, as an unknown
        // key is elsewhere.
        for (name, _) in src.parameters {
            if !src.dynamics.iter().any(|text| names_identifier(text, name)) {
                return Err(error(
                    format!("parameters.{name}"),
                    format!("`{name}` is not used by any expression of `dynamics`"),
                ));
            }
        }
        let mut angles = vec![false; nx];
        for (k, name) in src.angles.iter().enumerate() {
            let Some(i) = src.states.iter().position(|s| s == name) else {
                return Err(error(
                    format!("angles[{k}]"),
                    format!(
                        "`{}` is not a state; the states are {}",
                        name.escape_debug(),
                        quoted(src.states)
                    ),
                ));
            };
            if angles[i] {
                return Err(error(
                    format!("angles[{k}]"),
                    format!("`{name}` is listed twice"),
                ));
            }
            angles[i] = true;
        }
        let linear = linear_form(&rows, nx, nu);
        Ok(Self {
            states: src.states.to_vec(),
            controls: src.controls.to_vec(),
            parameters: src.parameters.to_vec(),
            dynamics: src.dynamics.to_vec(),
            rows,
            angles,
            linear,
        })
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        self.states.len()
    }

    /// Number of controls.
    pub fn nu(&self) -> usize {
        self.controls.len()
    }

    /// The state names.
    pub fn states(&self) -> &[String] {
        &self.states
    }

    /// The control names.
    pub fn controls(&self) -> &[String] {
        &self.controls
    }

    /// The parameters and their values.
    pub fn parameters(&self) -> &[(String, f64)] {
        &self.parameters
    }

    /// The dynamics as written.
    pub fn dynamics(&self) -> &[String] {
        &self.dynamics
    }

    /// Which states are angles.
    pub fn angles(&self) -> &[bool] {
        &self.angles
    }

    /// The compiled rows, one per state.
    pub(crate) fn rows(&self) -> &[Compiled] {
        &self.rows
    }

    /// (A, B) row-major, when the system is linear.
    pub(crate) fn linear(&self) -> Option<&(Vec<f64>, Vec<f64>)> {
        self.linear.as_ref()
    }

    /// Whether every Jacobian entry is a constant and f(0, 0) = 0 (then the system is
    /// x' = A x + B u).
    pub fn is_linear(&self) -> bool {
        self.linear.is_some()
    }

    /// The most operands (numbers and variables) of any dynamics expression or derivative;
    /// above [`super::STACK_OPERANDS`] exmex allocates on each evaluation of it.
    pub fn max_operands(&self) -> usize {
        self.rows.iter().map(Compiled::operands).max().unwrap_or(0)
    }
}

/// Whether `text` has `name` as a whole identifier.
fn names_identifier(text: &str, name: &str) -> bool {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    text.match_indices(name).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + name.len()..].chars().next();
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// (A, B) if every partial derivative is a constant and every row vanishes at the origin.
fn linear_form(rows: &[Compiled], nx: usize, nu: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut a = Vec::with_capacity(nx * nx);
    let mut b = Vec::with_capacity(nx * nu);
    let zero = [0.0; MAX_SLOTS];
    for row in rows {
        if row.eval(&zero) != 0.0 {
            return None;
        }
        for j in 0..nx {
            a.push(row.constant_partial(j)?);
        }
        for j in 0..nu {
            b.push(row.constant_partial(nx + j)?);
        }
    }
    Some((a, b))
}
