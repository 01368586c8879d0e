//! The log: parsed back with a parser written after OMPL's reader, it gives back every value
//! of the input, in OMPL's order.

mod common;

use ompl_bench::{
    Error, ParameterValue, Problem, Property, PropertyKind, Value, render_log, write_log,
};

#[test]
fn log_reads_back_every_value_in_ompls_order() {
    let exp = common::experiment("oscillator.random_starts");
    let log = common::parse(&render_log(&exp).unwrap());

    assert_eq!(
        (log.library.as_str(), log.version.as_str()),
        ("rrt-control", "0.1.0")
    );
    assert_eq!(log.name, "oscillator.random_starts");
    assert_eq!(log.host, "host-1");
    assert_eq!(log.date, "2026-01-02 03:04:05");
    assert_eq!(
        log.setup, "line one\nline two\n",
        "the block gets its final line break"
    );
    assert_eq!(log.cpu_info.as_deref(), Some("cpu\n"));
    assert_eq!(log.seed, "18446744073709551615");
    assert_eq!(log.time_limit, 10.0);
    assert_eq!(log.memory_limit, 4096.5);
    assert_eq!(log.run_count, 3);
    assert_eq!(log.total_time.to_bits(), (0.1f64 + 0.2).to_bits());

    // Parameters sorted by "name TYPE", values spelled as OMPL does.
    let parameters: Vec<_> = log
        .parameters
        .iter()
        .map(|(n, t, v)| format!("{n} {t} = {v}"))
        .collect();
    assert_eq!(
        parameters,
        [
            "fixed horizon BOOLEAN = 0",
            "horizon REAL = 100",
            "integrator TEXT = exact",
            "max iterations INTEGER = 1000",
            "u-max REAL = 3",
            "x max REAL = inf",
        ]
    );
    assert_eq!(log.enums, [vec!["status", "solved", "timeout"]]);

    assert_eq!(log.planners.len(), 2);
    for (planner, parsed) in exp.planners.iter().zip(&log.planners) {
        assert_eq!(parsed.name, planner.name);
        // Properties sorted by "name TYPE"; every field reads back as its value.
        let mut expected: Vec<_> = planner
            .run_properties
            .iter()
            .map(|p| (p.name.clone(), p.kind.sql_type().to_owned()))
            .collect();
        expected.sort_by_key(|(n, t)| format!("{n} {t}"));
        assert_eq!(parsed.properties, expected);
        assert_eq!(parsed.runs.len(), planner.runs.len());
        for (run, fields) in planner.runs.iter().zip(&parsed.runs) {
            assert_eq!(fields.len(), run.len());
            for (property, value) in planner.run_properties.iter().zip(run) {
                let k = parsed
                    .properties
                    .iter()
                    .position(|(n, _)| *n == property.name)
                    .unwrap();
                assert!(
                    common::field_matches(&property.kind, &fields[k], value),
                    "{}: {:?} for {value:?}",
                    property.name,
                    fields[k]
                );
            }
        }
    }

    let paper = &log.planners[0];
    assert_eq!(paper.settings, ["goal_tol = 0.1", "prob_contr = 0.5"]);
    // Columns: best cost, graph states, seed, solved, status, time.
    assert_eq!(paper.runs[1][0], "", "missing best cost is an empty field");
    assert_eq!(paper.runs[2][0], "inf");
    assert_eq!(paper.runs[2][5], "-inf");
    assert_eq!(paper.runs[1][5], "1.5e-7");
    assert_eq!(
        paper.runs[0][3..5],
        ["1", "0"],
        "booleans and enums as integers"
    );
    assert_eq!(
        paper.progress_properties,
        [
            ("best cost".to_owned(), "REAL".to_owned()),
            ("iterations".to_owned(), "INTEGER".to_owned()),
            ("time".to_owned(), "REAL".to_owned()),
        ]
    );
    assert_eq!(
        paper.progress,
        [
            vec![vec!["inf", "0", "0"], vec!["2.5", "90", "0.125"]],
            vec![],
            vec![vec!["nan", "", "1e-9"]],
        ]
    );
    let sst = &log.planners[1];
    assert!(sst.settings.is_empty());
    assert!(
        sst.progress_properties.is_empty(),
        "no progress section without progress properties"
    );
}

#[test]
fn the_first_lines_are_ompls() {
    let text = render_log(&common::experiment("e")).unwrap();
    let head: Vec<&str> = text.lines().take(10).collect();
    assert_eq!(
        head,
        [
            "rrt-control version 0.1.0",
            "Experiment e",
            "6 experiment properties",
            "fixed horizon BOOLEAN = 0",
            "horizon REAL = 100",
            "integrator TEXT = exact",
            "max iterations INTEGER = 1000",
            "u-max REAL = 3",
            "x max REAL = inf",
            "Running on host-1",
        ]
    );
    assert!(text.contains(
        "\n0.30000000000000004 seconds spent to collect the data\n1 enum type\nstatus|solved|timeout\n2 planners\ncontrol_paper\n2 common properties\n"
    ));
    assert!(text.contains("\n1 runs\n18; 2; \n.\n"), "{text}");
    assert!(text.ends_with(".\n"));
}

#[test]
fn no_cpu_block_without_cpu_info_and_no_progress_without_runs() {
    let mut exp = common::experiment("e");
    exp.cpu_info = None;
    exp.planners[0].runs.clear();
    exp.planners[0].progress.clear();
    let text = render_log(&exp).unwrap();
    assert_eq!(text.matches("<<<|").count(), 1);
    let log = common::parse(&text);
    assert_eq!(log.cpu_info, None);
    assert!(log.planners[0].progress_properties.is_empty());
}

fn problem(result: Result<String, Error>) -> Problem {
    match result {
        Err(Error::Invalid { problem, .. }) => problem,
        other => panic!("expected an invalid-input error, got {other:?}"),
    }
}

#[test]
fn input_the_reader_would_misread_is_an_error() {
    let base = common::experiment("e");

    let mut exp = base.clone();
    exp.name = "two words".to_owned();
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::NotOneWord { field: "name", .. }
    ));

    let mut exp = base.clone();
    exp.setup = "ok\n|>>> ends early\n".to_owned();
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::BadText { field: "setup", .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].run_properties[3] = Property::real("best-cost");
    assert!(matches!(problem(render_log(&exp)), Problem::BadName { .. }));

    let mut exp = base.clone();
    exp.planners[0].run_properties[3] = Property::real("order");
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::NotAnIdentifier { .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].run_properties[3] = Property::boolean("solved");
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::DuplicateColumn { .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].run_properties[3] = Property::real("Solved");
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::ConflictingColumn { .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].run_properties[3] = Property::real("plannerid");
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::ReservedColumn { .. }
    ));

    let mut exp = base.clone();
    exp.parameters[0].name = "seed".to_owned();
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::ReservedColumn {
            table: "experiments",
            ..
        }
    ));

    let mut exp = base.clone();
    exp.planners[0].runs[0].pop();
    assert_eq!(
        problem(render_log(&exp)),
        Problem::ValueCount {
            expected: 6,
            got: 5
        }
    );

    let mut exp = base.clone();
    exp.planners[0].runs[0][4] = Value::Real(1.0);
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::KindMismatch { .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].runs[0][2] = Value::Enum(2);
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::EnumOutOfRange {
            labels: 2,
            index: 2,
            ..
        }
    ));

    let mut exp = base.clone();
    exp.planners[0].runs[0][5] = Value::Text("a; b".to_owned());
    assert!(matches!(problem(render_log(&exp)), Problem::BadText { .. }));

    let mut exp = base.clone();
    exp.planners[0].runs[0][5] = Value::Text("nan".to_owned());
    assert!(matches!(problem(render_log(&exp)), Problem::BadText { .. }));

    let mut exp = base.clone();
    exp.planners[0].progress[0][1][0] = Value::Real(0.0);
    assert_eq!(
        problem(render_log(&exp)),
        Problem::DuplicateProgressTime { time: 0.0 }
    );

    let mut exp = base.clone();
    exp.planners[0].progress[0][1][0] = Value::Real(-0.0);
    assert!(
        matches!(
            problem(render_log(&exp)),
            Problem::DuplicateProgressTime { .. }
        ),
        "-0 and 0 are the same key to SQLite"
    );

    let mut exp = base.clone();
    exp.planners[0].progress[0][1][0] = Value::Real(f64::INFINITY);
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::BadProgressTime { .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].progress.pop();
    assert_eq!(
        problem(render_log(&exp)),
        Problem::ProgressRunCount {
            expected: 3,
            got: 2
        }
    );

    let mut exp = base.clone();
    exp.planners[0].progress_properties[0] = Property::real("elapsed");
    assert_eq!(problem(render_log(&exp)), Problem::NoProgressTime);

    let mut exp = base.clone();
    exp.planners[1].run_properties[1] = Property::real("steps");
    exp.planners[0].run_properties[4] = Property::integer("steps");
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::ConflictingColumn { .. }
    ));

    let mut exp = base.clone();
    exp.planners[1].run_properties[1] = Property::enumeration("status", ["a"]);
    exp.planners[1].runs[0][1] = Value::Enum(0);
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::ConflictingEnum { .. }
    ));

    let mut exp = base.clone();
    exp.planners[0].run_properties[2].kind =
        PropertyKind::Enum(vec!["a|b".to_owned(), "c".to_owned()]);
    assert!(matches!(problem(render_log(&exp)), Problem::BadText { .. }));

    let mut exp = base.clone();
    exp.parameters[4].value = ParameterValue::Text("a = b".to_owned());
    assert!(matches!(problem(render_log(&exp)), Problem::BadText { .. }));

    let mut exp = base;
    exp.planners[0]
        .settings
        .push(("goal_tol".to_owned(), "0.2".to_owned()));
    assert!(matches!(
        problem(render_log(&exp)),
        Problem::DuplicateSetting { .. }
    ));
}

#[test]
fn write_log_replaces_the_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub").join("e.log");
    write_log(&common::experiment("e"), &path).unwrap();
    let first = std::fs::read_to_string(&path).unwrap();
    assert_eq!(first, render_log(&common::experiment("e")).unwrap());
    write_log(&common::experiment("f"), &path).unwrap();
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("Experiment f\n")
    );
    let entries: Vec<_> = std::fs::read_dir(path.parent().unwrap()).unwrap().collect();
    assert_eq!(entries.len(), 1, "no temporary file is left");

    // Invalid input writes nothing and keeps the old file.
    let mut bad = common::experiment("g");
    bad.host = String::new();
    assert!(write_log(&bad, &path).is_err());
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("Experiment f\n")
    );
}
