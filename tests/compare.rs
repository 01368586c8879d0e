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
    assert_eq!(experiments.len(), 3);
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
    // single: paper, paper-c2f, paper-polished; anytime: ao-rrt, ao-rrt-ih, sst;
    // random_starts: paper, paper-c2f.
    assert_eq!(checked, 8);

    // Polished rows: never above the raw cost, and at the QP optimum of the path's own N.
    let polished: Vec<_> = rows
        .iter()
        .filter(|r| r["planner"] == "paper-polished" && r["success"] == "true")
        .collect();
    assert!(!polished.is_empty());
    for r in polished {
        let raw: f64 = r["best_cost"].parse().unwrap();
        let pol: f64 = r["polished_cost"].parse().unwrap();
        let qp: f64 = r["qp_own_cost"].parse().unwrap();
        assert!(pol <= raw, "polished {pol} > raw {raw}");
        assert_eq!(r["polish_accepted"], "true");
        assert!(
            (pol - qp).abs() <= 1e-6 * qp,
            "polished {pol} vs J*_QP {qp}"
        );
    }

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

/// anytime.csv against trials.csv and the checkpoints of summary.json: histories strictly
/// improve, end at the final best cost, and the checkpoint medians count unsolved trials as
/// +inf.
#[test]
fn anytime_histories_and_checkpoints_agree_with_the_trials() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml"),
    )
    .unwrap();
    // The paper planner without stop_at_first keeps improving; checkpoints at 30, 300, 1000.
    let anytime = text
        .replacen(
            "[planners.paper]\nalgorithm = \"paper\"\nprob_contr = 0.5\nstop_at_first = true",
            "[planners.paper]\nalgorithm = \"paper\"\nprob_contr = 0.5\nstop_at_first = false",
            1,
        )
        .replacen("seed = 1\n", "seed = 1\ncheckpoints = [30, 300, 1000]\n", 1);
    assert_ne!(anytime, text, "fixture changed");
    let file = dir.path().join("anytime.toml");
    std::fs::write(&file, anytime).unwrap();
    let out_dir = dir.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_rrt-control"))
        .args(["compare"])
        .arg(&file)
        .args(["--quiet", "--no-rrd", "--trials", "20", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = trials(&out_dir);
    let mut r = csv::Reader::from_path(out_dir.join("anytime.csv")).unwrap();
    let mut history: BTreeMap<(String, String, u64), Vec<(u64, f64)>> = BTreeMap::new();
    for rec in r.deserialize::<BTreeMap<String, String>>() {
        let rec = rec.unwrap();
        history
            .entry((
                rec["experiment"].clone(),
                rec["planner"].clone(),
                rec["trial"].parse().unwrap(),
            ))
            .or_default()
            .push((
                rec["iteration"].parse().unwrap(),
                rec["cost"].parse().unwrap(),
            ));
    }
    let mut improved_more_than_once = 0;
    for row in &rows {
        let key = (
            row["experiment"].clone(),
            row["planner"].clone(),
            row["trial"].parse().unwrap(),
        );
        let h = history.get(&key).cloned().unwrap_or_default();
        assert_eq!(h.is_empty(), row["success"] != "true", "{key:?}");
        if let Some(last) = h.last() {
            assert_eq!(last.1, row["best_cost"].parse::<f64>().unwrap(), "{key:?}");
            assert_eq!(h[0].0, row["first_iteration"].parse::<u64>().unwrap());
        }
        assert!(
            h.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 < w[0].1),
            "{key:?}: {h:?}"
        );
        improved_more_than_once += usize::from(h.len() > 1);
    }
    assert!(
        improved_more_than_once > 5,
        "the planner should keep improving"
    );
    // The checkpoint medians, recomputed with unsolved trials as +inf.
    let s = summary(&out_dir);
    let single = s["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "single")
        .unwrap();
    let paper = single["planners"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["summary"]["planner"] == "paper")
        .unwrap();
    let cps = paper["checkpoints"].as_array().unwrap();
    assert_eq!(cps.len(), 3);
    for cp in cps {
        let k = cp["iteration"].as_u64().unwrap();
        let costs: Vec<f64> = (0..20u64)
            .map(|t| {
                history
                    .get(&("single".into(), "paper".into(), t))
                    .and_then(|h| h.iter().rev().find(|(i, _)| *i <= k))
                    .map_or(f64::INFINITY, |(_, c)| *c)
            })
            .collect();
        let solved = costs.iter().filter(|c| c.is_finite()).count();
        assert_eq!(cp["solved"].as_u64().unwrap() as usize, solved, "at {k}");
        let m = median(costs);
        match cp["cost"].as_f64() {
            Some(c) => assert!((c - m).abs() < 1e-12, "at {k}: {c} vs {m}"),
            None => assert!(!m.is_finite(), "at {k}: median {m} but none reported"),
        }
    }
    // Cost medians never rise with the iteration count.
    let meds: Vec<f64> = cps.iter().filter_map(|c| c["cost"].as_f64()).collect();
    assert!(meds.windows(2).all(|w| w[1] <= w[0]), "{meds:?}");
    for f in [
        "anytime_single.svg",
        "anytime_ratio_single.svg",
        "anytime_time_single.svg",
    ] {
        assert!(out_dir.join(f).is_file(), "{f} missing");
    }
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(report.contains("## Anytime"), "no anytime section");
}
