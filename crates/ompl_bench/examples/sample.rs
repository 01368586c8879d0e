//! Writes a sample benchmark in OMPL's formats, for the check against OMPL's own reader
//! (`.ci/ompl_check/check.sh`):
//!
//! ```text
//! cargo run -p ompl_bench --example sample -- DIR
//! ```
//!
//! writes `DIR/sample.<i>.<experiment>.log` (one per experiment, numbered in order), `DIR/sample.db` and
//! `DIR/sample.csv` (one row per run, the columns of `runs` plus `experiment` and `planner`).
//! Three experiments: two shaped like the project's (planner runs with anytime progress,
//! missing values for failed runs) and one of edge cases (non-finite and extreme reals,
//! extreme integers, non-ASCII text, a setup text without a final line break).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use ompl_bench::{
    Experiment, Parameter, ParameterValue, PlannerRuns, Property, PropertyKind, Value, ompl_date,
    run_column, write_db, write_log,
};

const STATUS: [&str; 4] = [
    "solved",
    "timeout",
    "goal unreachable",
    "integration failed",
];

fn main() -> ExitCode {
    let Some(dir) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: sample DIR");
        return ExitCode::from(2);
    };
    let experiments = [
        project_like("oscillator.random_starts", 12, 11),
        project_like("oscillator.anytime", 8, 29),
        edge_cases(),
    ];
    let written = (|| -> Result<(), Box<dyn std::error::Error>> {
        std::fs::create_dir_all(&dir)?;
        // Numbered so that a shell glob lists the logs in the experiments' order: the reader
        // must read them in the order `write_db` gets them.
        for (i, exp) in experiments.iter().enumerate() {
            write_log(exp, dir.join(format!("sample.{i}.{}.log", exp.name)))?;
        }
        write_db(&experiments, dir.join("sample.db"))?;
        std::fs::write(dir.join("sample.csv"), csv(&experiments))?;
        Ok(())
    })();
    match written {
        Ok(()) => {
            println!(
                "wrote {} experiments to {}",
                experiments.len(),
                dir.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// A deterministic generator (SplitMix64), so the sample is the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn run_properties() -> Vec<Property> {
    vec![
        Property::real("time"),
        Property::boolean("solved"),
        Property::enumeration("status", STATUS),
        Property::real("best cost"),
        Property::real("first cost"),
        Property::integer("iterations"),
        Property::integer("graph states"),
        Property::integer("steps"),
        Property::real("ratio own"),
        Property::real("polished cost"),
        Property::text("seed"),
    ]
}

fn progress_properties() -> Vec<Property> {
    vec![
        Property::real("time"),
        Property::real("best cost"),
        Property::integer("iterations"),
    ]
}

fn project_like(name: &str, runs: usize, seed: u64) -> Experiment {
    let mut rng = Rng(seed);
    let planners = [
        (
            "control_paper",
            vec![("prob_contr", "0.5"), ("goal_tol", "0.1")],
        ),
        (
            "control_sst",
            vec![("selection_radius", "1"), ("pruning_radius", "0.25")],
        ),
    ];
    let planners = planners
        .iter()
        .map(|(planner, settings)| planner_runs(planner, settings, runs, &mut rng))
        .collect();
    Experiment {
        name: name.to_owned(),
        host: "sample-host".to_owned(),
        date: ompl_date(1_767_225_600),
        library: "rrt-control".to_owned(),
        version: "0.1.0".to_owned(),
        setup: "problem oscillator\nx0 = (0, 0), goal (1, 1)\n".to_owned(),
        cpu_info: Some("2 cores\n".to_owned()),
        seed,
        time_limit: 10.0,
        memory_limit: 4096.0,
        run_count: u32::try_from(runs).unwrap_or(u32::MAX),
        total_time: 1.234_567_890_123_456_7,
        parameters: vec![
            Parameter::new("horizon", ParameterValue::Real(100.0)),
            Parameter::new("dt", ParameterValue::Real(0.1)),
            Parameter::new("u min", ParameterValue::Real(-3.0)),
            Parameter::new("u max", ParameterValue::Real(3.0)),
            Parameter::new("goal-tol", ParameterValue::Real(0.1)),
            Parameter::new("max iterations", ParameterValue::Integer(1000)),
            Parameter::new("integrator", ParameterValue::Text("exact".to_owned())),
            Parameter::new("x max", ParameterValue::Real(f64::INFINITY)),
        ],
        planners,
    }
}

fn planner_runs(name: &str, settings: &[(&str, &str)], runs: usize, rng: &mut Rng) -> PlannerRuns {
    let mut rows = Vec::with_capacity(runs);
    let mut progress = Vec::with_capacity(runs);
    for _ in 0..runs {
        let solved = rng.unit() < 0.8;
        let iterations = 200 + (rng.next() % 800) as i64;
        let time = iterations as f64 * 3.1e-6 * (1.0 + rng.unit());
        let first = 1.0 + 4.0 * rng.unit();
        let best = first * (0.3 + 0.7 * rng.unit());
        let seed = Value::Text(rng.next().to_string());
        let (history, row) = if solved {
            let history = anytime_history(time, first, best, iterations, rng);
            let row = vec![
                Value::Real(time),
                Value::Boolean(true),
                Value::Enum(0),
                Value::Real(best),
                Value::Real(first),
                Value::Integer(iterations),
                Value::Integer(iterations * 9 / 10),
                Value::Integer(10 + (rng.next() % 20) as i64),
                Value::Real(1.0 + 3.0 * rng.unit()),
                Value::Real(best * 0.4),
                seed,
            ];
            (history, row)
        } else {
            let history = vec![vec![
                Value::Real(0.0),
                Value::Real(f64::INFINITY),
                Value::Integer(0),
            ]];
            let row = vec![
                Value::Real(time),
                Value::Boolean(false),
                Value::Enum(1),
                Value::Missing,
                Value::Missing,
                Value::Integer(iterations),
                Value::Integer(iterations * 9 / 10),
                Value::Missing,
                Value::Missing,
                Value::Real(f64::NAN),
                seed,
            ];
            (history, row)
        };
        rows.push(row);
        progress.push(history);
    }
    PlannerRuns {
        name: name.to_owned(),
        settings: settings
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect(),
        run_properties: run_properties(),
        runs: rows,
        progress_properties: progress_properties(),
        progress,
    }
}

/// Improvements of one run: (time, best cost, iterations), unique increasing times; the
/// first row is before any solution (best cost inf, stored as NULL).
fn anytime_history(
    time: f64,
    first: f64,
    best: f64,
    iterations: i64,
    rng: &mut Rng,
) -> Vec<Vec<Value>> {
    let mut rows = vec![vec![
        Value::Real(0.0),
        Value::Real(f64::INFINITY),
        Value::Integer(0),
    ]];
    let improvements = 1 + rng.next() % 5;
    for k in 0..improvements {
        let fraction = (k + 1) as f64 / improvements as f64;
        rows.push(vec![
            Value::Real(time * fraction),
            Value::Real(first + (best - first) * fraction),
            Value::Integer((iterations as f64 * fraction) as i64),
        ]);
    }
    rows
}

fn edge_cases() -> Experiment {
    let properties = vec![
        Property::real("value"),
        Property::integer("count"),
        Property::boolean("flag"),
        Property::enumeration("status", STATUS),
        Property::text("note"),
        Property::real("a b c"),
    ];
    let reals = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        5e-324,
        f64::MIN_POSITIVE,
        f64::MAX,
        -0.0,
        0.1 + 0.2,
        1.0 / 3.0,
        -123_456.789e-300,
        9_007_199_254_740_993.0,
        1e16,
    ];
    let integers = [i64::MIN, i64::MAX, 0, -1, 1 << 53, 42];
    let runs: Vec<Vec<Value>> = reals
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            vec![
                Value::Real(x),
                Value::Integer(integers[i % integers.len()]),
                Value::Boolean(i % 2 == 0),
                Value::Enum(i % STATUS.len()),
                Value::Text(["x;y", "ünïcödé", "12345678901234567890", "0.10"][i % 4].to_owned()),
                if i % 3 == 0 {
                    Value::Missing
                } else {
                    Value::Real(-x)
                },
            ]
        })
        .collect();
    let progress = reals
        .iter()
        .map(|&x| {
            vec![
                vec![Value::Real(0.0), Value::Real(x)],
                vec![Value::Real(1e-9), Value::Missing],
            ]
        })
        .collect();
    Experiment {
        name: "edge_cases".to_owned(),
        host: "sample-host".to_owned(),
        date: ompl_date(0),
        library: "rrt-control".to_owned(),
        version: "0.1.0".to_owned(),
        setup: "a setup text\nwithout a final line break".to_owned(),
        cpu_info: None,
        seed: u64::MAX,
        time_limit: f64::INFINITY,
        memory_limit: 0.1 + 0.2,
        run_count: 0,
        total_time: 5e-324,
        parameters: vec![
            Parameter::new("horizon", ParameterValue::Real(1e-300)),
            Parameter::new("x max", ParameterValue::Real(f64::NEG_INFINITY)),
            Parameter::new("weird", ParameterValue::Real(f64::NAN)),
            Parameter::new("flag", ParameterValue::Boolean(true)),
            Parameter::new(
                "integrator",
                ParameterValue::Text("ünïcödé a=b, c=d".to_owned()),
            ),
        ],
        planners: vec![
            PlannerRuns {
                name: "control_paper".to_owned(),
                settings: vec![
                    ("prob_contr".to_owned(), "0.5".to_owned()),
                    ("goal_tol".to_owned(), "0.1".to_owned()),
                ],
                run_properties: properties.clone(),
                runs,
                progress_properties: vec![Property::real("time"), Property::real("z value")],
                progress,
            },
            PlannerRuns {
                name: "planner with spaces ✓".to_owned(),
                settings: vec![("key; with = signs".to_owned(), "välue".to_owned())],
                run_properties: vec![Property::real("time"), Property::boolean("solved")],
                runs: vec![],
                progress_properties: vec![],
                progress: vec![],
            },
        ],
    }
}

/// One row per run: experiment, planner, then the run columns (Rust's own spelling of
/// values, as a CSV writer would give them: `NaN`, `inf`, `true`).
fn csv(experiments: &[Experiment]) -> String {
    let mut columns: Vec<String> = Vec::new();
    for exp in experiments {
        for planner in &exp.planners {
            for p in &planner.run_properties {
                let column = run_column(&p.name);
                if !columns.contains(&column) {
                    columns.push(column);
                }
            }
        }
    }
    let mut out = format!("experiment,planner,{}\n", columns.join(","));
    for exp in experiments {
        for planner in &exp.planners {
            for run in &planner.runs {
                let mut cells = vec![String::new(); columns.len()];
                for (p, value) in planner.run_properties.iter().zip(run) {
                    let column = run_column(&p.name);
                    if let Some(k) = columns.iter().position(|c| *c == column) {
                        cells[k] = cell(&p.kind, value);
                    }
                }
                let _ = writeln!(
                    out,
                    "{},{},{}",
                    quote(&exp.name),
                    quote(&planner.name),
                    cells.join(",")
                );
            }
        }
    }
    out
}

fn cell(kind: &PropertyKind, value: &Value) -> String {
    match (kind, value) {
        (_, Value::Missing) => String::new(),
        (_, Value::Real(x)) => format!("{x:?}"),
        (_, Value::Integer(i)) => i.to_string(),
        (_, Value::Boolean(b)) => b.to_string(),
        (_, Value::Enum(i)) => i.to_string(),
        (_, Value::Text(t)) => quote(t),
    }
}

fn quote(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}
