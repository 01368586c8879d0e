//! Strict problem files: unknown keys in every table, non-finite values everywhere, absurd
//! magnitudes and sizes beyond the stated limits (`ocp::limits`), duplicate planners, goal
//! balls that cover the box, names that are not plain file names and tables written as
//! arrays (which serde would read by position) are refused, each naming the file, the key
//! and the reason.

use std::path::{Path, PathBuf};

use ocp::{SpecError, SpecErrorKind, limits, parse_problem};

fn problems_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems")
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(problems_dir().join(format!("{name}.toml"))).unwrap()
}

fn oscillator() -> String {
    shipped("oscillator")
}

/// `text` with `from` replaced by `to`, which must occur.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` is not in the file");
    text.replacen(from, to, 1)
}

fn refused(text: &str) -> SpecError {
    let e = parse_problem(Path::new("problems/bad.toml"), text).expect_err("must be refused");
    assert!(
        e.to_string().starts_with("problems/bad.toml: key `"),
        "no file and key: {e}"
    );
    e
}

/// Refused at `key` with a reason containing `reason`.
fn refused_at(text: &str, key: &str, reason: &str) {
    let e = refused(text);
    assert_eq!(e.key, key, "{e}");
    assert!(
        e.reason.contains(reason),
        "reason `{}` lacks `{reason}`",
        e.reason
    );
}

#[test]
fn unknown_key_in_an_exact_integrator_is_refused() {
    let text = edit(
        &oscillator(),
        "kind = \"exact\"",
        "kind = \"exact\"\nsteps = 4",
    );
    let e = refused(&text);
    assert_eq!(e.kind, SpecErrorKind::Parse);
    assert_eq!(e.key, "integrator.steps", "{e}");
    assert!(e.reason.contains("unknown field"), "{e}");
    // The other kinds still read their keys.
    let rk4 = edit(&shipped("pendulum"), "steps = 1", "steps = 3");
    let def = parse_problem(Path::new("p.toml"), &rk4).unwrap();
    let ocp::AnyProblem::Pendulum(p) = &def.problem else {
        panic!("pendulum")
    };
    assert_eq!(p.integrator, ocp::IntegratorKind::Rk4 { steps: 3 });
}

#[test]
fn non_finite_paper_and_peer_figures_are_refused() {
    let text = edit(&oscillator(), "cost = 3.006", "cost = nan");
    refused_at(&text, "experiments.single.paper.cost", "finite");
    let text = edit(&oscillator(), "iterations = 238", "iterations = inf");
    refused_at(
        &text,
        "experiments.random_starts.paper.iterations",
        "finite",
    );
    let text = edit(&oscillator(), "steps = 18", "steps = -18");
    refused_at(&text, "experiments.single.paper.steps", ">= 0");
    let u2 = shipped("oscillator_u2");
    let first_ratio = u2
        .lines()
        .find(|l| l.starts_with("ratio = "))
        .expect("a peer ratio");
    let text = edit(&u2, first_ratio, "ratio = nan");
    refused_at(&text, "experiments.anytime.peers[0].ratio", "finite");
}

#[test]
fn a_planner_listed_twice_is_refused() {
    let text = edit(
        &oscillator(),
        "planners = [\"paper\", \"paper-c2f\", \"paper-polished\"]",
        "planners = [\"paper\", \"paper-c2f\", \"paper\"]",
    );
    refused_at(&text, "experiments.single.planners[2]", "listed twice");
}

#[test]
fn a_goal_ball_covering_the_box_is_refused() {
    // The box is [-2, 2]^2 and the goal (1, 1): the farthest corner (-2, -2) is 3 sqrt 2 away.
    let text = edit(&oscillator(), "\ngoal_tol = 0.1\n", "\ngoal_tol = 10.0\n");
    refused_at(&text, "problem.goal_tol", "covers the whole state box");
    let text = edit(&oscillator(), "\ngoal_tol = 0.1\n", "\ngoal_tol = 4.2426\n");
    assert!(parse_problem(Path::new("p.toml"), &text).is_ok());
    let text = edit(&oscillator(), "\ngoal_tol = 0.1\n", "\ngoal_tol = 4.2427\n");
    refused_at(&text, "problem.goal_tol", "4.242641");
    let text = edit(&oscillator(), "goal = [1.0, 1.0]", "goal = [1.0, 3.0]");
    refused_at(&text, "problem.goal", "outside the state box");
    let text = edit(&oscillator(), "x0 = [0.0, 0.0]", "x0 = [-2.5, 0.0]");
    refused_at(&text, "problem.x0", "outside the state box");
}

#[test]
fn absurd_magnitudes_are_refused_with_the_limit() {
    let o = oscillator();
    let cases = [
        (
            "state_min = [-2.0, -2.0]",
            "state_min = [-1e200, -2.0]",
            "problem.state_min[0]",
            "MAX_STATE_MAGNITUDE",
        ),
        (
            "u_max = [3.0]",
            "u_max = [4294967295.0]",
            "problem.u_max[0]",
            "MAX_CONTROL_MAGNITUDE",
        ),
        (
            "omega = 1.0",
            "omega = 1e300",
            "system.omega",
            "MAX_PARAMETER_MAGNITUDE",
        ),
        ("dt = 0.1", "dt = 1e-10", "problem.dt", "MIN_DT"),
        ("dt = 0.1", "dt = 1e-300", "problem.dt", "MIN_DT"),
        (
            "t_max = 100.0",
            "t_max = 1e300",
            "problem.t_max",
            "MAX_DURATION",
        ),
        // 1e5 / 0.1 = 1e6 steps of a linear system: beyond the QP's best-horizon range.
        (
            "t_max = 100.0",
            "t_max = 100000.0",
            "problem.t_max",
            "MAX_QP_HORIZON_STEPS",
        ),
        (
            "trials = 1000\n",
            "trials = 1000000000\n",
            "experiments.random_starts.trials",
            "MAX_TRIALS",
        ),
        (
            "checkpoints = [1000, 10000]",
            &format!(
                "checkpoints = [{}]",
                (1..=101)
                    .map(|k| k.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "experiments.anytime.checkpoints",
            "MAX_CHECKPOINTS",
        ),
    ];
    for (from, to, key, limit) in cases {
        refused_at(&edit(&o, from, to), key, limit);
    }
    let p = shipped("pendulum");
    refused_at(
        &edit(&p, "steps = 1", "steps = 4294967295"),
        "integrator.steps",
        "MAX_RK4_STEPS",
    );
    // 2.5e6 steps of a nonlinear system: beyond the planners' default budget.
    refused_at(
        &edit(&p, "t_max = 2500.0", "t_max = 125000.0"),
        "problem.t_max",
        "MAX_HORIZON_STEPS",
    );
    // The limits themselves are accepted.
    let at_limit = edit(
        &edit(&p, "t_max = 2500.0", "t_max = 50000.0"),
        "u_max = [4.0]",
        &format!("u_max = [{:.1}]", limits::MAX_CONTROL_MAGNITUDE),
    );
    parse_problem(Path::new("p.toml"), &at_limit).unwrap_or_else(|e| panic!("{e}"));
    let dopri = edit(
        &p,
        "kind = \"rk4\"\nsteps = 1",
        "kind = \"dopri5\"\nrtol = 1e-300",
    );
    refused_at(&dopri, "integrator.rtol", "DOPRI5_TOLERANCE_RANGE");
    refused_at(
        &edit(&o, "dt = 0.1", "dt = 0.1\ncost_weights = [1e-300]"),
        "problem.cost_weights[0]",
        "COST_WEIGHT_RANGE",
    );
}

#[test]
fn the_name_must_be_a_plain_file_name() {
    for bad in [
        "../escaped",
        "a/b",
        "",
        ".",
        "x y",
        "répertoire",
        "..",
        "a\\\\b",
    ] {
        let text = edit(
            &oscillator(),
            "name = \"oscillator\"",
            &format!("name = \"{bad}\""),
        );
        refused_at(&text, "name", "");
    }
    let long = "n".repeat(limits::MAX_NAME_LEN + 1);
    let text = edit(
        &oscillator(),
        "name = \"oscillator\"",
        &format!("name = \"{long}\""),
    );
    refused_at(&text, "name", "MAX_NAME_LEN");
    for good in ["osc-2_b", "X9"] {
        let text = edit(
            &oscillator(),
            "name = \"oscillator\"",
            &format!("name = \"{good}\""),
        );
        let def = parse_problem(Path::new("p.toml"), &text).unwrap();
        assert_eq!(def.name, good);
    }
    // Without `name`, the file stem is the name and must be plain too.
    let text = edit(&oscillator(), "name = \"oscillator\"", "");
    let e = parse_problem(Path::new("dir/my problem.toml"), &text).expect_err("stem");
    assert_eq!(e.key, "name", "{e}");
    assert!(e.reason.contains("file stem"), "{e}");
    let def = parse_problem(Path::new("dir/plain_stem.toml"), &text).unwrap();
    assert_eq!(def.name, "plain_stem");
}

#[test]
fn syntax_and_missing_key_errors_name_a_key() {
    // A missing key names the key itself, not only its table.
    let text = edit(&oscillator(), "dt = 0.1\n", "");
    refused_at(&text, "problem.dt", "missing field");
    let text = edit(&oscillator(), "[system]", "[sistem]");
    let e = refused(&text);
    assert!(e.key == "sistem" || e.key == "system", "{e}");
    // A syntax error names the key of its line.
    let text = edit(&oscillator(), "\ngoal_tol = 0.1\n", "\ngoal_tol = 0.1.2\n");
    refused_at(&text, "problem.goal_tol", "line 22");
    // A file cut short inside an array.
    let o = oscillator();
    let cut = &o[..o.find("state_max = [2.0").unwrap() + 15];
    refused_at(cut, "problem.state_max", "");
}

#[test]
fn an_oversized_file_is_refused_before_it_is_read() {
    let dir = std::env::temp_dir().join(format!("ocp-strict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.toml");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(limits::MAX_FILE_BYTES + 1).unwrap();
    let e = ocp::load_problem(&path).expect_err("too big");
    assert_eq!(e.kind, SpecErrorKind::Io);
    assert!(e.reason.contains("MAX_FILE_BYTES"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn experiment_names_are_plain_file_names() {
    // The name becomes part of the anytime figures' file names.
    let text = edit(
        &oscillator(),
        "[experiments.anytime]",
        "[experiments.\"../../escaped\"]",
    );
    refused_at(&text, "experiments.../../escaped", "not a plain file name");
}

/// `problem.time_weight`: absent is 0 (energy only), a finite rho in [0, MAX_TIME_WEIGHT] is
/// the cost's time weight, anything else is refused at the key.
#[test]
fn the_time_weight_is_checked() {
    let o = oscillator();
    let load = |text: &str| {
        let def = parse_problem(Path::new("p.toml"), text).unwrap_or_else(|e| panic!("{e}"));
        let ocp::AnyProblem::Oscillator(p) = def.problem else {
            panic!("an oscillator")
        };
        p.cost
    };
    assert_eq!(load(&o).time_weight(), 0.0);
    let timed = edit(&o, "dt = 0.1", "dt = 0.1\ntime_weight = 2.5");
    let cost = load(&timed);
    assert_eq!(cost.time_weight(), 2.5);
    assert_eq!(cost.energy_weights()[0], 1.0);
    assert_eq!(
        load(&edit(&o, "dt = 0.1", "dt = 0.1\ntime_weight = 0.0")).time_weight(),
        0.0
    );
    for (bad, reason) in [
        ("-1.0", "must be in [0"),
        ("1e7", "MAX_TIME_WEIGHT"),
        ("nan", "finite"),
        ("inf", "finite"),
    ] {
        let text = edit(&o, "dt = 0.1", &format!("dt = 0.1\ntime_weight = {bad}"));
        refused_at(&text, "problem.time_weight", reason);
    }
    let text = edit(&o, "dt = 0.1", "dt = 0.1\ntime_weight = \"fast\"");
    assert_eq!(refused(&text).key, "problem.time_weight");
}

/// The file without the table `header` (from its header line to the next header).
fn without_table(text: &str, header: &str) -> String {
    let start = text.find(&format!("\n{header}\n")).expect("the table") + 1;
    let end = text[start + header.len()..]
        .find("\n[")
        .map_or(text.len(), |i| start + header.len() + i + 1);
    format!("{}{}", &text[..start], &text[end..])
}

/// `line` inserted at the top level (before the first table header).
fn at_top(text: &str, line: &str) -> String {
    let first = text.find("\n[").expect("a table") + 1;
    format!("{}{line}\n{}", &text[..first], &text[first..])
}

const NOT_A_TABLE: &str = "must be a table, not an array";

/// serde reads a struct from a sequence by position: each table written as an array is
/// refused at its key, whatever its entries (even entries that would fill the table's
/// fields in their order).
#[test]
fn a_table_given_as_an_array_is_refused() {
    let o = oscillator();
    // [problem] positionally: x0, goal, goal_tol, state_min, state_max, u_min, u_max, dt,
    // t_max, exactly the table's fields in order.
    let problem = at_top(
        &without_table(&o, "[problem]"),
        "problem = [[0.0, 0.0], [1.0, 1.0], 0.1, [-2.0, -2.0], [2.0, 2.0], [-3.0], [3.0], \
         0.1, 100.0]",
    );
    refused_at(&problem, "problem", NOT_A_TABLE);
    // An internally tagged table (kind first, then the fields).
    let system = at_top(
        &without_table(&o, "[system]"),
        "system = [\"oscillator\", 1.0]",
    );
    refused_at(&system, "system", NOT_A_TABLE);
    let integrator = at_top(
        &without_table(&o, "[integrator]"),
        "integrator = [\"exact\"]",
    );
    refused_at(&integrator, "integrator", NOT_A_TABLE);
    let cases = [
        ("plot = [[\"x\", \"v\"]]", "plot"),
        ("collision = [4]", "collision"),
        ("planners = [\"paper\"]", "planners"),
        ("experiments = [[\"x0\", 3]]", "experiments"),
        ("assumptions = [\"none\"]", "assumptions"),
        (
            "obstacles = [[\"wall\", [\"x\", \"v\"], [-0.1, 0.3], [0.4, 0.6]]]",
            "obstacles[0]",
        ),
        (
            "checks = [[\"single\", \"paper\", \"success_rate\", 0.5]]",
            "checks[0]",
        ),
    ];
    // The file up to its planners: no planners, experiments or checks.
    let bare = o[..o.find("\n[planners.").unwrap() + 1].to_string();
    let bare_no_notes = without_table(&bare, "[assumptions]");
    for (line, key) in cases {
        let base = if key == "assumptions" {
            &bare_no_notes
        } else {
            &bare
        };
        refused_at(&at_top(base, line), key, NOT_A_TABLE);
    }
    // A planner table, an experiment and the tables nested in them.
    let text = edit(
        &o,
        "[planners.paper]\nalgorithm = \"paper\"\nprob_contr = 0.5\nstop_at_first = true\n",
        "[planners]\npaper = [\"paper\", 0.5, true]\n",
    );
    refused_at(&text, "planners.paper", NOT_A_TABLE);
    let single = "[experiments.single]\n";
    let start = o.find(single).unwrap();
    let end = start + o[start..].find("\n\n").unwrap() + 1;
    let text = format!(
        "{}[experiments]\nsingle = [\"x\", \"x0\", 100]\n{}",
        &o[..start],
        &o[end..]
    );
    refused_at(&text, "experiments.single", NOT_A_TABLE);
    let text = edit(
        &o,
        "paper = { trials = 1, iterations = 83, steps = 18, cost = 3.006 }",
        "paper = [1, 0.8, 83.0, 18.0, 3.006]",
    );
    refused_at(&text, "experiments.single.paper", NOT_A_TABLE);
    let u2 = shipped("oscillator_u2");
    let peers = u2.find("[[experiments.anytime.peers]]").expect("peers");
    let text = format!(
        "{}peers = [[\"OMPL\", 1000, 1.5]]\n[[experiments.anytime.peers]]{}",
        &u2[..peers],
        &u2[peers + "[[experiments.anytime.peers]]".len()..]
    );
    let e = refused(&text);
    assert!(e.key.starts_with("experiments.anytime.peers"), "{e}");
}

/// The wrapper refuses arrays for tables in any serde deserializer, e.g. a `toml::Value`
/// (the planners crate deserialises `[planners.NAME]` settings from one).
#[test]
fn tables_only_refuses_arrays_for_tables_in_a_toml_value() {
    use ocp::problem::tables_only::{NOT_AN_ARRAY, TablesOnly};

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Settings {
        #[serde(default)]
        goal_bias: f64,
        #[serde(default)]
        sst: Option<Radii>,
        #[serde(default)]
        radii: Vec<Radii>,
    }
    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Radii {
        selection_radius: f64,
        pruning_radius: f64,
    }
    let read = |text: &str| {
        let value = toml::Value::Table(text.parse::<toml::Table>().unwrap());
        serde_path_to_error::deserialize::<_, Settings>(TablesOnly(value))
    };
    let e = read("sst = [1.0, 2.0]").unwrap_err();
    assert_eq!(e.path().to_string(), "sst");
    assert_eq!(e.inner().message(), NOT_AN_ARRAY);
    let e =
        read("radii = [{ selection_radius = 1.0, pruning_radius = 0.1 }, [1.0, 2.0]]").unwrap_err();
    assert_eq!(e.path().to_string(), "radii[1]");
    assert_eq!(e.inner().message(), NOT_AN_ARRAY);
    // Without the wrapper serde reads the array by position (what is refused above).
    let value = toml::Value::Table("sst = [1.0, 2.0]".parse().unwrap());
    let positional: Settings = serde::Deserialize::deserialize(value).unwrap();
    assert_eq!(positional.sst.unwrap().pruning_radius, 2.0);
    // Tables, arrays of values and arrays of tables are read as before.
    let s = read(
        "goal_bias = 0.25\nsst = { selection_radius = 1.0, pruning_radius = 0.1 }\n\
         [[radii]]\nselection_radius = 2.0\npruning_radius = 0.2",
    )
    .unwrap();
    assert_eq!(s.goal_bias, 0.25);
    assert_eq!(s.sst.unwrap().selection_radius, 1.0);
    assert_eq!(s.radii[0].pruning_radius, 0.2);
}

/// Every shipped problem file still parses through the wrapper, to the same spec as a
/// plain serde read.
#[test]
fn every_shipped_problem_parses_with_tables_only() {
    let mut n = 0;
    for entry in std::fs::read_dir(problems_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            let def = parse_problem(&path, &text).unwrap_or_else(|e| panic!("{e}"));
            let plain: ocp::spec::ProblemFile = toml::from_str(&text).unwrap();
            assert_eq!(def.spec, plain, "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 12, "{n} shipped files");
}
