//! End-to-end among obstacles: `compare` on problems/oscillator_obstacle.toml measures every
//! trial against the certified global optimum, and `reference` shows the obstacle-free
//! solvers as relaxations.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rrt-control"))
        .args(args)
        .output()
        .expect("runs")
}

fn trials(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(dir.join("trials.csv")).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            header
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

fn num(row: &BTreeMap<String, String>, key: &str) -> Option<f64> {
    row.get(key).filter(|v| !v.is_empty()).map(|v| {
        v.parse()
            .unwrap_or_else(|_| panic!("{key} = {v} is not a number"))
    })
}

/// The stated depth every reported path must pass the dense re-check within (the exact ZOH
/// states between the checked instants of a step are within a few mm of a segment here).
const MAX_PENETRATION: f64 = 0.02;

#[test]
fn every_trial_is_measured_against_a_certified_optimum_among_the_obstacle() {
    let dir = tempfile::tempdir().unwrap();
    let out = cli(&[
        "compare",
        "oscillator_obstacle",
        "--quiet",
        "--no-rrd",
        "--trials",
        "6",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = trials(dir.path());
    let mut measured = 0;
    let mut other_class = 0;
    for r in rows.iter().filter(|r| r["success"] == "true") {
        let cost = num(r, "best_cost").unwrap();
        let lower = num(r, "lower_bound").expect("a lower bound for every successful trial");
        let optimum = num(r, "qp_own_cost").expect("a global reference cost");
        let relaxation = num(r, "relaxation_cost").expect("the relaxation");
        assert_eq!(r["global_status"], "optimal", "{r:?}");
        assert!(lower <= optimum * (1.0 + 1e-9), "{r:?}");
        assert!((optimum - lower) / optimum <= 1e-6, "closed bracket: {r:?}");
        // The certified optimum is a lower bound on every collision-free path of that N.
        assert!(cost >= optimum * (1.0 - 1e-6), "{r:?}");
        // The relaxation ignores the wall: it cannot be above the optimum among it.
        assert!(relaxation <= optimum * (1.0 + 1e-6), "{r:?}");
        assert!(num(r, "penetration").unwrap() <= MAX_PENETRATION, "{r:?}");
        assert!(
            num(r, "reference_penetration").unwrap() <= MAX_PENETRATION,
            "{r:?}"
        );
        if r["optimal_class"] == "false" {
            other_class += 1;
            assert_ne!(r["class"], "same");
        }
        measured += 1;
    }
    assert!(measured >= 4, "{measured} successful trials measured");
    // The wall lies across the obstacle-free optimum: at some trial's N the obstacle raises it.
    assert!(
        rows.iter().any(
            |r| match (num(r, "qp_own_cost"), num(r, "relaxation_cost")) {
                (Some(j), Some(q)) => j > q * 1.001,
                _ => false,
            }
        ),
        "the wall raises the optimum somewhere"
    );
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## Among the obstacles"));
    assert!(report.contains("relaxations"));
    let _ = other_class;
}

#[test]
fn reference_shows_the_obstacle_free_solvers_as_relaxations() {
    let out = cli(&[
        "reference",
        "oscillator_obstacle",
        "--horizon",
        "1.6",
        "--terminal",
        "ball",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    let find = |prefix: &str| {
        rows.iter()
            .find(|r| r["solver"].as_str().unwrap().starts_with(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` row in {rows:?}"))
    };
    let qp = find("qp");
    assert_eq!(qp["solver"], "qp (relaxation)");
    assert!(qp["cost"].is_null(), "a relaxation is not the optimum");
    let relaxed = qp["lower_bound"].as_f64().unwrap();
    let global = find("global");
    assert_eq!(global["status"], "optimal");
    let cost = global["cost"].as_f64().unwrap();
    let lower = global["lower_bound"].as_f64().unwrap();
    assert!(lower <= cost && (cost - lower) / cost <= 1e-6, "{global}");
    assert!(
        cost > relaxed * 1.001,
        "the wall across the obstacle-free optimum raises it: {cost} vs {relaxed}"
    );
}
