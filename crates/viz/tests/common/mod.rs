//! Helpers of the viz tests: scratch directories, and reading a recording back through
//! `viz::readback`.

#![allow(dead_code)] // Each test binary uses a different part.

use std::path::Path;

pub use viz::readback::Rrd;

/// The recording at `path`, decoded (the test fails with the read error).
pub fn read(path: &Path) -> Rrd {
    viz::readback::read(path).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh, empty directory for one test, removed when dropped.
pub struct ScratchDir(tempfile::TempDir);

impl std::ops::Deref for ScratchDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

/// A new [`ScratchDir`] `viz-<name>-<random>` under the target's tmp directory: unique, so
/// concurrent runs of the same tests (other checkouts sharing the target dir) cannot collide.
pub fn scratch_dir(name: &str) -> ScratchDir {
    let dir = tempfile::Builder::new()
        .prefix(&format!("viz-{name}-"))
        .tempdir_in(env!("CARGO_TARGET_TMPDIR"))
        .expect("scratch dir");
    ScratchDir(dir)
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
