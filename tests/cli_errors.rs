//! Bad input gets a clear error naming the file, the key and the reason, and a non-zero exit,
//! never a panic — checked through the CLI binary for each rule of the problem spec.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rrt-control"))
}

fn oscillator_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml"))
        .expect("problems/oscillator.toml")
}

/// Write `text` as a problem file in a fresh temp dir; run `run` on it; return (code, stderr).
fn run_on(text: &str) -> (Option<i32>, String, PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("bad_problem.toml");
    std::fs::write(&file, text).expect("write");
    let out = bin().arg("run").arg(&file).output().expect("runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        file,
        dir,
    )
}

/// `edit` must make the file invalid with an error that names `key` and says `reason`.
fn rejects(from: &str, to: &str, key: &str, reason: &str) {
    let text = oscillator_text();
    assert!(text.contains(from), "fixture lacks `{from}`");
    let (code, stderr, file, _dir) = run_on(&text.replacen(from, to, 1));
    assert_eq!(code, Some(1), "`{to}`: exit code, stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "`{to}` panicked: {stderr}");
    assert!(
        stderr.contains(&file.display().to_string()),
        "`{to}`: the error must name the file: {stderr}"
    );
    assert!(
        stderr.contains(key),
        "`{to}`: the error must name `{key}`: {stderr}"
    );
    assert!(
        stderr.contains(reason),
        "`{to}`: the error must say `{reason}`: {stderr}"
    );
}

#[test]
fn unknown_key() {
    rejects("dt = 0.1", "dt = 0.1\nstep = 0.2", "step", "unknown field");
}

#[test]
fn unknown_key_in_a_planner() {
    rejects(
        "prob_contr = 0.5",
        "prob_contr = 0.5\nprob = 0.1",
        "prob",
        "unknown field",
    );
}

#[test]
fn wrong_type() {
    rejects("dt = 0.1", "dt = \"fast\"", "problem.dt", "invalid type");
}

#[test]
fn state_min_not_below_max() {
    rejects(
        "state_min = [-2.0, -2.0]",
        "state_min = [-2.0, 2.0]",
        "problem.state_min[1]",
        "must be below",
    );
}

#[test]
fn control_min_not_below_max() {
    rejects(
        "u_min = [-3.0]",
        "u_min = [3.0]",
        "problem.u_min[0]",
        "must be below",
    );
}

#[test]
fn start_outside_the_box() {
    rejects(
        "x0 = [0.0, 0.0]",
        "x0 = [0.0, 2.5]",
        "problem.x0",
        "outside the state box",
    );
}

#[test]
fn goal_outside_the_box() {
    rejects(
        "goal = [1.0, 1.0]",
        "goal = [-3.0, 1.0]",
        "problem.goal",
        "outside the state box",
    );
}

#[test]
fn non_positive_dt() {
    rejects("dt = 0.1", "dt = 0.0", "problem.dt", "must be > 0");
    rejects("dt = 0.1", "dt = -0.1", "problem.dt", "must be > 0");
}

#[test]
fn horizon_below_dt() {
    rejects(
        "t_max = 100.0",
        "t_max = 0.05",
        "problem.t_max",
        "at least problem.dt",
    );
}

#[test]
fn non_positive_goal_tol() {
    rejects(
        "\ngoal_tol = 0.1",
        "\ngoal_tol = 0.0",
        "problem.goal_tol",
        "must be > 0",
    );
}

#[test]
fn probability_outside_unit_interval() {
    rejects(
        "prob_contr = 0.5",
        "prob_contr = 1.5",
        "planners.paper.prob_contr",
        "[0, 1]",
    );
    rejects(
        "p_start = 0.1",
        "p_start = -0.1",
        "planners.paper-c2f.schedule.p_start",
        "[0, 1]",
    );
}

#[test]
fn non_finite_numbers() {
    rejects("dt = 0.1", "dt = nan", "problem.dt", "finite");
    rejects(
        "x0 = [0.0, 0.0]",
        "x0 = [inf, 0.0]",
        "problem.x0[0]",
        "finite",
    );
    rejects("omega = 1.0", "omega = -inf", "system.omega", "finite");
}

#[test]
fn no_integer_control_while_p_below_one() {
    let text = oscillator_text()
        .replacen("u_min = [-3.0]", "u_min = [0.2]", 1)
        .replacen("u_max = [3.0]", "u_max = [0.8]", 1);
    let (code, stderr, _, _dir) = run_on(&text);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("no integer"), "{stderr}");
    assert!(stderr.contains("planners.paper"), "{stderr}");
}

#[test]
fn wrong_dimension() {
    rejects(
        "x0 = [0.0, 0.0]",
        "x0 = [0.0, 0.0, 0.0]",
        "problem.x0",
        "expected 2 value(s)",
    );
}

#[test]
fn unknown_system() {
    rejects(
        "kind = \"oscillator\"",
        "kind = \"rocket\"",
        "system",
        "unknown variant `rocket`",
    );
}

#[test]
fn a_valid_edit_is_accepted() {
    // A valid edit must not be rejected: the checks above are not blanket failures.
    let from = "kind = \"exact\"";
    assert!(oscillator_text().contains(from), "fixture lacks `{from}`");
    let text = oscillator_text().replacen(from, "kind = \"dopri5\"\nrtol = 1e-9", 1);
    let (code, stderr, _, _dir) = run_on(&text);
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn missing_file_and_unknown_name() {
    let out = bin().args(["run", "no/such/file.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/file.toml"));
    let out = bin().args(["run", "no_such_problem"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no problem `no_such_problem`") && err.contains("oscillator"),
        "{err}"
    );
}

#[test]
fn malformed_toml() {
    rejects("dt = 0.1", "dt = = 0.1", "", "line");
}

#[test]
fn unknown_planner_and_experiment() {
    let out = bin()
        .args(["run", "oscillator", "--planner", "nope"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no planner `nope`"));
    let out = bin()
        .args(["experiment", "oscillator", "nope"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no experiment `nope`"));
}
