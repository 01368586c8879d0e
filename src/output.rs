//! Writing output whole or not at all.
//!
//! - One file: [`write_atomic`] writes a temp file in the same folder, then renames it.
//! - A whole report folder: [`ReportDir::prepare`] checks the output folder and locks it
//!   before any work is done, and hands out a [`Staging`] folder beside it
//!   (`<parent>/.<name>.staging-<pid>`) to write every file into; [`Staging::commit`] swaps
//!   it in with one atomic `renameat2(RENAME_EXCHANGE)` (Linux; elsewhere two renames). So
//!   `compare` stopped at any moment leaves either the previous complete report or the new
//!   complete one. A staging folder that is dropped without a commit (an error) is removed;
//!   one left by a SIGKILL is removed by the next run into the same folder.
//! - The lock (`<parent>/.<name>.lock`, an advisory `flock` released by the kernel when the
//!   process dies) makes a second concurrent `compare` into the same folder refuse with an
//!   error instead of racing.
//! - SIGINT and SIGTERM (ctrlc, `termination` feature): the handler removes every staging
//!   folder and lock of the process and exits with status 130 at once, leaving the previous
//!   report as it was.

use std::fs::{File, TryLockError};
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::{Mutex, Once};

use anyhow::{Context, Result, bail};

/// Write `bytes` to `path` atomically (temp file + rename in the same directory).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let written = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("cannot write {}", path.display()));
    }
    Ok(())
}

/// `dir/name`, where `name` must be one plain file name (no separator, not `.` or `..`), so
/// that a name taken from input (a problem or experiment name) cannot escape `dir`.
pub fn report_file(dir: &Path, name: &str) -> Result<PathBuf> {
    let mut components = Path::new(name).components();
    let plain = matches!(
        (components.next(), components.next()),
        (Some(Component::Normal(_)), None)
    ) && !name.contains(['/', '\\', '\0']);
    if !plain {
        bail!(
            "refusing to write `{}`: an output file name must be a plain file name inside {}",
            name.escape_debug(),
            dir.display()
        );
    }
    Ok(dir.join(name))
}

/// Whether `name` is a file that `compare` writes into a report folder (or a temp file of
/// one): only a folder holding nothing else is replaced by a new report.
fn is_report_file(name: &str) -> bool {
    matches!(
        name,
        "report.md" | "trials.csv" | "anytime.csv" | "summary.json" | "sweep.md" | "sweep.csv"
    ) || name.ends_with(".svg")
        || name.ends_with(".rrd")
        || name.ends_with(".rrd.tmp")
        || name.ends_with(".log")
        || name.ends_with(".db")
        || (name.starts_with('.') && name.contains(".tmp-"))
}

/// A report folder about to be written: see [`ReportDir::prepare`].
pub struct ReportDir;

/// The staging folder of a report being written, and the lock on its output folder.
///
/// Write every file into [`Staging::path`], then [`Staging::commit`]. Dropped without a
/// commit, it removes the staging folder and the lock and leaves the output folder as it was.
pub struct Staging {
    out: PathBuf,
    staging: PathBuf,
    lock_path: PathBuf,
    /// Holds the advisory lock while open.
    _lock: File,
    committed: bool,
}

/// Staging folders and locks of this process, removed by the signal handler.
static ACTIVE: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());
static HANDLER: Once = Once::new();

fn active() -> std::sync::MutexGuard<'static, Vec<(PathBuf, PathBuf)>> {
    ACTIVE
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// SIGINT and SIGTERM: remove what is half-written and exit (status 130). The handler runs
/// on its own thread; [`Staging::commit`] holds the same mutex while it swaps, so a signal
/// during the swap waits for it to finish (milliseconds).
fn install_signal_handler() {
    if crate::cancel::host_handles_signals() {
        return;
    }
    HANDLER.call_once(|| {
        let installed = ctrlc::set_handler(|| {
            let list = active();
            for (staging, lock) in list.iter() {
                let _ = std::fs::remove_dir_all(staging);
                let _ = std::fs::remove_file(lock);
            }
            eprintln!(
                "interrupted: removed the half-written report; the previous report (if any) is unchanged"
            );
            std::process::exit(130);
        });
        if let Err(e) = installed {
            eprintln!("warning: cannot handle SIGINT/SIGTERM ({e}); an interrupted run may leave a staging folder behind");
        }
    });
}

impl ReportDir {
    /// Check that `out` can receive a report and lock it, before any work is done.
    ///
    /// Refused with the reason: `out` is a file or a symbolic link, holds anything
    /// `compare` does not write (it would be replaced), its parent cannot be created or
    /// written, or another process holds the lock. Stale staging folders of an earlier,
    /// killed run into the same folder are removed.
    pub fn prepare(out: &Path) -> Result<Staging> {
        let out = resolve(out)?;
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .context("the output folder has no name")?;
        let parent = out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        check_target(&out)?;
        std::fs::create_dir_all(&parent).with_context(|| {
            format!(
                "cannot create the output folder's parent {}",
                parent.display()
            )
        })?;
        let lock_path = parent.join(format!(".{name}.lock"));
        let lock = acquire_lock(&lock_path, &out)?;
        // We hold the lock: any staging or old folder of this output is a killed run's.
        let stale: Vec<PathBuf> = std::fs::read_dir(&parent)
            .with_context(|| format!("cannot read {}", parent.display()))?
            .filter_map(|e| e.ok())
            .filter(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with(&format!(".{name}.staging-"))
                    || n.starts_with(&format!(".{name}.old-"))
            })
            .map(|e| e.path())
            .collect();
        for s in stale {
            std::fs::remove_dir_all(&s).with_context(|| {
                format!("cannot remove the stale staging folder {}", s.display())
            })?;
        }
        let staging = parent.join(format!(".{name}.staging-{}", std::process::id()));
        if let Err(e) = std::fs::create_dir(&staging) {
            let _ = std::fs::remove_file(&lock_path);
            return Err(e).with_context(|| {
                format!(
                    "cannot create a folder in {} (is it writable?)",
                    parent.display()
                )
            });
        }
        install_signal_handler();
        active().push((staging.clone(), lock_path.clone()));
        Ok(Staging {
            out,
            staging,
            lock_path,
            _lock: lock,
            committed: false,
        })
    }
}

/// `out` with a name: `.` and `..` resolve to the folder they mean.
fn resolve(out: &Path) -> Result<PathBuf> {
    if out.as_os_str().is_empty() {
        bail!("the output folder is empty (give --out DIR)");
    }
    if out.file_name().is_some() {
        return Ok(out.to_path_buf());
    }
    let abs = std::fs::canonicalize(out)
        .with_context(|| format!("cannot resolve the output folder {}", out.display()))?;
    if abs.file_name().is_none() {
        bail!(
            "the output folder {} has no name (it is the root)",
            out.display()
        );
    }
    Ok(abs)
}

/// `out` is absent, or a folder holding only report files.
fn check_target(out: &Path) -> Result<()> {
    let meta = match std::fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => {
            return Err(e)
                .with_context(|| format!("cannot use {} as the output folder", out.display()));
        }
    };
    if meta.file_type().is_symlink() {
        bail!(
            "the output folder {} is a symbolic link; give the folder it points to",
            out.display()
        );
    }
    if !meta.is_dir() {
        bail!(
            "the output folder {} is a file, not a folder",
            out.display()
        );
    }
    for entry in std::fs::read_dir(out).with_context(|| format!("cannot read {}", out.display()))? {
        let entry = entry.with_context(|| format!("cannot read {}", out.display()))?;
        let n = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if !is_file || !is_report_file(&n) {
            bail!(
                "the output folder {} holds `{n}`, which `compare` did not write; the new report \
                 replaces the whole folder, so give an empty or new folder, or a previous \
                 report's",
                out.display()
            );
        }
    }
    Ok(())
}

/// Take the advisory lock at `path` (created if absent), or refuse naming its holder.
fn acquire_lock(path: &Path, out: &Path) -> Result<File> {
    for _ in 0..100 {
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .with_context(|| {
                format!(
                    "cannot create the lock file {} (is {} writable?)",
                    path.display(),
                    path.parent().unwrap_or(Path::new(".")).display()
                )
            })?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let holder = std::fs::read_to_string(path).unwrap_or_default();
                let holder = holder.trim();
                bail!(
                    "another `rrt-control compare`{} is writing a report into {}; wait for it to \
                     finish or give another --out",
                    if holder.is_empty() {
                        String::new()
                    } else {
                        format!(" (pid {holder})")
                    },
                    out.display()
                );
            }
            Err(TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", path.display()));
            }
        }
        // The holder before us may have removed the file between our open and our lock:
        // the lock counts only if the path still names the file we locked.
        if same_file(&file, path) {
            file.set_len(0)?;
            write!(file, "{}", std::process::id())?;
            return Ok(file);
        }
    }
    bail!(
        "cannot take the lock {} (it keeps being replaced)",
        path.display()
    )
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl Staging {
    /// The folder to write the report's files into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Swap the staging folder in as the output folder (atomically where the system allows)
    /// and release the lock. The previous report is removed.
    pub fn commit(mut self) -> Result<()> {
        let mut list = active();
        let out_exists = std::fs::symlink_metadata(&self.out).is_ok();
        if out_exists {
            match exchange(&self.staging, &self.out) {
                Ok(()) => {}
                Err(e) if exchange_unsupported(&e) => {
                    // Two renames: between them the output folder is briefly absent.
                    let old = self.staging.with_file_name(
                        self.staging
                            .file_name()
                            .map(|n| n.to_string_lossy().replace(".staging-", ".old-"))
                            .unwrap_or_default(),
                    );
                    std::fs::rename(&self.out, &old)
                        .with_context(|| format!("cannot move {} aside", self.out.display()))?;
                    std::fs::rename(&self.staging, &self.out).with_context(|| {
                        format!("cannot move the new report into {}", self.out.display())
                    })?;
                    std::fs::rename(&old, &self.staging)?;
                }
                Err(e) => {
                    return Err(e).with_context(|| {
                        format!("cannot swap the new report into {}", self.out.display())
                    });
                }
            }
            // The staging path now holds the previous report.
            std::fs::remove_dir_all(&self.staging).with_context(|| {
                format!(
                    "cannot remove the previous report {}",
                    self.staging.display()
                )
            })?;
        } else {
            std::fs::rename(&self.staging, &self.out).with_context(|| {
                format!("cannot move the new report into {}", self.out.display())
            })?;
        }
        if let Some(parent) = self.out.parent()
            && let Ok(dir) = File::open(if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            })
        {
            let _ = dir.sync_all();
        }
        self.committed = true;
        let _ = std::fs::remove_file(&self.lock_path);
        list.retain(|(s, _)| s != &self.staging);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        let mut list = active();
        let _ = std::fs::remove_dir_all(&self.staging);
        let _ = std::fs::remove_file(&self.lock_path);
        list.retain(|(s, _)| s != &self.staging);
    }
}

/// Exchange two paths atomically (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let ca = CString::new(a.as_os_str().as_bytes())?;
    let cb = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both are valid NUL-terminated paths; the syscall reads them and nothing else.
    let r = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

fn exchange_unsupported(e: &std::io::Error) -> bool {
    #[cfg(target_os = "linux")]
    if matches!(e.raw_os_error(), Some(libc::EINVAL | libc::ENOSYS)) {
        return true;
    }
    e.kind() == std::io::ErrorKind::Unsupported
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("a.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let entries: Vec<_> = std::fs::read_dir(path.parent().unwrap()).unwrap().collect();
        assert_eq!(entries.len(), 1);
    }

    #[test]
    fn a_failed_write_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"old").unwrap();
        // The target is now a directory: the rename must fail and the temp file go away.
        let blocked = dir.path().join("blocked");
        std::fs::create_dir_all(blocked.join("x")).unwrap();
        assert!(write_atomic(&blocked, b"new").is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let temps = std::fs::read_dir(dir.path())
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .contains(".tmp-")
            })
            .count();
        assert_eq!(temps, 0);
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

    /// A report with `files`, each holding `tag`, committed into `out`.
    fn write_report(out: &Path, files: &[&str], tag: &str) {
        let staging = ReportDir::prepare(out).unwrap();
        for f in files {
            write_atomic(&report_file(staging.path(), f).unwrap(), tag.as_bytes()).unwrap();
        }
        staging.commit().unwrap();
    }

    #[test]
    fn a_commit_replaces_the_whole_report_and_leaves_nothing_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("reports").join("osc");
        write_report(&out, &["report.md", "a.svg", "old.svg"], "old");
        assert_eq!(names(&out), ["a.svg", "old.svg", "report.md"]);
        write_report(&out, &["report.md", "a.svg", "summary.json"], "new");
        // Exactly the new files: `old.svg` of the previous run is gone, no mix.
        assert_eq!(names(&out), ["a.svg", "report.md", "summary.json"]);
        assert_eq!(std::fs::read_to_string(out.join("a.svg")).unwrap(), "new");
        // No staging folder, old folder or lock left beside it.
        assert_eq!(names(&dir.path().join("reports")), ["osc"]);
    }

    #[test]
    fn a_failed_or_killed_run_leaves_the_old_report_intact() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("osc");
        write_report(&out, &["report.md", "a.svg"], "old");
        // A run that fails half-way: the staging folder is dropped without a commit.
        {
            let staging = ReportDir::prepare(&out).unwrap();
            write_atomic(&staging.path().join("a.svg"), b"new").unwrap();
            write_atomic(&staging.path().join("b.svg"), b"new").unwrap();
        }
        assert_eq!(names(&out), ["a.svg", "report.md"]);
        assert_eq!(std::fs::read_to_string(out.join("a.svg")).unwrap(), "old");
        assert_eq!(names(dir.path()), ["osc"]);
        // What a run SIGKILLed half-way leaves: its staging folder with some new files, and
        // its lock file, unlocked (the kernel releases a dead process's flock).
        let left = dir.path().join(".osc.staging-4194999");
        std::fs::create_dir(&left).unwrap();
        std::fs::write(left.join("a.svg"), b"new").unwrap();
        std::fs::write(left.join(".report.md.tmp-4194999"), b"ne").unwrap();
        std::fs::write(dir.path().join(".osc.lock"), b"4194999").unwrap();
        // The old report is untouched by it.
        assert_eq!(names(&out), ["a.svg", "report.md"]);
        assert_eq!(std::fs::read_to_string(out.join("a.svg")).unwrap(), "old");
        // The next run removes the killed run's leftovers and writes its report.
        write_report(&out, &["report.md"], "next");
        assert!(!left.exists());
        assert_eq!(names(&out), ["report.md"]);
        assert_eq!(names(dir.path()), ["osc"]);
    }

    #[test]
    fn a_second_concurrent_run_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("osc");
        let first = ReportDir::prepare(&out).unwrap();
        let e = ReportDir::prepare(&out).err().expect("locked");
        let msg = format!("{e:#}");
        assert!(msg.contains("another `rrt-control compare`"), "{msg}");
        assert!(
            msg.contains(&format!("pid {}", std::process::id())),
            "{msg}"
        );
        first.commit().unwrap();
        // Released: a new run may start.
        ReportDir::prepare(&out).unwrap().commit().unwrap();
        assert!(out.is_dir());
    }

    #[test]
    fn bad_output_folders_are_refused_before_any_work() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a_file");
        std::fs::write(&file, b"x").unwrap();
        let e = format!("{:#}", ReportDir::prepare(&file).err().unwrap());
        assert!(e.contains("is a file, not a folder"), "{e}");
        let e = format!("{:#}", ReportDir::prepare(&file.join("sub")).err().unwrap());
        assert!(e.contains("cannot"), "{e}");
        // A folder with other things in it would be replaced: refused, untouched.
        let src = dir.path().join("src");
        std::fs::create_dir_all(src.join("nested")).unwrap();
        std::fs::write(src.join("main.rs"), b"fn main() {}").unwrap();
        let e = format!("{:#}", ReportDir::prepare(&src).err().unwrap());
        assert!(e.contains("did not write"), "{e}");
        assert!(src.join("main.rs").is_file());
        assert_eq!(names(dir.path()), ["a_file", "src"]);
    }

    #[test]
    fn output_file_names_cannot_escape_the_folder() {
        let d = Path::new("reports/x");
        assert_eq!(report_file(d, "a.svg").unwrap(), d.join("a.svg"));
        for bad in [
            "../a.svg",
            "/etc/passwd",
            "a/b.svg",
            "..",
            ".",
            "",
            "a\\b",
            "x\0y",
        ] {
            assert!(report_file(d, bad).is_err(), "{bad:?}");
        }
    }
}
