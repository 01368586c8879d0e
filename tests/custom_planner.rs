//! examples/custom_planner.rs: a planner written outside the planners crate runs through the
//! same comparison, and its rows obey the lower-bound invariant J >= J*_QP(N).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

/// The example's binary, built by `cargo test` beside this test's.
fn example_binary() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let debug = exe.parent().and_then(|d| d.parent()).unwrap();
    debug
        .join("examples")
        .join(format!("custom_planner{}", std::env::consts::EXE_SUFFIX))
}

fn rows(path: &std::path::Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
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

#[test]
fn the_custom_planner_gets_rows_beside_the_shipped_ones() {
    let out = tempfile::tempdir().unwrap();
    let run = Command::new(example_binary())
        .args(["--trials", "20", "--out"])
        .arg(out.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the example runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for f in [
        "report.md",
        "trials.csv",
        "anytime.csv",
        "summary.json",
        "ratios_own.svg",
        "oscillator.rrd",
    ] {
        assert!(out.path().join(f).is_file(), "{f} missing");
    }
    let rows = rows(&out.path().join("trials.csv"));
    for exp in ["single", "random_starts"] {
        let mine: Vec<_> = rows
            .iter()
            .filter(|r| r["experiment"] == exp && r["planner"] == "k-best")
            .collect();
        let paper = rows
            .iter()
            .filter(|r| r["experiment"] == exp && r["planner"] == "paper")
            .count();
        assert_eq!(mine.len(), 20, "{exp}: k-best rows");
        assert_eq!(paper, 20, "{exp}: paper rows beside them");
        let solved: Vec<_> = mine.iter().filter(|r| r["success"] == "true").collect();
        assert!(
            solved.len() >= 10,
            "{exp}: only {} of 20 solved",
            solved.len()
        );
        let mut ratios = 0;
        for r in &solved {
            let j: f64 = r["best_cost"].parse().unwrap();
            if let Ok(qp) = r["qp_own_cost"].parse::<f64>() {
                assert!(
                    j >= qp * (1.0 - 1e-6),
                    "{exp} trial {}: J {j} < J*_QP {qp}",
                    r["trial"]
                );
                ratios += 1;
            }
        }
        assert!(ratios >= 10, "{exp}: only {ratios} ratios formed");
    }
    let report = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(report.contains("k-best"), "the report has no k-best row");
    assert!(
        report.contains("k-best-rrt"),
        "the report does not name its algorithm"
    );
    assert!(stdout.contains("k-best"), "{stdout}");
}
