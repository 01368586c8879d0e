//! A Rerun log sink that encodes into a temporary `.rrd` file and keeps the first error.
//!
//! Rerun's own `FileSink` writes on a background thread and only logs I/O errors, and it
//! writes the file's footer when it is dropped, so a caller cannot tell whether the file is
//! complete. This sink encodes on the caller's pipeline thread, remembers the first failure,
//! and hands the encoder back so [`crate::ComparisonRecording::finish`] can write the footer,
//! sync and rename, and report every error.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use rerun::external::re_log_encoding::{Encoder, EncodingOptions};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

use crate::error::VizError;

type RrdEncoder = Encoder<BufWriter<File>>;

#[derive(Default)]
struct State {
    /// `None` once taken by [`SharedEncoder::finish`] (or if creation failed).
    encoder: Option<RrdEncoder>,
    /// The first encoding or I/O error.
    error: Option<String>,
}

/// The encoder shared between the sink (owned by the recording stream) and the recording.
#[derive(Clone)]
pub(crate) struct SharedEncoder {
    state: Arc<Mutex<State>>,
    path: PathBuf,
}

impl SharedEncoder {
    /// Creates `path` (which must not exist) and writes the `.rrd` stream header.
    pub(crate) fn create(path: &Path) -> Result<Self, VizError> {
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|source| VizError::CreateTemp {
                path: path.to_owned(),
                source,
            })?;
        let encoder = Encoder::new_eager(
            // The SDK's own version (0.36.3), as its FileSink writes.
            rerun::build_info().version,
            EncodingOptions::PROTOBUF_COMPRESSED,
            BufWriter::new(file),
        )
        .map_err(|err| VizError::Write {
            path: path.to_owned(),
            message: err.to_string(),
        })?;
        Ok(Self {
            state: Arc::new(Mutex::new(State {
                encoder: Some(encoder),
                error: None,
            })),
            path: path.to_owned(),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A sink feeding this encoder, to hand to a `RecordingStream`.
    pub(crate) fn sink(&self) -> Box<dyn LogSink> {
        Box::new(RrdSink(self.clone()))
    }

    /// Closes the file without a footer and makes later messages no-ops (the caller deletes it).
    pub(crate) fn abandon(&self) {
        let mut state = self.lock();
        state.error.get_or_insert_with(|| "abandoned".to_owned());
        drop(state.encoder.take().map(Encoder::into_inner));
    }

    /// Writes the footer, flushes and syncs the file. Call after the stream has been flushed.
    pub(crate) fn finish(&self) -> Result<(), VizError> {
        let mut state = self.lock();
        let write_error = |message: String| VizError::Write {
            path: self.path.clone(),
            message,
        };
        if let Some(message) = state.error.take() {
            return Err(write_error(message));
        }
        let Some(mut encoder) = state.encoder.take() else {
            return Err(write_error("the recording was already finished".to_owned()));
        };
        encoder.finish().map_err(|e| write_error(e.to_string()))?;
        let writer = encoder
            .into_inner()
            .map_err(|e| write_error(e.to_string()))?;
        let file = writer
            .into_inner()
            .map_err(|e| write_error(e.error().to_string()))?;
        file.sync_all().map_err(|e| write_error(e.to_string()))
    }
}

/// The [`LogSink`] side of a [`SharedEncoder`].
struct RrdSink(SharedEncoder);

impl LogSink for RrdSink {
    fn send(&self, msg: LogMsg) {
        let mut state = self.0.lock();
        if state.error.is_some() {
            return;
        }
        // Messages after `finish` (there should be none) are dropped: the file is complete.
        if let Some(encoder) = state.encoder.as_mut()
            && let Err(err) = encoder.append(&msg)
        {
            state.error = Some(err.to_string());
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        let mut state = self.0.lock();
        if let Some(message) = &state.error {
            return Err(SinkFlushError::failed(message.clone()));
        }
        if let Some(encoder) = state.encoder.as_mut()
            && let Err(err) = encoder.flush_blocking()
        {
            let message = err.to_string();
            state.error = Some(message.clone());
            return Err(SinkFlushError::failed(message));
        }
        Ok(())
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}
