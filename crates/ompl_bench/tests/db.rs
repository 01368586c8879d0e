//! The database, read back with rusqlite: tables, columns, stored values and storage classes
//! as OMPL's reader leaves them.

mod common;

use ompl_bench::{Error, Experiment, write_db};
use rusqlite::Connection;
use rusqlite::types::Value as Sql;

fn two_experiments() -> Vec<Experiment> {
    let first = common::experiment("oscillator.random_starts");
    let mut second = common::experiment("oscillator.anytime");
    // Same paper config (shared row), a different sst config (a row of its own).
    second.planners[1]
        .settings
        .push(("selection_radius".to_owned(), "1".to_owned()));
    vec![first, second]
}

fn written(exps: &[Experiment]) -> (tempfile::TempDir, Connection) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.db");
    write_db(exps, &path).unwrap();
    let conn = Connection::open(&path).unwrap();
    (dir, conn)
}

fn rows(conn: &Connection, sql: &str) -> Vec<Vec<Sql>> {
    let mut statement = conn.prepare(sql).unwrap();
    let n = statement.column_count();
    statement
        .query_map([], |row| (0..n).map(|i| row.get::<_, Sql>(i)).collect())
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

fn columns(conn: &Connection, table: &str) -> Vec<(String, String)> {
    rows(conn, &format!("PRAGMA table_info({table})"))
        .into_iter()
        .map(|r| match (&r[1], &r[2]) {
            (Sql::Text(name), Sql::Text(kind)) => (name.clone(), kind.clone()),
            other => panic!("{other:?}"),
        })
        .collect()
}

fn names(columns: &[(String, String)]) -> Vec<&str> {
    columns.iter().map(|(n, _)| n.as_str()).collect()
}

fn text(s: &str) -> Sql {
    Sql::Text(s.to_owned())
}

#[test]
fn schema_is_the_readers() {
    let (_dir, conn) = written(&two_experiments());
    let objects = rows(
        &conn,
        "SELECT type, name FROM sqlite_master ORDER BY type, name",
    );
    let objects: Vec<String> = objects
        .iter()
        .map(|r| format!("{:?} {:?}", r[0], r[1]))
        .collect();
    assert_eq!(
        objects,
        [
            r#"Text("index") Text("sqlite_autoindex_enums_1")"#,
            r#"Text("index") Text("sqlite_autoindex_progress_1")"#,
            r#"Text("table") Text("enums")"#,
            r#"Text("table") Text("experiments")"#,
            r#"Text("table") Text("plannerConfigs")"#,
            r#"Text("table") Text("progress")"#,
            r#"Text("table") Text("runs")"#,
            r#"Text("table") Text("sqlite_sequence")"#,
            r#"Text("view") Text("bestPlannerConfigs")"#,
            r#"Text("view") Text("bestPlannerConfigsPerExperiment")"#,
        ]
    );
    let experiments = columns(&conn, "experiments");
    assert_eq!(
        names(&experiments),
        [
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
            // parameters: spaces dropped, `-` made `_`, added in sorted order
            "fixedhorizon",
            "horizon",
            "integrator",
            "maxiterations",
            "u_max",
            "xmax",
        ]
    );
    let types: Vec<&str> = experiments[12..].iter().map(|(_, t)| t.as_str()).collect();
    assert_eq!(
        types,
        ["BOOLEAN", "REAL", "TEXT", "INTEGER", "REAL", "REAL"]
    );

    // Run columns in log order (sorted by "name TYPE") as first seen, words joined by `_`.
    let runs = columns(&conn, "runs");
    assert_eq!(
        runs.iter()
            .map(|(n, t)| format!("{n} {t}"))
            .collect::<Vec<_>>(),
        [
            "id INTEGER",
            "experimentid INTEGER",
            "plannerid INTEGER",
            "best_cost REAL",
            "graph_states INTEGER",
            "seed TEXT",
            "solved BOOLEAN",
            "status ENUM",
            "time REAL",
            "steps INTEGER",
        ]
    );
    assert_eq!(
        names(&columns(&conn, "progress")),
        ["runid", "time", "best_cost", "iterations"]
    );
}

#[test]
fn values_are_stored_as_the_reader_stores_them() {
    let (_dir, conn) = written(&two_experiments());
    let experiment = &rows(&conn, "SELECT * FROM experiments ORDER BY id")[0];
    assert_eq!(
        experiment,
        &[
            Sql::Integer(1),
            text("oscillator.random_starts"),
            Sql::Real(0.1 + 0.2),
            Sql::Real(10.0),
            Sql::Real(4096.5),
            Sql::Integer(3),
            text("rrt-control 0.1.0"),
            text("host-1"),
            text("cpu\n"),
            text("2026-01-02 03:04:05"),
            text("18446744073709551615"),
            text("line one\nline two\n"),
            Sql::Integer(0),
            Sql::Real(100.0),
            text("exact"),
            Sql::Integer(1000),
            Sql::Real(3.0),
            text("inf"), // the reader keeps a parameter's text; SQLite keeps `inf` as text
        ]
    );

    assert_eq!(
        rows(&conn, "SELECT * FROM plannerConfigs ORDER BY id"),
        [
            vec![
                Sql::Integer(1),
                text("control_paper"),
                text("goal_tol = 0.1\n;prob_contr = 0.5\n;")
            ],
            vec![Sql::Integer(2), text("control_sst"), text("")],
            vec![
                Sql::Integer(3),
                text("control_sst"),
                text("selection_radius = 1\n;")
            ],
        ]
    );
    assert_eq!(
        rows(&conn, "SELECT * FROM enums ORDER BY rowid"),
        [
            vec![text("status"), Sql::Integer(0), text("solved")],
            vec![text("status"), Sql::Integer(1), text("timeout")],
        ],
        "an enum is stored once, by its first experiment"
    );

    let runs = rows(
        &conn,
        "SELECT id, experimentid, plannerid, best_cost, graph_states, seed, solved, status, \
         time, steps, typeof(time) FROM runs ORDER BY id",
    );
    assert_eq!(runs.len(), 8);
    assert_eq!(
        runs[0],
        [
            Sql::Integer(1),
            Sql::Integer(1),
            Sql::Integer(1),
            Sql::Real(1.0 / 3.0),
            Sql::Integer(812),
            text("13830413928045401970"),
            Sql::Integer(1),
            Sql::Integer(0),
            Sql::Real(0.25),
            Sql::Null,
            text("real"),
        ]
    );
    // Missing and +inf are NULL, -inf is the text `-inf`; a TEXT column keeps digits as text.
    assert_eq!(runs[1][3], Sql::Null);
    assert_eq!(runs[1][5], text("7"));
    assert_eq!(runs[1][8], Sql::Real(1.5e-7));
    assert_eq!(runs[2][3], Sql::Null);
    assert_eq!(runs[2][4], Sql::Integer(i64::MAX));
    assert_eq!(runs[2][5], Sql::Null);
    assert_eq!(runs[2][8], text("-inf"));
    assert_eq!(runs[2][10], text("text"));
    assert_eq!(
        runs[3][..4],
        [Sql::Integer(4), Sql::Integer(1), Sql::Integer(2), Sql::Null]
    );
    assert_eq!(runs[3][9], Sql::Integer(18));
    // The second experiment's runs: the shared paper config, then the new sst config.
    assert_eq!(runs[4][1..3], [Sql::Integer(2), Sql::Integer(1)]);
    assert_eq!(runs[7][1..3], [Sql::Integer(2), Sql::Integer(3)]);

    assert_eq!(
        rows(&conn, "SELECT * FROM progress ORDER BY rowid"),
        [
            vec![Sql::Integer(1), Sql::Real(0.0), Sql::Null, Sql::Integer(0)],
            vec![
                Sql::Integer(1),
                Sql::Real(0.125),
                Sql::Real(2.5),
                Sql::Integer(90)
            ],
            vec![Sql::Integer(3), Sql::Real(1e-9), Sql::Null, Sql::Null],
            vec![Sql::Integer(5), Sql::Real(0.0), Sql::Null, Sql::Integer(0)],
            vec![
                Sql::Integer(5),
                Sql::Real(0.125),
                Sql::Real(2.5),
                Sql::Integer(90)
            ],
            vec![Sql::Integer(7), Sql::Real(1e-9), Sql::Null, Sql::Null],
        ]
    );
    assert_eq!(
        rows(
            &conn,
            "SELECT name, seq FROM sqlite_sequence ORDER BY rowid"
        ),
        [
            vec![text("experiments"), Sql::Integer(2)],
            vec![text("plannerConfigs"), Sql::Integer(3)],
            vec![text("runs"), Sql::Integer(8)],
        ]
    );
}

#[test]
fn views_rank_the_planner_configs() {
    let (_dir, conn) = written(&two_experiments());
    // Solved fraction per config over both experiments: paper 1/3, sst no `solved` (NULL).
    let best = rows(
        &conn,
        "SELECT plannerid, avg_solved FROM bestPlannerConfigs",
    );
    assert_eq!(best.len(), 2, "one row per planner name");
    assert_eq!(best[0], [Sql::Integer(1), Sql::Real(1.0 / 3.0)]);
    let per_experiment = rows(
        &conn,
        "SELECT plannerid, experimentid FROM bestPlannerConfigsPerExperiment",
    );
    assert_eq!(per_experiment.len(), 4);
}

#[test]
fn parameters_of_later_experiments_add_columns() {
    let mut exps = two_experiments();
    exps[1].parameters.push(ompl_bench::Parameter::new(
        "goal tol",
        ompl_bench::ParameterValue::Real(f64::NAN),
    ));
    let (_dir, conn) = written(&exps);
    let experiments = columns(&conn, "experiments");
    assert_eq!(experiments.last().unwrap().0, "goaltol");
    let goal_tol = rows(&conn, "SELECT goaltol FROM experiments ORDER BY id");
    assert_eq!(goal_tol, [vec![Sql::Null], vec![text("nan")]]);
}

#[test]
fn the_file_is_replaced_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.db");
    std::fs::write(&path, b"old contents").unwrap();
    write_db(&two_experiments(), &path).unwrap();
    let conn = Connection::open(&path).unwrap();
    assert_eq!(
        rows(&conn, "SELECT COUNT(*) FROM runs"),
        [vec![Sql::Integer(8)]]
    );
    drop(conn);

    // Inconsistent input: an error naming the column, the old file untouched.
    let mut exps = two_experiments();
    exps[1].planners[1].run_properties[1] = ompl_bench::Property::real("steps");
    exps[1].planners[1].runs[0][1] = ompl_bench::Value::Real(18.0);
    let err = write_db(&exps, &path).unwrap_err();
    assert!(
        matches!(err, Error::Invalid { .. }) && err.to_string().contains("`steps`"),
        "{err}"
    );
    let conn = Connection::open(&path).unwrap();
    assert_eq!(
        rows(&conn, "SELECT COUNT(*) FROM runs"),
        [vec![Sql::Integer(8)]]
    );
    drop(conn);

    // A target that cannot be replaced: an error, and no temporary file left behind.
    let blocked = dir.path().join("blocked.db");
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("inside"), b"x").unwrap();
    assert!(matches!(
        write_db(&two_experiments(), &blocked),
        Err(Error::Io { .. })
    ));
    let mut left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(left, ["bench.db", "blocked.db"]);
}
