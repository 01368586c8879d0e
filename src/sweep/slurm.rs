//! A sweep as a Slurm job array: one array task per shard, and the merge as a job that
//! depends on the whole array (`--dependency=afterok`), so it runs once every shard has
//! written its partial file, and never after a failed one.
//!
//! Files, in the job folder (`<report folder>.slurm/`): `array.sbatch` (the shards),
//! `merge.sbatch` (the merge), `submit.sh` (both sbatch calls, for a cluster's login node),
//! `shards/` (the partial files) and `logs/` (each task's output).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

/// The sbatch options passed through to both jobs.
#[derive(Debug, Clone, Default)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (per task), e.g. `00:10:00`.
    pub time: Option<String>,
    /// `--mem` (per task), e.g. `2G`.
    pub mem: Option<String>,
    /// `--cpus-per-task` (the trials of a shard run on that many threads).
    pub cpus_per_task: Option<u32>,
    /// Any other `#SBATCH` option, verbatim (e.g. `--account=abc`).
    pub extra: Vec<String>,
}

/// What the scripts run.
#[derive(Debug, Clone)]
pub struct SlurmJob {
    /// The job folder.
    pub dir: PathBuf,
    /// Number of shards (array tasks).
    pub shards: usize,
    /// The working directory of every task (the problem and grid arguments are relative to
    /// it; a cluster's shared file system must hold it).
    pub workdir: PathBuf,
    /// The rrt-control binary.
    pub binary: PathBuf,
    /// The sweep's arguments, as given: problem, `--grid FILE`, and `--trials N` if given.
    pub sweep_args: Vec<String>,
    /// The merged report folder.
    pub out: PathBuf,
    /// A short name for the jobs.
    pub name: String,
}

/// `text` quoted for a POSIX shell.
pub fn shell_quote(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

fn path_text(p: &Path) -> String {
    shell_quote(&p.display().to_string())
}

fn header(job: &SlurmJob, name: &str, output: &str, options: &SlurmOptions) -> String {
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(&format!("#SBATCH --job-name={}\n", shell_quote(name)));
    s.push_str(&format!(
        "#SBATCH --output={}\n",
        path_text(&job.dir.join("logs").join(output))
    ));
    if let Some(p) = &options.partition {
        s.push_str(&format!("#SBATCH --partition={}\n", shell_quote(p)));
    }
    if let Some(t) = &options.time {
        s.push_str(&format!("#SBATCH --time={}\n", shell_quote(t)));
    }
    if let Some(m) = &options.mem {
        s.push_str(&format!("#SBATCH --mem={}\n", shell_quote(m)));
    }
    if let Some(c) = options.cpus_per_task {
        s.push_str(&format!("#SBATCH --cpus-per-task={c}\n"));
    }
    for e in &options.extra {
        s.push_str(&format!("#SBATCH {e}\n"));
    }
    s
}

/// The job-array script.
pub fn array_script(job: &SlurmJob, options: &SlurmOptions) -> String {
    let mut s = header(
        job,
        &format!("{}-shards", job.name),
        "shard-%a.out",
        options,
    );
    s.push_str(&format!("#SBATCH --array=1-{}\n", job.shards));
    s.push_str(
        "# One task per shard of the sweep; each writes shards/shard-<i>-of-<n>.json whole.\n",
    );
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!("cd {}\n", path_text(&job.workdir)));
    let args: Vec<String> = job.sweep_args.iter().map(|a| shell_quote(a)).collect();
    let threads = if options.cpus_per_task.is_some() {
        "--threads \"${SLURM_CPUS_PER_TASK}\" "
    } else {
        ""
    };
    s.push_str(&format!(
        "exec {} {threads}sweep {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --out {} --quiet\n",
        path_text(&job.binary),
        args.join(" "),
        job.shards,
        path_text(&job.dir.join("shards"))
    ));
    s
}

/// The merge script (submitted with `--dependency=afterok:<array job>`).
pub fn merge_script(job: &SlurmJob, options: &SlurmOptions) -> String {
    let mut s = header(job, &format!("{}-merge", job.name), "merge.out", options);
    // A failed shard makes the dependency unsatisfiable: cancel the merge instead of leaving
    // it pending forever.
    s.push_str("#SBATCH --kill-on-invalid-dep=yes\n");
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!("cd {}\n", path_text(&job.workdir)));
    s.push_str(&format!(
        "exec {} merge {} --out {} --quiet\n",
        path_text(&job.binary),
        path_text(&job.dir.join("shards")),
        path_text(&job.out)
    ));
    s
}

/// submit.sh: the two sbatch calls (add `--wait` to block until the merge has finished).
pub fn submit_script(job: &SlurmJob) -> String {
    format!(
        r#"#!/usr/bin/env bash
# Submits the sweep's {n} shards as a job array and the merge as a job depending on all of
# them. `submit.sh --wait` returns when the merge has finished (its exit status).
set -euo pipefail
cd "$(dirname "$0")"
command -v sbatch >/dev/null || {{ echo "error: sbatch is not on PATH (is Slurm installed?)" >&2; exit 1; }}
array=$(sbatch --parsable array.sbatch)
array=${{array%%;*}}
echo "array job $array ({n} tasks)"
merge=$(sbatch --parsable --dependency=afterok:"$array" "$@" merge.sbatch)
echo "merge job ${{merge%%;*}} (after $array)"
"#,
        n = job.shards
    )
}

/// Write the three scripts into the job folder (and create `shards/`, `logs/`). Shard files
/// of an earlier job in `shards/` are removed, so the merge sees only this job's.
pub fn write_scripts(job: &SlurmJob, options: &SlurmOptions) -> Result<Vec<PathBuf>> {
    for sub in ["shards", "logs"] {
        let d = job.dir.join(sub);
        std::fs::create_dir_all(&d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let shards = job.dir.join("shards");
    let entries =
        std::fs::read_dir(&shards).with_context(|| format!("cannot read {}", shards.display()))?;
    for entry in entries.filter_map(|e| e.ok()) {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("shard-") && name.ends_with(".json") {
            std::fs::remove_file(entry.path()).with_context(|| {
                format!(
                    "cannot remove the old shard file {}",
                    entry.path().display()
                )
            })?;
        }
    }
    let files = [
        ("array.sbatch", array_script(job, options)),
        ("merge.sbatch", merge_script(job, options)),
        ("submit.sh", submit_script(job)),
    ];
    let mut out = Vec::new();
    for (name, text) in files {
        let path = job.dir.join(name);
        crate::output::write_atomic(&path, text.as_bytes())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))
                .with_context(|| format!("cannot make {} executable", path.display()))?;
        }
        out.push(path);
    }
    Ok(out)
}

/// Run `sbatch ARGS`, returning the job id; errors say whether sbatch is missing or the
/// cluster refused (with sbatch's own message).
fn sbatch(args: &[String]) -> Result<String> {
    let output = match Command::new("sbatch").args(args).output() {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
            "sbatch is not installed or not on PATH: --submit needs a Slurm cluster (on one \
             machine: .ci/slurm/start-cluster.sh); the scripts are written, submit them later \
             with submit.sh"
        ),
        Err(e) => return Err(e).context("cannot run sbatch"),
    };
    let stderr = String::from_utf8_lossy(&output.stderr).trim().to_string();
    if !output.status.success() {
        bail!(
            "sbatch {} failed ({}): {}{}",
            args.join(" "),
            output.status,
            if stderr.is_empty() {
                "no message"
            } else {
                &stderr
            },
            if stderr.contains("Unable to contact") || stderr.contains("Connection refused") {
                " -- is the cluster up? (`sinfo`; on one machine: .ci/slurm/start-cluster.sh)"
            } else {
                ""
            }
        );
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let id = stdout.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() {
        bail!("sbatch printed no job id (stderr: {stderr})");
    }
    Ok(id)
}

/// Submit the array, then the merge depending on it; with `wait`, block until the merge
/// has finished (`sbatch --wait`). Returns (array job id, merge job id).
pub fn submit(job: &SlurmJob, wait: bool) -> Result<(String, String)> {
    let array = sbatch(&[
        "--parsable".into(),
        job.dir.join("array.sbatch").display().to_string(),
    ])?;
    let mut args = vec![
        "--parsable".to_string(),
        format!("--dependency=afterok:{array}"),
    ];
    if wait {
        args.push("--wait".into());
    }
    args.push(job.dir.join("merge.sbatch").display().to_string());
    let merge = sbatch(&args).with_context(|| {
        format!("the array job {array} was submitted; the merge job could not be (scancel {array})")
    })?;
    Ok((array, merge))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job() -> SlurmJob {
        SlurmJob {
            dir: PathBuf::from("/data/run.slurm"),
            shards: 4,
            workdir: PathBuf::from("/data/my project"),
            binary: PathBuf::from("/opt/rrt-control"),
            sweep_args: vec!["oscillator_u2".into(), "--grid".into(), "g.toml".into()],
            out: PathBuf::from("/data/run"),
            name: "sweep".into(),
        }
    }

    #[test]
    fn the_array_script_runs_one_shard_per_task_with_the_flags_passed_through() {
        let options = SlurmOptions {
            partition: Some("short".into()),
            time: Some("00:10:00".into()),
            mem: Some("2G".into()),
            cpus_per_task: Some(2),
            extra: vec!["--account=abc".into()],
        };
        let s = array_script(&job(), &options);
        for line in [
            "#SBATCH --array=1-4",
            "#SBATCH --partition=short",
            "#SBATCH --time=00:10:00",
            "#SBATCH --mem=2G",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --account=abc",
            "cd '/data/my project'",
        ] {
            assert!(s.lines().any(|l| l == line), "no `{line}` in\n{s}");
        }
        assert!(
            s.contains("--shard \"${SLURM_ARRAY_TASK_ID}/4\" --out /data/run.slurm/shards"),
            "{s}"
        );
        let m = merge_script(&job(), &options);
        assert!(
            m.contains("merge /data/run.slurm/shards --out /data/run"),
            "{m}"
        );
        assert!(m.contains("--kill-on-invalid-dep=yes"), "{m}");
        assert!(submit_script(&job()).contains("--dependency=afterok:\"$array\""));
    }

    #[test]
    fn writing_the_scripts_removes_an_earlier_jobs_shards() {
        let tmp = tempfile::tempdir().unwrap();
        let mut j = job();
        j.dir = tmp.path().join("run.slurm");
        std::fs::create_dir_all(j.dir.join("shards")).unwrap();
        std::fs::write(j.dir.join("shards/shard-1-of-2.json"), "{}").unwrap();
        std::fs::write(j.dir.join("shards/notes.txt"), "kept").unwrap();
        let files = write_scripts(&j, &SlurmOptions::default()).unwrap();
        assert_eq!(files.len(), 3);
        assert!(!j.dir.join("shards/shard-1-of-2.json").exists());
        assert!(j.dir.join("shards/notes.txt").exists());
        assert!(j.dir.join("logs").is_dir());
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(j.dir.join("submit.sh"))
                .unwrap()
                .permissions()
                .mode();
            assert_eq!(mode & 0o111, 0o111, "{mode:o}");
        }
    }

    #[test]
    fn shell_quote_leaves_plain_words_and_quotes_the_rest() {
        assert_eq!(shell_quote("a/b-c.toml"), "a/b-c.toml");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote(""), "''");
    }
}
