//! The shipped problem files load, and malformed ones give errors naming the key.

use std::path::{Path, PathBuf};

use ocp::{AnyProblem, SpecErrorKind, load_problem, parse_problem};

fn problems_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems")
}

#[test]
fn oscillator_file_is_the_papers_case() {
    let def = load_problem(&problems_dir().join("oscillator.toml")).expect("loads");
    assert_eq!(def.name, "oscillator");
    let AnyProblem::Oscillator(p) = &def.problem else {
        panic!("oscillator.toml is not an oscillator problem")
    };
    assert_eq!(p.max_iter(), 1000);
    assert_eq!(p.x0, nalgebra::Vector2::new(0.0, 0.0));
    assert_eq!(p.goal, nalgebra::Vector2::new(1.0, 1.0));
    assert_eq!(p.dt, 0.1);
    assert_eq!(p.goal_tol, 0.1);
    assert_eq!((p.control_box.min[0], p.control_box.max[0]), (-3.0, 3.0));
    // Planner tables are kept as written (the planners crate reads them).
    let paper = &def.spec.planners["paper"];
    assert_eq!(paper["algorithm"].as_str(), Some("paper"));
    assert_eq!(paper["prob_contr"].as_float(), Some(0.5));
}

#[test]
fn every_shipped_problem_file_loads() {
    for entry in std::fs::read_dir(problems_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

fn base() -> String {
    std::fs::read_to_string(problems_dir().join("oscillator.toml")).unwrap()
}

fn err_of(text: &str) -> ocp::SpecError {
    parse_problem(Path::new("bad.toml"), text).expect_err("must be rejected")
}

#[test]
fn unknown_key_names_the_key() {
    let e = err_of(&base().replace("dt = 0.1", "dt = 0.1\ndtt = 3"));
    assert_eq!(e.kind, SpecErrorKind::Parse);
    assert!(e.to_string().contains("dtt"), "{e}");
    assert!(e.to_string().starts_with("bad.toml"), "{e}");
}

#[test]
fn wrong_type_names_the_key() {
    let e = err_of(&base().replace("dt = 0.1", "dt = \"fast\""));
    assert_eq!(e.key, "problem.dt", "{e}");
}

#[test]
fn min_not_below_max() {
    let e = err_of(&base().replace("u_min = [-3.0]", "u_min = [3.0]"));
    assert_eq!(e.key, "problem.u_min[0]", "{e}");
}
