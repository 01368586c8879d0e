//! End-to-end: `compare` writes consistent, reproducible files, and its gap checks can fail.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn compare(out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rrt-control"))
        .args([
            "compare",
            "oscillator",
            "--quiet",
            "--no-rrd",
            "--trials",
            "30",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .expect("runs")
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// trials.csv as rows of column -> value.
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * 0.5;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

#[test]
fn summary_agrees_with_trials_and_terminal_and_is_reproducible() {
    let a = tempfile::tempdir().unwrap();
    let out = compare(a.path(), &["--check"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "report.md",
        "trials.csv",
        "summary.json",
        "phase.svg",
        "controls.svg",
        "ratios_own.svg",
    ] {
        assert!(a.path().join(f).is_file(), "{f} missing");
    }
    let s = summary(a.path());
    let rows = trials(a.path());
    let experiments = s["experiments"].as_array().unwrap();
    assert_eq!(experiments.len(), 2);
    let mut checked = 0;
    for e in experiments {
        let exp = e["name"].as_str().unwrap();
        for p in e["planners"].as_array().unwrap() {
            let planner = p["summary"]["planner"].as_str().unwrap();
            let mine: Vec<_> = rows
                .iter()
                .filter(|r| r["experiment"] == exp && r["planner"] == planner)
                .collect();
            assert_eq!(mine.len(), 30, "{exp}/{planner}");
            // Success rate recomputed from the rows.
            let ok = mine.iter().filter(|r| r["success"] == "true").count();
            assert_eq!(
                p["summary"]["success"]["successes"].as_u64().unwrap() as usize,
                ok
            );
            // Median own-horizon ratio recomputed from the rows.
            let ratios: Vec<f64> = mine
                .iter()
                .filter(|r| !r["ratio_own"].is_empty())
                .map(|r| r["ratio_own"].parse().unwrap())
                .collect();
            let med = p["gaps"]["ratio_own"]["median"].as_f64().unwrap();
            assert!(
                (median(ratios.clone()) - med).abs() < 1e-12 * med,
                "{exp}/{planner}"
            );
            // The lower-bound invariant on every row: J_tree >= J*_QP(N) up to 1e-6.
            for r in &ratios {
                assert!(*r >= 1.0 - 1e-6, "{exp}/{planner}: ratio {r}");
            }
            // Mean first-solution iteration over successes.
            let its: Vec<f64> = mine
                .iter()
                .filter(|r| r["success"] == "true")
                .map(|r| r["first_iteration"].parse().unwrap())
                .collect();
            let mean = its.iter().sum::<f64>() / its.len() as f64;
            assert!(
                (mean - p["summary"]["first_iteration"]["mean"].as_f64().unwrap()).abs() < 1e-9
            );
            // The terminal table shows the same figures.
            let line = stdout
                .lines()
                .skip_while(|l| !l.contains(&format!("experiment `{exp}`")))
                .find(|l| l.trim_start().starts_with(&format!("{planner} ")))
                .unwrap_or_else(|| panic!("no row for {exp}/{planner} in\n{stdout}"));
            assert!(
                line.contains(&format!("{:.1}%", 100.0 * ok as f64 / 30.0)),
                "{line}"
            );
            assert!(
                line.contains(&format!("{med:.3}")),
                "{line}: median ratio {med:.3}"
            );
            assert!(
                line.contains(&format!("{mean:.1}")),
                "{line}: mean iterations {mean:.1}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 4);

    // A second run with the same seeds writes the same numbers (times aside), with one thread.
    let b = tempfile::tempdir().unwrap();
    // `--threads` is a global option, so it may follow the subcommand.
    let out = compare(b.path(), &["--threads", "1"]);
    assert!(out.status.success());
    let strip = |rows: Vec<BTreeMap<String, String>>| {
        rows.into_iter()
            .map(|mut r| {
                r.remove("plan_seconds");
                r
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(trials(a.path())), strip(trials(b.path())));
    let numbers = |mut v: Value| {
        v.as_object_mut().unwrap().remove("timings");
        for e in v["experiments"].as_array_mut().unwrap() {
            for p in e["planners"].as_array_mut().unwrap() {
                p["summary"].as_object_mut().unwrap().remove("plan_seconds");
            }
        }
        for r in v["showcase"]["references"].as_array_mut().unwrap() {
            r.as_object_mut().unwrap().remove("solve_seconds");
        }
        v
    };
    assert_eq!(numbers(summary(a.path())), numbers(summary(b.path())));
}

#[test]
fn a_threshold_below_the_measured_gap_fails_the_check() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml"),
    )
    .unwrap();
    // The measured median ratio is about 2.6: a bound of 1.5 must fail, and name the check.
    let strict = text.replacen(
        "metric = \"median_ratio_own\"\nmax = 3.5",
        "metric = \"median_ratio_own\"\nmax = 1.5",
        1,
    );
    assert_ne!(strict, text, "fixture changed");
    let file = dir.path().join("strict.toml");
    std::fs::write(&file, strict).unwrap();
    let run = |check: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rrt-control"));
        c.args(["compare"])
            .arg(&file)
            .args(["--quiet", "--no-rrd", "--trials", "30", "--out"])
            .arg(dir.path().join("out"));
        if check {
            c.arg("--check");
        }
        c.output().unwrap()
    };
    let out = run(true);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("check failed") && err.contains("single/paper: median_ratio_own"),
        "{err}"
    );
    assert!(err.contains("<= 1.5"), "{err}");
    // Without --check the same run reports the failure but exits 0.
    let out = run(false);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("FAIL single/paper: median_ratio_own"));
}
