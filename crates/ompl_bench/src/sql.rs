//! The SQL OMPL's reader runs, character for character (from `ompl/_benchmark_statistics.py`
//! of the `ompl` 2.0.1 package: `readBenchmarkLog` and `computeViews`), so that the stored
//! schema text in `sqlite_master` is the same as in a database the reader builds.

/// The five tables (`readBenchmarkLog`'s `executescript`).
pub(crate) const SCHEMA: &str = concat!(
    "CREATE TABLE IF NOT EXISTS experiments\n",
    "        (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),\n",
    "        totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,\n",
    "        version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,\n",
    "        date DATETIME, seed VARCHAR(24), setup TEXT);\n",
    "        CREATE TABLE IF NOT EXISTS plannerConfigs\n",
    "        (id INTEGER PRIMARY KEY AUTOINCREMENT,\n",
    "        name VARCHAR(512) NOT NULL, settings TEXT);\n",
    "        CREATE TABLE IF NOT EXISTS enums\n",
    "        (name VARCHAR(512), value INTEGER, description TEXT,\n",
    "        PRIMARY KEY (name, value));\n",
    "        CREATE TABLE IF NOT EXISTS runs\n",
    "        (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,\n",
    "        FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,\n",
    "        FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);\n",
    "        CREATE TABLE IF NOT EXISTS progress\n",
    "        (runid INTEGER, time REAL, PRIMARY KEY (runid, time),\n",
    "        FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)",
);

/// The columns of `experiments` the reader always fills, in its insert order.
pub(crate) const EXPERIMENT_COLUMNS: [&str; 11] = [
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
];

/// The statements of `computeViews` (not the MoveIt variant). `total_time` is `time`, or
/// `time + simplification_time` when `runs` has that column.
pub(crate) fn views(has_simplification_time: bool) -> Vec<String> {
    let total_time = if has_simplification_time {
        "time + simplification_time AS total_time"
    } else {
        "time AS total_time"
    };
    let s0 = format!(
        "SELECT plannerid, plannerConfigs.name AS plannerName, experimentid,\n            \
         solved, {total_time}\n            \
         FROM plannerConfigs INNER JOIN experiments INNER JOIN runs\n            \
         ON plannerConfigs.id=runs.plannerid AND experiments.id=runs.experimentid"
    );
    let per_experiment_1 = format!(
        "SELECT plannerid, plannerName, experimentid, AVG(solved) AS avg_solved,\n        \
         AVG(total_time) AS avg_total_time\n        \
         FROM ({s0}) GROUP BY plannerid, experimentid"
    );
    let per_experiment = format!(
        "SELECT plannerid, experimentid, MIN(avg_solved) AS avg_solved, avg_total_time\n        \
         FROM ({per_experiment_1}) GROUP BY plannerName, experimentid ORDER BY avg_solved DESC,\n        \
         avg_total_time ASC"
    );
    let overall_1 = format!(
        "SELECT plannerid, plannerName, AVG(solved) AS avg_solved,\n        \
         AVG(total_time) AS avg_total_time\n        \
         FROM ({s0}) GROUP BY plannerid"
    );
    let overall = format!(
        "SELECT plannerid, MIN(avg_solved) AS avg_solved, avg_total_time\n        \
         FROM ({overall_1}) GROUP BY plannerName ORDER BY avg_solved DESC, avg_total_time ASC"
    );
    vec![
        "DROP VIEW IF EXISTS bestPlannerConfigsPerExperiment".to_owned(),
        format!("CREATE VIEW IF NOT EXISTS bestPlannerConfigsPerExperiment AS {per_experiment}"),
        "DROP VIEW IF EXISTS bestPlannerConfigs".to_owned(),
        format!("CREATE VIEW IF NOT EXISTS bestPlannerConfigs AS {overall}"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_text_keeps_the_readers_line_breaks_and_indents() {
        let plain = views(false);
        assert!(plain[1].contains(
            "experimentid,\n            solved, time AS total_time\n            FROM plannerConfigs"
        ));
        assert!(plain[1].ends_with("ORDER BY avg_solved DESC,\n        avg_total_time ASC"));
        assert!(views(true)[3].contains("solved, time + simplification_time AS total_time\n"));
    }
}
