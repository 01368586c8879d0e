//! Shared by the tests: a small benchmark and a parser of the log, written after OMPL's
//! reader (`readBenchmarkLog`): the same line tests and splits.

#![allow(dead_code)]

use ompl_bench::{
    Experiment, Parameter, ParameterValue, PlannerRuns, Property, PropertyKind, Value,
};

/// Two planners (one with progress), every kind of property, missing and non-finite values.
pub fn experiment(name: &str) -> Experiment {
    Experiment {
        name: name.to_owned(),
        host: "host-1".to_owned(),
        date: "2026-01-02 03:04:05".to_owned(),
        library: "rrt-control".to_owned(),
        version: "0.1.0".to_owned(),
        setup: "line one\nline two".to_owned(),
        cpu_info: Some("cpu\n".to_owned()),
        seed: 18_446_744_073_709_551_615,
        time_limit: 10.0,
        memory_limit: 4096.5,
        run_count: 3,
        total_time: 0.1 + 0.2,
        parameters: vec![
            Parameter::new("horizon", ParameterValue::Real(100.0)),
            Parameter::new("u-max", ParameterValue::Real(3.0)),
            Parameter::new("max iterations", ParameterValue::Integer(1000)),
            Parameter::new("fixed horizon", ParameterValue::Boolean(false)),
            Parameter::new("integrator", ParameterValue::Text("exact".to_owned())),
            Parameter::new("x max", ParameterValue::Real(f64::INFINITY)),
        ],
        planners: vec![
            PlannerRuns {
                name: "control_paper".to_owned(),
                settings: vec![
                    ("prob_contr".to_owned(), "0.5".to_owned()),
                    ("goal_tol".to_owned(), "0.1".to_owned()),
                ],
                run_properties: vec![
                    Property::real("time"),
                    Property::boolean("solved"),
                    Property::enumeration("status", ["solved", "timeout"]),
                    Property::real("best cost"),
                    Property::integer("graph states"),
                    Property::text("seed"),
                ],
                runs: vec![
                    vec![
                        Value::Real(0.25),
                        Value::Boolean(true),
                        Value::Enum(0),
                        Value::Real(1.0 / 3.0),
                        Value::Integer(812),
                        Value::Text("13830413928045401970".to_owned()),
                    ],
                    vec![
                        Value::Real(1.5e-7),
                        Value::Boolean(false),
                        Value::Enum(1),
                        Value::Missing,
                        Value::Integer(-7),
                        Value::Text("7".to_owned()),
                    ],
                    vec![
                        Value::Real(f64::NEG_INFINITY),
                        Value::Boolean(false),
                        Value::Enum(1),
                        Value::Real(f64::INFINITY),
                        Value::Integer(i64::MAX),
                        Value::Missing,
                    ],
                ],
                progress_properties: vec![
                    Property::real("time"),
                    Property::real("best cost"),
                    Property::integer("iterations"),
                ],
                progress: vec![
                    vec![
                        vec![
                            Value::Real(0.0),
                            Value::Real(f64::INFINITY),
                            Value::Integer(0),
                        ],
                        vec![Value::Real(0.125), Value::Real(2.5), Value::Integer(90)],
                    ],
                    vec![],
                    vec![vec![
                        Value::Real(1e-9),
                        Value::Real(f64::NAN),
                        Value::Missing,
                    ]],
                ],
            },
            PlannerRuns {
                name: "control_sst".to_owned(),
                settings: vec![],
                run_properties: vec![Property::real("time"), Property::integer("steps")],
                runs: vec![vec![Value::Real(2.0), Value::Integer(18)]],
                progress_properties: vec![],
                progress: vec![],
            },
        ],
    }
}

/// The parts of a log, as text, after the reader's splitting.
#[derive(Debug, Default)]
pub struct Log {
    pub library: String,
    pub version: String,
    pub name: String,
    /// (name words, type, value)
    pub parameters: Vec<(String, String, String)>,
    pub host: String,
    pub date: String,
    pub setup: String,
    pub cpu_info: Option<String>,
    pub seed: String,
    pub time_limit: f64,
    pub memory_limit: f64,
    pub run_count: i64,
    pub total_time: f64,
    pub enums: Vec<Vec<String>>,
    pub planners: Vec<PlannerLog>,
}

#[derive(Debug, Default)]
pub struct PlannerLog {
    pub name: String,
    pub settings: Vec<String>,
    /// (name, type) per property
    pub properties: Vec<(String, String)>,
    pub runs: Vec<Vec<String>>,
    pub progress_properties: Vec<(String, String)>,
    pub progress: Vec<Vec<Vec<String>>>,
}

struct Lines<'a> {
    lines: Vec<&'a str>,
    at: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> &'a str {
        let line = self.lines.get(self.at).copied().expect("log ends early");
        self.at += 1;
        line
    }

    fn peek(&self) -> &'a str {
        self.lines.get(self.at).copied().unwrap_or("")
    }

    /// A line `<count> <words...>`: the count.
    fn count(&mut self, words: &str) -> usize {
        let line = self.next();
        let (n, rest) = line.split_once(' ').expect("count line");
        assert_eq!(rest, words, "line {line:?}");
        n.parse().expect("count")
    }

    /// A line `<value> <words...>`: the value.
    fn value(&mut self, words: &str) -> &'a str {
        let line = self.next();
        let (value, rest) = line.split_once(' ').expect("value line");
        assert_eq!(rest, words, "line {line:?}");
        value
    }

    fn prefixed(&mut self, prefix: &str) -> &'a str {
        let line = self.next();
        line.strip_prefix(prefix)
            .unwrap_or_else(|| panic!("{line:?} lacks {prefix:?}"))
    }

    fn block(&mut self) -> String {
        assert_eq!(self.next(), "<<<|");
        let mut text = String::new();
        loop {
            let line = self.next();
            if let Some(rest) = line.strip_prefix("|>>>") {
                assert_eq!(rest, "", "text after |>>>");
                return text;
            }
            text.push_str(line);
            text.push('\n');
        }
    }

    fn property(&mut self) -> (String, String) {
        let line = self.next();
        let (name, kind) = line.rsplit_once(' ').expect("property line");
        (name.to_owned(), kind.to_owned())
    }
}

/// Parses a log written by `render_log`; panics where the reader would fail.
pub fn parse(text: &str) -> Log {
    assert!(text.ends_with('\n'), "the last line must end");
    let mut lines = Lines {
        lines: text.split_terminator('\n').collect(),
        at: 0,
    };
    let mut log = Log::default();
    let version: Vec<&str> = lines.next().split(' ').collect();
    assert_eq!(version.len(), 3);
    assert_eq!(version[1], "version");
    log.library = version[0].to_owned();
    log.version = version[2].to_owned();
    log.name = lines.prefixed("Experiment ").to_owned();
    for _ in 0..lines.count("experiment properties") {
        let (key, value) = lines.next().split_once(" = ").expect("parameter line");
        let (name, kind) = key.rsplit_once(' ').expect("parameter type");
        log.parameters
            .push((name.to_owned(), kind.to_owned(), value.to_owned()));
    }
    log.host = lines.prefixed("Running on ").to_owned();
    log.date = lines.prefixed("Starting at ").to_owned();
    log.setup = lines.block();
    if lines.peek() == "<<<|" {
        log.cpu_info = Some(lines.block());
    }
    log.seed = lines.value("is the random seed").to_owned();
    log.time_limit = lines.value("seconds per run").parse().expect("real");
    log.memory_limit = lines.value("MB per run").parse().expect("real");
    log.run_count = lines.value("runs per planner").parse().expect("int");
    log.total_time = lines
        .value("seconds spent to collect the data")
        .parse()
        .expect("real");
    for _ in 0..lines.count("enum type") {
        log.enums
            .push(lines.next().split('|').map(str::to_owned).collect());
    }
    for _ in 0..lines.count("planners") {
        let mut planner = PlannerLog {
            name: lines.next().to_owned(),
            ..PlannerLog::default()
        };
        for _ in 0..lines.count("common properties") {
            planner.settings.push(lines.next().to_owned());
        }
        for _ in 0..lines.count("properties for each run") {
            planner.properties.push(lines.property());
        }
        for _ in 0..lines.count("runs") {
            let line = lines.next();
            let fields: Vec<&str> = line.split("; ").collect();
            assert_eq!(
                fields.last(),
                Some(&""),
                "run line {line:?} must end with `; `"
            );
            planner.runs.push(
                fields[..fields.len() - 1]
                    .iter()
                    .map(|s| (*s).to_owned())
                    .collect(),
            );
        }
        if lines.peek() != "." {
            for _ in 0..lines.count("progress properties for each run") {
                planner.progress_properties.push(lines.property());
            }
            for _ in 0..lines.count("runs") {
                let line = lines.next();
                let samples: Vec<&str> = line.split(';').collect();
                assert_eq!(samples.last(), Some(&""), "progress line {line:?}");
                let rows = samples[..samples.len() - 1]
                    .iter()
                    .map(|sample| {
                        let fields: Vec<&str> = sample.split(',').collect();
                        assert_eq!(fields.last(), Some(&""), "sample {sample:?}");
                        fields[..fields.len() - 1]
                            .iter()
                            .map(|s| (*s).to_owned())
                            .collect()
                    })
                    .collect();
                planner.progress.push(rows);
            }
        }
        assert_eq!(lines.next(), ".");
        log.planners.push(planner);
    }
    assert_eq!(lines.at, lines.lines.len(), "text after the last planner");
    log
}

/// Whether a field of the log reads back as `value` of `kind`: reals to the same bits.
pub fn field_matches(kind: &PropertyKind, text: &str, value: &Value) -> bool {
    match value {
        Value::Missing => text.is_empty(),
        Value::Real(x) if x.is_nan() => text == "nan",
        Value::Real(x) => text.parse::<f64>().map(f64::to_bits) == Ok(x.to_bits()),
        Value::Integer(i) => text.parse::<i64>() == Ok(*i),
        Value::Boolean(b) => text == if *b { "1" } else { "0" },
        Value::Enum(i) => matches!(kind, PropertyKind::Enum(_)) && text.parse::<usize>() == Ok(*i),
        Value::Text(t) => text == t,
    }
}
