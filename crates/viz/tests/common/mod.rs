//! Helpers of the viz tests: scratch directories, and reading a recording back through
//! `viz::readback`.

#![allow(dead_code)] // Each test binary uses a different part.

use std::path::{Path, PathBuf};

pub use viz::readback::Rrd;

/// The recording at `path`, decoded (the test fails with the read error).
pub fn read(path: &Path) -> Rrd {
    viz::readback::read(path).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh, empty directory for one test.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("viz-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Names of the files in `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
