//! The OMPL export of `compare` and `experiment`: the files, and the database's content
//! against trials.csv, anytime.csv and the problem file (OMPL's own reader is CI's check:
//! .ci/ompl_check/check_report.sh).

use std::path::Path;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rrt-control"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn run(c: &mut Command) {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{c:?}:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A run as read back: experiment, planner, seed, solved, best cost, steps.
type DbRun = (String, String, String, i64, Option<f64>, Option<i64>);

fn count(conn: &rusqlite::Connection, sql: &str) -> i64 {
    conn.query_row(sql, [], |r| r.get(0)).unwrap()
}

#[test]
fn compare_writes_one_log_per_experiment_and_a_database_that_matches_its_csvs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("osc");
    run(bin()
        .args([
            "compare",
            "oscillator_u2",
            "--trials",
            "3",
            "--no-rrd",
            "--quiet",
            "--out",
        ])
        .arg(&out));
    // oscillator_u2 has two experiments: anytime, fixed_horizon (the file's order).
    for f in [
        "oscillator_u2.0.anytime.log",
        "oscillator_u2.1.fixed_horizon.log",
        "oscillator_u2.db",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let log = std::fs::read_to_string(out.join("oscillator_u2.0.anytime.log")).unwrap();
    assert!(log.starts_with("rrt-control version "), "{}", &log[..80]);
    assert!(log.contains("\nExperiment oscillator_u2.anytime\n"));
    let conn = rusqlite::Connection::open(out.join("oscillator_u2.db")).unwrap();
    let mut csv = csv::Reader::from_path(out.join("trials.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    assert_eq!(count(&conn, "SELECT count(*) FROM runs"), rows.len() as i64);
    // Run by run, in order: planner, seed, solved, best cost.
    let mut st = conn
        .prepare(
            "SELECT experiments.name, plannerConfigs.name, runs.seed, runs.solved, runs.best_cost, runs.steps \
             FROM runs JOIN experiments ON experiments.id = runs.experimentid \
             JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid ORDER BY runs.id",
        )
        .unwrap();
    let db_rows: Vec<DbRun> = st
        .query_map([], |r| {
            Ok((
                r.get(0)?,
                r.get(1)?,
                r.get(2)?,
                r.get(3)?,
                r.get(4)?,
                r.get(5)?,
            ))
        })
        .unwrap()
        .map(Result::unwrap)
        .collect();
    for (csv_row, db) in rows.iter().zip(&db_rows) {
        assert_eq!(
            db.0,
            format!("oscillator_u2.{}", &csv_row[col("experiment")])
        );
        assert_eq!(db.1, &csv_row[col("planner")]);
        assert_eq!(db.2, &csv_row[col("seed")]);
        assert_eq!(db.3 == 1, &csv_row[col("success")] == "true");
        let best: Option<f64> = csv_row[col("best_cost")].parse().ok();
        assert_eq!(db.4, best);
        assert_eq!(db.5, csv_row[col("best_steps")].parse().ok());
    }
    // Progress: one row per distinct time of each trial's improvements (anytime.csv), the
    // costs falling within a run.
    let improvements = csv::Reader::from_path(out.join("anytime.csv"))
        .unwrap()
        .records()
        .count() as i64;
    let progress = count(&conn, "SELECT count(*) FROM progress");
    assert!(
        progress > 0 && progress <= improvements,
        "{progress} of {improvements}"
    );
    assert_eq!(
        count(
            &conn,
            "SELECT count(*) FROM (SELECT runid, time FROM progress GROUP BY runid, time HAVING count(*) > 1)"
        ),
        0,
        "duplicate times in a run"
    );
    assert_eq!(
        count(
            &conn,
            "SELECT count(*) FROM progress a JOIN progress b ON a.runid = b.runid \
             AND a.time < b.time AND b.best_cost >= a.best_cost"
        ),
        0,
        "a best cost that does not fall"
    );
    // The problem file's horizon, step and bounds as experiment parameters.
    let (horizon, dt, umax): (f64, f64, f64) = conn
        .query_row(
            "SELECT horizon, dt, u0max FROM experiments WHERE id = 1",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
        )
        .unwrap();
    assert_eq!((horizon, dt, umax), (100.0, 0.1, 2.0));
    // Every planner config carries its resolved settings.
    let settings: String = conn
        .query_row(
            "SELECT settings FROM plannerConfigs WHERE name = 'sst'",
            [],
            |r| r.get(0),
        )
        .unwrap();
    for key in [
        "algorithm = sst\n",
        "max_iter = 100000\n",
        "sst.selection_radius = 1.0\n",
    ] {
        assert!(settings.contains(key), "{key} not in {settings}");
    }
    // The report lists the files.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let files: Vec<&str> = summary["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(files.contains(&"oscillator_u2.db"), "{files:?}");
}

#[test]
fn experiment_out_writes_the_log_and_database_of_its_trials() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("exp");
    run(bin()
        .args([
            "experiment",
            "oscillator",
            "single",
            "--trials",
            "4",
            "--planner",
            "paper",
            "--out",
        ])
        .arg(&out));
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, ["oscillator.0.single.log", "oscillator.db"]);
    let conn = rusqlite::Connection::open(Path::new(&out).join("oscillator.db")).unwrap();
    assert_eq!(count(&conn, "SELECT count(*) FROM runs"), 4);
    // No references were solved: the ratio columns are empty.
    assert_eq!(
        count(
            &conn,
            "SELECT count(*) FROM runs WHERE ratio_own IS NOT NULL"
        ),
        0
    );
    assert_eq!(count(&conn, "SELECT runcount FROM experiments"), 4);
}
