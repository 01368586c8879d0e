//! Sharding identity: the shipped grid swept whole, and as 1, 3 and 4 shards merged, gives
//! the same report folder file by file, timings aside (plan wall times, stage and solve
//! times, the OMPL export's dates and run times, the wall-time figure). And `merge` refuses
//! missing, duplicated and foreign shards, writing nothing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const GRID: &str = "problems/grids/sst_oscillator_u2.toml";
const TRIALS: &str = "3";

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rrt-control"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn run(c: &mut Command) -> String {
    let out = c.output().expect("run rrt-control");
    assert!(
        out.status.success(),
        "{c:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn sweep(extra: &[&str]) -> Command {
    let mut c = bin();
    c.args([
        "sweep",
        "oscillator_u2",
        "--grid",
        GRID,
        "--trials",
        TRIALS,
        "--quiet",
    ]);
    c.args(extra);
    c
}

/// Rows of a CSV without the named columns.
fn csv_without(path: &Path, drop: &[&str]) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !drop.contains(&header[i].as_str()))
        .collect();
    let mut rows = vec![keep.iter().map(|&i| header[i].clone()).collect()];
    for rec in r.records() {
        let rec = rec.unwrap();
        rows.push(keep.iter().map(|&i| rec[i].to_string()).collect());
    }
    rows
}

/// summary.json without timing keys.
fn json_without_timings(path: &Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                for k in ["timings", "plan_seconds", "solve_seconds", "seconds"] {
                    m.remove(k);
                }
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    strip(&mut v);
    v
}

/// report.md with the last cell of timing rows (`... s |`, `... ms |`) removed.
fn markdown_without_timings(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            if l.ends_with(" s |") || l.ends_with(" ms |") {
                let cut = l[..l.len() - 2].rfind(" | ").unwrap_or(0);
                l[..cut].to_string()
            } else {
                l.to_string()
            }
        })
        .collect()
}

/// An OMPL log without its date, collection time and the runs' and progress rows' `time`.
fn log_without_timings(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    let mut properties: Vec<String> = Vec::new();
    let mut reading_properties = 0usize;
    let mut time_at: Option<usize> = None;
    for line in text.lines() {
        if line.starts_with("Starting at") || line.ends_with("seconds spent to collect the data") {
            continue;
        }
        if reading_properties > 0 {
            properties.push(line.to_string());
            reading_properties -= 1;
            if reading_properties == 0 {
                time_at = properties.iter().position(|p| p == "time REAL");
            }
            out.push(line.to_string());
            continue;
        }
        if let Some(n) = line
            .strip_suffix(" properties for each run")
            .and_then(|n| n.split_whitespace().next())
            .and_then(|n| n.parse::<usize>().ok())
        {
            properties.clear();
            reading_properties = n;
            out.push(line.to_string());
            continue;
        }
        let drop_time = |fields: Vec<&str>| -> String {
            fields
                .iter()
                .enumerate()
                .filter(|(i, _)| Some(*i) != time_at)
                .map(|(_, f)| *f)
                .collect::<Vec<_>>()
                .join("|")
        };
        if line.ends_with("; ") {
            out.push(drop_time(line.split("; ").collect()));
        } else if line.ends_with(",;") {
            let rows: Vec<String> = line
                .split(';')
                .filter(|r| !r.is_empty())
                .map(|r| drop_time(r.split(',').collect()))
                .collect();
            out.push(rows.join(";"));
        } else {
            out.push(line.to_string());
        }
    }
    out
}

/// Every table of the database, timing columns left out.
fn db_without_timings(path: &Path) -> BTreeMap<String, Vec<Vec<String>>> {
    let conn = rusqlite::Connection::open(path).unwrap();
    let mut out = BTreeMap::new();
    for table in ["experiments", "plannerConfigs", "enums", "runs", "progress"] {
        let mut st = conn.prepare(&format!("SELECT * FROM {table}")).unwrap();
        let names: Vec<String> = st.column_names().map(|s| s.to_string()).collect();
        let keep: Vec<usize> = (0..names.len())
            .filter(|&i| !["totaltime", "date", "time"].contains(&names[i].as_str()))
            .collect();
        let rows = st
            .query_map([], |row| {
                Ok(keep
                    .iter()
                    .map(|&i| format!("{:?}", row.get::<_, rusqlite::types::Value>(i).unwrap()))
                    .collect::<Vec<_>>())
            })
            .unwrap()
            .collect::<Result<Vec<_>, _>>()
            .unwrap();
        let mut all = vec![keep.iter().map(|&i| names[i].clone()).collect()];
        all.extend(rows);
        out.insert(table.to_string(), all);
    }
    out
}

fn file_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn assert_same_report(whole: &Path, merged: &Path, what: &str) {
    let names = file_names(whole);
    assert_eq!(names, file_names(merged), "{what}: file lists");
    let mut compared = 0;
    for name in &names {
        let (a, b) = (whole.join(name), merged.join(name));
        let same = if name == "trials.csv" {
            csv_without(&a, &["plan_seconds"]) == csv_without(&b, &["plan_seconds"])
        } else if name == "anytime.csv" {
            csv_without(&a, &["seconds"]) == csv_without(&b, &["seconds"])
        } else if name == "summary.json" {
            json_without_timings(&a) == json_without_timings(&b)
        } else if name == "report.md" {
            markdown_without_timings(&a) == markdown_without_timings(&b)
        } else if name.ends_with(".log") {
            log_without_timings(&a) == log_without_timings(&b)
        } else if name.ends_with(".db") {
            db_without_timings(&a) == db_without_timings(&b)
        } else if name.starts_with("anytime_time_") || name.starts_with("first_solution_time_") {
            // Best cost against wall time, and the box plot of the wall time to the first
            // solution: figures of timings.
            continue;
        } else {
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap()
        };
        assert!(same, "{what}: {name} differs");
        compared += 1;
    }
    assert!(compared >= 10, "{what}: only {compared} files compared");
}

#[test]
fn merged_shards_give_the_unsharded_report_for_1_3_and_4_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    run(&mut sweep(&["--out", whole.to_str().unwrap()]));
    // The sweep writes the comparison's files and the ranking.
    let names = file_names(&whole);
    for f in [
        "report.md",
        "trials.csv",
        "sweep.md",
        "sweep.csv",
        "oscillator_u2.db",
    ] {
        assert!(names.contains(&f.to_string()), "{f} missing: {names:?}");
    }
    let trials = csv_without(&whole.join("trials.csv"), &[]);
    assert_eq!(trials.len() - 1, 9 * 3, "9 cells x 3 trials");
    for n in [1usize, 3, 4] {
        let shards = tmp.path().join(format!("shards-{n}"));
        for i in 1..=n {
            let out = run(&mut sweep(&[
                "--shard",
                &format!("{i}/{n}"),
                "--out",
                shards.to_str().unwrap(),
            ]));
            assert!(out.contains(&format!("shard {i}/{n}")), "{out}");
        }
        let merged = tmp.path().join(format!("merged-{n}"));
        run(bin().args([
            "merge",
            shards.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
            "--quiet",
        ]));
        assert_same_report(&whole, &merged, &format!("{n} shards"));
    }
}

#[test]
fn merge_refuses_missing_duplicated_and_foreign_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let shards = tmp.path().join("shards");
    for i in [1, 2] {
        run(&mut sweep(&[
            "--shard",
            &format!("{i}/3"),
            "--out",
            shards.to_str().unwrap(),
        ]));
    }
    let merge = |inputs: &[PathBuf], out: &Path| {
        let mut c = bin();
        c.arg("merge");
        c.args(inputs);
        c.args(["--out", out.to_str().unwrap(), "--quiet"]);
        c.output().unwrap()
    };
    let out = tmp.path().join("out");
    // Shard 3/3 missing.
    let o = merge(std::slice::from_ref(&shards), &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("missing shards: 3/3"),
        "{err}"
    );
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
    // Shard 2/3 twice (a copy under another name), 3/3 still missing.
    let copy = tmp.path().join("again");
    std::fs::create_dir_all(&copy).unwrap();
    std::fs::copy(
        shards.join("shard-2-of-3.json"),
        copy.join("shard-2-of-3.json"),
    )
    .unwrap();
    let o = merge(&[shards.clone(), copy.clone()], &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("duplicated: shard 2/3"),
        "{err}"
    );
    // A shard of another sweep (other trials): refused as foreign.
    let other = tmp.path().join("other");
    let mut c = bin();
    c.args([
        "sweep",
        "oscillator_u2",
        "--grid",
        GRID,
        "--trials",
        "2",
        "--quiet",
        "--shard",
        "3/3",
        "--out",
    ]);
    c.arg(&other);
    run(&mut c);
    let o = merge(&[shards.clone(), other.clone()], &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("shards of different sweeps"),
        "{err}"
    );
    assert!(!out.exists());
}
