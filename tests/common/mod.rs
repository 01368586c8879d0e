//! What the end-to-end tests share: running the release-or-debug CLI of this build.

use std::path::Path;
use std::process::Command;

/// Runs `rrt-control compare <problem> --quiet --out <out> <extra...>` from the repository
/// root (so problem names resolve to problems/*.toml) and panics with its stderr unless it
/// succeeds.
pub fn compare(problem: &str, out: &Path, extra: &[&str]) {
    let run = Command::new(env!("CARGO_BIN_EXE_rrt-control"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["compare", problem, "--quiet"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("rrt-control runs");
    assert!(
        run.status.success(),
        "compare {problem} failed ({:?}):\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
}
