//! The grid file of a sweep: which planner tables of the problem file to vary, which keys,
//! over which values, on which experiment.
//!
//! ```toml
//! experiment = "anytime"          # the problem file's experiment: its starts, seeds, trials
//! planners = ["sst"]              # the planner tables the cells start from
//! trials = 10                     # optional: trials per cell (default: the experiment's)
//! checkpoints = [1000, 10000]     # optional: the anytime table's iterations
//! [set]                           # optional: keys set in every cell
//! max_iter = 10000
//! [grid]                          # key (dotted for a nested table) -> values
//! "sst.selection_radius" = [0.5, 1.0, 2.0]
//! controls_per_extension = [1, 4, 8]
//! ```
//!
//! The cells are every base planner times the cartesian product of the grid's values (keys
//! in alphabetical order, the last varying fastest), each a named planner configuration:
//! `sst[controls_per_extension=4,sst.selection_radius=0.5]`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

/// Most cells a grid may have.
pub const MAX_CELLS: usize = 10_000;

/// A grid file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    #[serde(default)]
    description: Option<String>,
    experiment: String,
    planners: Vec<String>,
    #[serde(default)]
    trials: Option<u32>,
    #[serde(default)]
    checkpoints: Option<Vec<u64>>,
    #[serde(default)]
    set: toml::Table,
    grid: toml::Table,
}

/// A parsed grid.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Where it was read from.
    pub file: PathBuf,
    /// Its text (hashed into the shard files, so a merge refuses shards of another grid).
    pub text: String,
    /// What it sweeps.
    pub description: Option<String>,
    /// The experiment of the problem file it runs.
    pub experiment: String,
    /// The base planner tables.
    pub planners: Vec<String>,
    /// Trials per cell (default: the experiment's).
    pub trials: Option<u32>,
    /// Anytime-table iterations (default: the experiment's).
    pub checkpoints: Option<Vec<u64>>,
    /// Keys set in every cell.
    pub set: Vec<(String, toml::Value)>,
    /// The swept keys and their values, keys in alphabetical order.
    pub axes: Vec<(String, Vec<toml::Value>)>,
}

/// One cell: a base planner with one value per swept key.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Its planner configuration name.
    pub name: String,
    /// The base planner table.
    pub base: String,
    /// (key, value) per axis, in the grid's key order.
    pub values: Vec<(String, toml::Value)>,
}

impl Grid {
    /// Read and check a grid file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read the grid file", path.display()))?;
        Self::parse(path, &text)
    }

    /// Parse and check the text of a grid file read from `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Self> {
        let at = path.display();
        let file: GridFile = toml::from_str(text).map_err(|e| {
            anyhow::anyhow!("{at}: {}", e.to_string().trim_end().replace('\n', " "))
        })?;
        if file.planners.is_empty() {
            bail!("{at}: key `planners`: must name at least one planner table");
        }
        if file.grid.is_empty() {
            bail!("{at}: key `grid`: must have at least one key to sweep");
        }
        let mut axes = Vec::new();
        let mut cells: usize = file.planners.len();
        for (key, values) in &file.grid {
            check_key(path, &format!("grid.{key}"), key)?;
            let toml::Value::Array(values) = values else {
                bail!(
                    "{at}: key `grid.{key}`: must be an array of values (got {})",
                    values.type_str()
                );
            };
            if values.is_empty() {
                bail!("{at}: key `grid.{key}`: must have at least one value");
            }
            for (i, v) in values.iter().enumerate() {
                if matches!(v, toml::Value::Table(_) | toml::Value::Array(_)) {
                    bail!(
                        "{at}: key `grid.{key}[{i}]`: must be a number, string or boolean (got {})",
                        v.type_str()
                    );
                }
                if values[..i].contains(v) {
                    bail!("{at}: key `grid.{key}[{i}]`: the value {v} is listed twice");
                }
            }
            cells = cells.saturating_mul(values.len());
            axes.push((key.clone(), values.clone()));
        }
        if cells > MAX_CELLS {
            bail!("{at}: key `grid`: {cells} cells, beyond the limit of {MAX_CELLS}");
        }
        let mut set = Vec::new();
        for (key, value) in &file.set {
            flatten_set(path, key, value, &mut set)?;
        }
        for (key, _) in &set {
            if file.grid.contains_key(key) {
                bail!("{at}: key `set.{key}`: is also swept in [grid]");
            }
        }
        if let Some(t) = file.trials {
            crate::guard::check_trials(Some(t)).with_context(|| format!("{at}: key `trials`"))?;
        }
        Ok(Self {
            file: path.to_path_buf(),
            text: text.to_string(),
            description: file.description,
            experiment: file.experiment,
            planners: file.planners,
            trials: file.trials,
            checkpoints: file.checkpoints,
            set,
            axes,
        })
    }

    /// Every cell, base planner by base planner, the last axis varying fastest.
    pub fn cells(&self) -> Vec<Cell> {
        let per_base: usize = self.axes.iter().map(|(_, vs)| vs.len()).product();
        let mut out = Vec::with_capacity(per_base * self.planners.len());
        for base in &self.planners {
            for k in 0..per_base {
                // k in mixed radix, the last axis the least significant digit.
                let mut rest = k;
                let mut values =
                    vec![(String::new(), toml::Value::Boolean(false)); self.axes.len()];
                for (slot, (key, vs)) in values.iter_mut().zip(&self.axes).rev() {
                    *slot = (key.clone(), vs[rest % vs.len()].clone());
                    rest /= vs.len();
                }
                out.push(Cell {
                    name: cell_name(base, &values),
                    base: base.clone(),
                    values,
                });
            }
        }
        out
    }
}

/// `base[key=value,...]`.
fn cell_name(base: &str, values: &[(String, toml::Value)]) -> String {
    let parts: Vec<String> = values
        .iter()
        .map(|(k, v)| match v {
            toml::Value::String(s) => format!("{k}={s}"),
            other => format!("{k}={other}"),
        })
        .collect();
    format!("{base}[{}]", parts.join(","))
}

/// A key of `[set]`, nested tables flattened to dotted keys.
fn flatten_set(
    path: &Path,
    key: &str,
    value: &toml::Value,
    out: &mut Vec<(String, toml::Value)>,
) -> Result<()> {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten_set(path, &format!("{key}.{k}"), v, out)?;
            }
            Ok(())
        }
        v => {
            check_key(path, &format!("set.{key}"), key)?;
            out.push((key.to_string(), v.clone()));
            Ok(())
        }
    }
}

/// A dotted key whose parts are plain words (they become planner-table keys).
fn check_key(path: &Path, at: &str, key: &str) -> Result<()> {
    let ok = key.split('.').all(|part| {
        !part.is_empty()
            && part
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    });
    if !ok {
        bail!(
            "{}: key `{at}`: must be dotted words of letters, digits, `_` and `-`",
            path.display()
        );
    }
    if matches!(key, "algorithm") {
        bail!(
            "{}: key `{at}`: the algorithm cannot be swept (give several `planners`)",
            path.display()
        );
    }
    Ok(())
}

/// `table` with `key` (dotted: nested tables, created when absent) set to `value`; an error
/// names the key when a part of it is not a table.
pub fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().context("empty key")?;
    let mut t = table;
    for part in parts {
        let entry = t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(inner) => inner,
            other => bail!(
                "key `{key}`: `{part}` is a {} in the planner table, not a table",
                other.type_str()
            ),
        };
    }
    t.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(text: &str) -> Result<Grid> {
        Grid::parse(Path::new("g.toml"), text)
    }

    #[test]
    fn cells_are_the_cartesian_product_last_axis_fastest() {
        let g = grid(
            "experiment = \"e\"\nplanners = [\"a\", \"b\"]\n[grid]\nx = [1, 2]\n\"s.y\" = [0.5, 1.0, 2.0]\n",
        )
        .unwrap();
        let cells = g.cells();
        assert_eq!(cells.len(), 2 * 2 * 3);
        let names: Vec<&str> = cells.iter().take(4).map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "a[s.y=0.5,x=1]",
                "a[s.y=0.5,x=2]",
                "a[s.y=1.0,x=1]",
                "a[s.y=1.0,x=2]"
            ]
        );
        assert_eq!(cells[6].name, "b[s.y=0.5,x=1]");
        let mut unique: Vec<&str> = cells.iter().map(|c| c.name.as_str()).collect();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), cells.len());
    }

    #[test]
    fn bad_grids_are_refused_naming_the_key() {
        let base = "experiment = \"e\"\nplanners = [\"a\"]\n";
        let cases = [
            ("[grid]\nx = 1\n", "grid.x"),
            ("[grid]\nx = []\n", "grid.x"),
            ("[grid]\nx = [1, 1]\n", "grid.x[1]"),
            ("[grid]\nx = [[1]]\n", "grid.x[0]"),
            ("[grid]\nalgorithm = [\"sst\"]\n", "grid.algorithm"),
            ("[set]\nx = 2\n[grid]\nx = [1]\n", "set.x"),
            ("[grid]\n\"a b\" = [1]\n", "grid.a b"),
        ];
        for (tail, key) in cases {
            let e = grid(&format!("{base}{tail}")).unwrap_err().to_string();
            assert!(e.contains(&format!("`{key}`")), "{tail:?}: {e}");
        }
        let e = grid("experiment = \"e\"\nplanners = []\n[grid]\nx = [1]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`planners`"), "{e}");
    }

    #[test]
    fn set_key_creates_nested_tables_and_refuses_a_value_in_the_way() {
        let mut t = toml::Table::new();
        set_key(&mut t, "sst.selection_radius", toml::Value::Float(0.5)).unwrap();
        set_key(&mut t, "goal_bias", toml::Value::Float(0.1)).unwrap();
        assert_eq!(t["sst"]["selection_radius"].as_float(), Some(0.5));
        let e = set_key(&mut t, "goal_bias.x", toml::Value::Integer(1)).unwrap_err();
        assert!(e.to_string().contains("goal_bias"), "{e}");
    }
}
