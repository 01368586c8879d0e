//! Files written whole or not at all: a temporary file beside the target, then a rename.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::Error;

/// The temporary file for `path`: hidden, in the same directory, named after the process.
pub(crate) fn temp_path(path: &Path) -> Result<PathBuf, Error> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_owned(),
        source,
    })?;
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    Ok(dir.join(format!(".{name}.tmp-{}", std::process::id())))
}

/// Moves the finished temporary file over `path`; removes it if that fails.
pub(crate) fn commit(tmp: &Path, path: &Path) -> Result<(), Error> {
    std::fs::rename(tmp, path).map_err(|source| {
        discard(tmp);
        Error::Io {
            path: path.to_owned(),
            source,
        }
    })
}

/// Removes a temporary file left by a failed write (and SQLite's journal beside it).
pub(crate) fn discard(tmp: &Path) {
    let _ = std::fs::remove_file(tmp);
    let mut journal = tmp.as_os_str().to_owned();
    journal.push("-journal");
    let _ = std::fs::remove_file(PathBuf::from(journal));
}

/// Writes `bytes` to `path` atomically.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let tmp = temp_path(path)?;
    let written = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()
    })();
    if let Err(source) = written {
        discard(&tmp);
        return Err(Error::Io {
            path: path.to_owned(),
            source,
        });
    }
    commit(&tmp, path)
}
