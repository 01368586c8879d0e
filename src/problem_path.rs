//! Resolving a `<problem>` argument: a path to a TOML file, or a name in `problems/`.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

/// The directories searched for `problems/<name>.toml`: the current directory's
/// `problems/`, then the one shipped with this source tree.
fn problem_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![PathBuf::from("problems")];
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    if shipped != dirs[0] {
        dirs.push(shipped);
    }
    dirs
}

/// The problem file that `arg` names.
pub fn resolve_problem(arg: &str) -> Result<PathBuf> {
    let as_path = Path::new(arg);
    if as_path.is_file() {
        return Ok(as_path.to_path_buf());
    }
    let looks_like_path = arg.contains('/') || arg.ends_with(".toml");
    if !looks_like_path {
        for dir in problem_dirs() {
            let candidate = dir.join(format!("{arg}.toml"));
            if candidate.is_file() {
                return Ok(candidate);
            }
        }
    }
    let mut known: Vec<String> = problem_dirs()
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let p = e.path();
            if p.extension()? != "toml" {
                return None;
            }
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    known.sort();
    known.dedup();
    if looks_like_path {
        bail!("problem file `{arg}` does not exist");
    }
    bail!(
        "no problem `{arg}`: not a file, and no problems/{arg}.toml (known problems: {})",
        if known.is_empty() {
            "none".to_string()
        } else {
            known.join(", ")
        }
    )
}
