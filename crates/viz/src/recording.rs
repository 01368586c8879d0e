//! One comparison's recording, written whole: temp file in the target's directory, then rename.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use rerun::RecordingStream;
use rerun::blueprint::{Blueprint, BlueprintActivation};

use crate::blueprint::TreeSpan;
use crate::error::VizError;
use crate::sink::SharedEncoder;

/// A recording being written to `<dir>/.<name>.<pid>.<n>.tmp` and moved onto its target
/// path by [`ComparisonRecording::finish`].
///
/// The layout of [`Self::create`] is sent by `finish`, when the controls logged are known
/// (see [`crate::blueprint::comparison_layout`] and [`crate::control_plane`]).
///
/// Dropping it without `finish` (an error, a panic) deletes the temporary file, so the target
/// is either the previous file or a complete new one, never a partial one.
pub struct ComparisonRecording {
    stream: RecordingStream,
    encoder: SharedEncoder,
    temp: PathBuf,
    target: PathBuf,
    /// Send the comparison layout at `finish` (no caller-made blueprint was sent).
    comparison_layout: bool,
    /// The trees' first solution and end, for the layout's time selection.
    tree_span: Option<TreeSpan>,
    finished: bool,
}

impl ComparisonRecording {
    /// Starts a recording for `path` with the comparison layout of [`crate::blueprint`].
    ///
    /// Creates `path`'s directory if needed. The viewer groups recordings by `app_id` (not
    /// empty; characters other than letters, digits, `-` and `_` are normalised by Rerun).
    pub fn create(app_id: &str, path: impl AsRef<Path>) -> Result<Self, VizError> {
        let mut recording = Self::start(app_id, path.as_ref())?;
        recording.comparison_layout = true;
        Ok(recording)
    }

    /// Like [`Self::create`] with a caller-made blueprint (made active and default, sent now).
    pub fn create_with_blueprint(
        app_id: &str,
        path: impl AsRef<Path>,
        blueprint: Blueprint,
    ) -> Result<Self, VizError> {
        let recording = Self::start(app_id, path.as_ref())?;
        blueprint.send(&recording.stream, BlueprintActivation::default())?;
        Ok(recording)
    }

    /// The stream, its sink and the phase frame; no blueprint yet.
    fn start(app_id: &str, path: &Path) -> Result<Self, VizError> {
        let app_id = rerun::ApplicationId::try_new(app_id)
            .map_err(|_| VizError::InvalidAppId(app_id.to_owned()))?;
        let target = path.to_owned();
        let temp = temp_path_for(&target)?;
        if let Some(dir) = temp.parent() {
            std::fs::create_dir_all(dir).map_err(|source| VizError::CreateDir {
                path: dir.to_owned(),
                source,
            })?;
        }
        let encoder = SharedEncoder::create(&temp)?;
        let mut recording = Self {
            stream: RecordingStream::disabled(),
            encoder,
            temp,
            target,
            comparison_layout: false,
            tree_span: None,
            finished: false,
        };
        // From here on, an early return drops `recording`, which removes the temp file.
        let name = recording
            .target
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let (_enabled, store_info, properties, batcher, hooks, _blueprint) =
            rerun::RecordingStreamBuilder::new(app_id)
                .recording_name(name)
                .into_args();
        // `_enabled` reflects the RERUN env var; the caller asked for a file, so always write.
        recording.stream = RecordingStream::new(
            store_info,
            properties,
            batcher,
            hooks,
            recording.encoder.sink(),
        )?;
        // Wall-clock `log_time` would add a third timeline that means nothing here.
        recording.stream.set_log_time_enabled(false);
        crate::scene::log_phase_frame(&recording.stream)?;
        Ok(recording)
    }

    /// The stream to log to (for [`crate::scene`], [`crate::series`], [`crate::tree`]).
    pub fn stream(&self) -> &RecordingStream {
        &self.stream
    }

    /// Where the showcase trees' timeline begins to matter and ends: the layout of
    /// [`Self::create`] selects that range of `tree_iteration` (see
    /// [`crate::blueprint::time_panel`]).
    pub fn set_tree_span(&mut self, span: TreeSpan) {
        self.tree_span = Some(span);
    }

    /// The file the recording will be at after [`Self::finish`].
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Sends the layout (of [`Self::create`]), flushes everything logged, writes the footer,
    /// syncs, and renames the temporary file onto the target. On error nothing is left at the
    /// temporary path and the target is untouched.
    pub fn finish(mut self) -> Result<PathBuf, VizError> {
        if self.comparison_layout {
            let extents = crate::control_plane::extents(&self.stream);
            let best_horizon = extents.has_solver(crate::paths::BEST_HORIZON_REFERENCE);
            let obstacles = crate::obstacles::drawn_in(&self.stream);
            crate::blueprint::comparison_layout(
                &extents.outliers(),
                best_horizon,
                obstacles,
                self.tree_span,
            )
            .send(&self.stream)?;
        }
        self.stream
            .flush_blocking()
            .map_err(|err| VizError::Write {
                path: self.temp.clone(),
                message: err.to_string(),
            })?;
        self.encoder.finish()?;
        std::fs::rename(&self.temp, &self.target).map_err(|source| VizError::Rename {
            from: self.temp.clone(),
            to: self.target.clone(),
            source,
        })?;
        self.finished = true;
        sync_dir(&self.target)?;
        Ok(self.target.clone())
    }
}

impl Drop for ComparisonRecording {
    fn drop(&mut self) {
        crate::control_plane::forget(&self.stream);
        crate::labels::forget(&self.stream);
        crate::obstacles::forget(&self.stream);
        if !self.finished {
            self.encoder.abandon();
            // Nothing to report from a destructor; a leftover would only be a hidden temp file.
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// `<dir>/.<file name>.<pid>.<n>.tmp`: same directory (so rename is atomic), hidden, unique
/// per process and per recording.
fn temp_path_for(target: &Path) -> Result<PathBuf, VizError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let Some(name) = target.file_name() else {
        return Err(VizError::NotAFile(target.to_owned()));
    };
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp_name = format!(".{}.{}.{n}.tmp", name.to_string_lossy(), std::process::id());
    Ok(target.with_file_name(temp_name))
}

/// Makes the rename durable (the directory entry), where the platform allows opening a
/// directory.
fn sync_dir(target: &Path) -> Result<(), VizError> {
    #[cfg(unix)]
    {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|err| VizError::Write {
                path: dir.to_owned(),
                message: format!("sync after rename: {err}"),
            })?;
    }
    #[cfg(not(unix))]
    let _ = target;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_path_is_hidden_sibling() {
        let t = temp_path_for(Path::new("reports/osc/osc.rrd")).expect("file path");
        assert_eq!(t.parent(), Some(Path::new("reports/osc")));
        let name = t.file_name().expect("name").to_string_lossy().into_owned();
        assert!(
            name.starts_with(".osc.rrd.") && name.ends_with(".tmp"),
            "{name}"
        );
        assert!(temp_path_for(Path::new("reports/..")).is_err());
    }
}
