//! Reliability through the binary (issue 14): bad flags are refused before any work, a
//! bounded pass of problem-file mutants through `run`, `reference` and `compare` ends in
//! exit code 0, 1 or 2 without a panic or a timeout, and the report folder is whole at every
//! moment: a second concurrent `compare` is refused, SIGTERM stops it within a second and
//! removes what was half-written, and a SIGKILL at any moment leaves a complete report.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rrt-control"));
    c.env("RUST_BACKTRACE", "0");
    c
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("problems/{name}.toml")),
    )
    .unwrap()
}

/// Wait for `child` at most `limit`; kill it and return `None` past that.
fn wait_for(mut child: Child, limit: Duration) -> Option<(Option<i32>, String)> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            if let Some(mut s) = child.stderr.take() {
                use std::io::Read;
                s.read_to_string(&mut err).unwrap();
            }
            return Some((status.code(), err));
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Run `args` in `cwd` with a time limit: (exit code, stderr, seconds).
fn run_in(cwd: &Path, args: &[&str], limit: Duration) -> (Option<i32>, String, f64) {
    let start = Instant::now();
    let child = bin()
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    match wait_for(child, limit) {
        Some((code, err)) => (code, err, start.elapsed().as_secs_f64()),
        None => panic!("`rrt-control {}` ran past {limit:?}", args.join(" ")),
    }
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "fixture lacks `{from}`");
    text.replacen(from, to, 1)
}

/// The mutants of the CLI pass: (label, problem text). The issue's failures are among them.
fn mutants() -> Vec<(String, String)> {
    let o = shipped("oscillator");
    let p = shipped("pendulum");
    let mut v: Vec<(String, String)> = [
        ("dt", "dt = 0.1", "dt = 1e-10"),
        ("dt", "dt = 0.1", "dt = 2.5e-9"),
        ("dt", "dt = 0.1", "dt = 1e-300"),
        ("dt", "dt = 0.1", "dt = -0.1"),
        ("dt", "dt = 0.1", "dt = nan"),
        ("dt", "dt = 0.1", "dt = inf"),
        ("t_max", "t_max = 100.0", "t_max = 1e308"),
        ("t_max", "t_max = 100.0", "t_max = 1000000.0"),
        ("goal_tol", "\ngoal_tol = 0.1\n", "\ngoal_tol = 10\n"),
        ("goal_tol", "\ngoal_tol = 0.1\n", "\ngoal_tol = 1e-300\n"),
        ("u_max", "u_max = [3.0]", "u_max = [4294967295]"),
        ("u_max", "u_max = [3.0]", "u_max = [1e308]"),
        (
            "state_min",
            "state_min = [-2.0, -2.0]",
            "state_min = [-1e200, -2.0]",
        ),
        (
            "state swap",
            "state_min = [-2.0, -2.0]",
            "state_min = [2.0, 2.0]",
        ),
        ("omega", "omega = 1.0", "omega = 1e300"),
        ("omega", "omega = 1.0", "omega = -1.0"),
        (
            "integrator",
            "kind = \"exact\"",
            "kind = \"exact\"\nsteps = 4",
        ),
        ("name", "name = \"oscillator\"", "name = \"../escaped\""),
        ("trials", "trials = 1000\n", "trials = 1000000000\n"),
        ("paper", "cost = 3.006", "cost = nan"),
        (
            "planners",
            "planners = [\"paper\", \"paper-c2f\"]",
            "planners = [\"paper\", \"paper\"]",
        ),
        ("x0", "x0 = [0.0, 0.0]", "x0 = [0.0]"),
        ("x0", "x0 = [0.0, 0.0]", "x0 = \"origin\""),
        (
            "checkpoints",
            "checkpoints = [1000, 10000]",
            "checkpoints = [0]",
        ),
        ("problem", "[problem]", "[problems]"),
    ]
    .iter()
    .map(|(label, from, to)| (format!("{label}: {}", to.trim()), edit(&o, from, to)))
    .collect();
    v.push(("truncated".into(), o[..o.len() / 2].to_string()));
    v.push((
        "garbage".into(),
        format!("{}\u{0}]]=[\"{}", &o[..700], &o[700..]),
    ));
    v.push(("empty".into(), String::new()));
    v.push((
        "no experiments".into(),
        o[..o.find("[experiments.").unwrap()].to_string(),
    ));
    v.push((
        "rk4 steps".into(),
        edit(&p, "steps = 1", "steps = 4294967295"),
    ));
    v.push((
        "pendulum t_max".into(),
        edit(&p, "t_max = 2500.0", "t_max = 1e9"),
    ));
    v
}

/// Every mutant through `run`, `reference` and `compare` (small budgets): exit 0, 1 or 2,
/// never a panic, within the time limit, and nothing written outside the output folder.
#[test]
fn mutants_exit_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let limit = Duration::from_secs(120);
    let mut runs = 0;
    for (i, (label, text)) in mutants().iter().enumerate() {
        let file = dir.path().join(format!("m{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let f = file.to_str().unwrap();
        let out = dir.path().join(format!("out{i}"));
        let commands: [Vec<&str>; 3] = [
            vec!["run", f],
            vec!["reference", f, "--horizon", "1.8"],
            vec![
                "compare",
                f,
                "--no-rrd",
                "--quiet",
                "--trials",
                "2",
                "--out",
                out.to_str().unwrap(),
            ],
        ];
        for args in &commands {
            let (code, err, _) = run_in(dir.path(), args, limit);
            runs += 1;
            assert!(
                matches!(code, Some(0..=2)),
                "{label}: `{}` exited {code:?}: {err}",
                args.join(" ")
            );
            assert!(!err.contains("panicked"), "{label}: panicked: {err}");
            if code != Some(0) {
                assert!(err.starts_with("error: "), "{label}: {err}");
            }
        }
    }
    assert!(runs >= 90, "{runs} runs");
    // `name = "../escaped"` wrote nothing outside the temp folder's reports/.
    assert!(!dir.path().join("escaped").exists());
    assert!(!dir.path().parent().unwrap().join("escaped").exists());
}

#[test]
fn flags_beyond_their_limits_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let quick = Duration::from_secs(20);
    let (code, err, _) = run_in(
        dir.path(),
        &["--threads", "100000", "run", "oscillator"],
        quick,
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("1024"), "{err}");
    let (code, err, _) = run_in(
        dir.path(),
        &["compare", "oscillator", "--trials", "1000000000"],
        quick,
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("MAX_TRIALS"), "{err}");
    let (code, err, _) = run_in(
        dir.path(),
        &[
            "experiment",
            "oscillator",
            "single",
            "--trials",
            "1000000000",
        ],
        quick,
    );
    assert_eq!(code, Some(1), "{err}");
    for h in ["1e6", "1e300"] {
        let (code, err, secs) = run_in(
            dir.path(),
            &["reference", "oscillator", "--horizon", h],
            quick,
        );
        assert_eq!(code, Some(1), "{err}");
        assert!(err.contains("reference::MAX_STEPS"), "{err}");
        assert!(secs < 10.0, "--horizon {h} took {secs} s");
    }
    // --out a file: refused before cart_pole's trials (minutes) start.
    let file = dir.path().join("a_file");
    std::fs::write(&file, "x").unwrap();
    let (code, err, secs) = run_in(
        dir.path(),
        &["compare", "cart_pole", "--out", file.to_str().unwrap()],
        quick,
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("is a file, not a folder"), "{err}");
    assert!(secs < 10.0, "{secs} s");
}

/// Sorted names in `dir`.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The report in `out` is complete: summary.json parses and lists exactly the files there.
fn assert_complete(out: &Path) {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let mut files: Vec<String> = summary["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    files.sort();
    assert_eq!(
        names(out),
        files,
        "{} is not one complete report",
        out.display()
    );
}

fn spawn_compare(cwd: &Path, problem: &str, out: &Path, extra: &[&str]) -> Child {
    bin()
        .args(["compare", problem, "--quiet", "--no-rrd", "--out"])
        .arg(out)
        .args(extra)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn wait_until(what: &str, limit: Duration, cond: impl Fn() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(
            start.elapsed() < limit,
            "{what} did not happen within {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_second_run_is_refused_and_sigterm_removes_the_half_written_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cart_pole");
    // A previous report (a complete one, as far as its summary says).
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("report.md"), "old").unwrap();
    std::fs::write(
        out.join("summary.json"),
        r#"{"files": ["report.md", "summary.json"]}"#,
    )
    .unwrap();
    let first = spawn_compare(dir.path(), "cart_pole", &out, &[]);
    let staging = dir
        .path()
        .join(format!(".cart_pole.staging-{}", first.id()));
    wait_until(
        "the first run's staging folder",
        Duration::from_secs(30),
        || staging.is_dir(),
    );
    // The second run into the same folder is refused at once.
    let (code, err, secs) = run_in(
        dir.path(),
        &[
            "compare",
            "cart_pole",
            "--no-rrd",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(20),
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("another `rrt-control compare`"), "{err}");
    assert!(err.contains(&format!("pid {}", first.id())), "{err}");
    assert!(secs < 5.0, "{secs} s");
    // SIGTERM mid-trials: out within a second, nothing half-written left.
    let pid = first.id() as libc::pid_t;
    let t0 = Instant::now();
    // SAFETY: kill(2) on the child we spawned.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let (code, err) = wait_for(first, Duration::from_secs(5)).expect("stopped");
    let stopped = t0.elapsed().as_secs_f64();
    assert!(stopped < 1.0, "SIGTERM took {stopped} s");
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(
        names(dir.path()),
        ["cart_pole"],
        "leftovers beside the report"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        "old"
    );
    assert_complete(&out);
}

#[test]
fn a_sigkill_at_any_moment_leaves_a_complete_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("osc");
    let args = ["--trials", "4"];
    let mut first = spawn_compare(dir.path(), "oscillator", &out, &args);
    assert!(first.wait().unwrap().success());
    assert_complete(&out);
    let t0 = Instant::now();
    let full = {
        let mut c = spawn_compare(dir.path(), "oscillator", &out, &args);
        assert!(c.wait().unwrap().success());
        t0.elapsed()
    };
    // Kill at moments spread over a whole run, the file-writing stage included.
    let steps = 12;
    for k in 0..steps {
        let at = full.mul_f64(k as f64 / steps as f64 + 0.02);
        let mut child = spawn_compare(dir.path(), "oscillator", &out, &args);
        std::thread::sleep(at);
        let _ = child.kill();
        let _ = child.wait();
        assert_complete(&out);
    }
    // The next run removes whatever the killed runs left beside the report.
    let mut last = spawn_compare(dir.path(), "oscillator", &out, &args);
    assert!(last.wait().unwrap().success());
    assert_complete(&out);
    assert_eq!(names(dir.path()), ["osc"]);
}

/// An experiment where no planner succeeds still writes its report: 0% success, no ratio
/// or anytime figure, and the checks that need successes named as failing with --check.
#[test]
fn a_run_that_finds_nothing_still_reports() {
    let dir = tempfile::tempdir().unwrap();
    let text = shipped("oscillator")
        .lines()
        .map(|l| {
            if l.starts_with("max_iter = ") {
                "max_iter = 1".to_string()
            } else if l.starts_with("t_max = ") {
                "t_max = 0.1".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let file = dir.path().join("nothing.toml");
    std::fs::write(&file, text).unwrap();
    let out: PathBuf = dir.path().join("nothing");
    let args = [
        "compare",
        file.to_str().unwrap(),
        "--no-rrd",
        "--quiet",
        "--trials",
        "3",
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, err, _) = run_in(dir.path(), &args, Duration::from_secs(120));
    assert_eq!(code, Some(0), "{err}");
    assert_complete(&out);
    let files = names(&out);
    assert!(!files.iter().any(|f| f.starts_with("ratios_")), "{files:?}");
    assert!(
        !files.iter().any(|f| f.starts_with("anytime_")),
        "{files:?}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("0.0%"), "{report}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let rate = summary["experiments"][0]["planners"][0]["summary"]["success"]["rate"]
        .as_f64()
        .unwrap();
    assert_eq!(rate, 0.0);
    // --check names the failures and exits 1, after writing the report.
    let mut with_check = args.to_vec();
    with_check.push("--check");
    let (code, err, _) = run_in(dir.path(), &with_check, Duration::from_secs(120));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("check failed: "), "{err}");
}

/// `--time-limit` stops a long comparison cleanly: the report is written whole, the trials
/// it cut short or never started are marked unfinished (trials.csv, report.md), and
/// `--check` fails on them. `--max-memory` refuses, before any trial, trees beyond it, with
/// the estimate; bad values of both flags are refused by the parser.
#[test]
fn the_time_limit_marks_unfinished_trials_and_the_memory_cap_refuses_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cut");
    let args = [
        "--time-limit",
        "3s",
        "compare",
        "cart_pole",
        "--no-rrd",
        "--quiet",
        "--check",
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, err, secs) = run_in(dir.path(), &args, Duration::from_secs(300));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("UNFINISHED"), "{err}");
    assert!(secs < 120.0, "--time-limit 3s took {secs} s");
    assert_complete(&out);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("Unfinished: the command's `--time-limit` ran out"),
        "{report}"
    );
    let mut csv = csv::Reader::from_path(out.join("trials.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (unfinished, reason) = (col("unfinished"), col("stop_reason"));
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    let cut: Vec<&csv::StringRecord> = rows.iter().filter(|r| &r[unfinished] == "true").collect();
    assert!(!cut.is_empty(), "no trial marked unfinished");
    assert!(cut.iter().all(|r| &r[reason] == "deadline"));

    let (code, err, secs) = run_in(
        dir.path(),
        &["--max-memory", "10M", "compare", "cart_pole", "--no-rrd"],
        Duration::from_secs(60),
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("planners.") && err.contains("beyond --max-memory 10.0 MiB"),
        "{err}"
    );
    assert!(secs < 20.0, "the memory check took {secs} s");
    for bad in [
        ["--time-limit", "0", "run", "oscillator"],
        ["--time-limit", "soon", "run", "oscillator"],
        ["--max-memory", "12Q", "run", "oscillator"],
    ] {
        let (code, err, _) = run_in(dir.path(), &bad, Duration::from_secs(20));
        assert_eq!(code, Some(2), "{bad:?}: {err}");
        assert!(err.contains(bad[0]), "{bad:?}: {err}");
    }
}
