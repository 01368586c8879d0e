//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while building or writing a recording.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// The recording's directory could not be created.
    #[error("cannot create directory {path}: {source}")]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The temporary file next to the target could not be created.
    #[error("cannot create temporary file {path}: {source}")]
    CreateTemp {
        /// The temporary file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Writing, flushing or syncing the temporary file failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The temporary file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// Moving the finished temporary file onto the target failed.
    #[error("cannot rename {from} to {to}: {source}")]
    Rename {
        /// The temporary file.
        from: PathBuf,
        /// The target.
        to: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The target path has no file name (e.g. it ends in `..`).
    #[error("{0} is not a file path")]
    NotAFile(PathBuf),
    /// Rerun refuses an empty application id.
    #[error("invalid Rerun application id {0:?}")]
    InvalidAppId(String),
    /// The comparison layout could not be put together from the SDK's blueprint messages.
    #[error("blueprint: {0}")]
    Blueprint(String),
    /// The Rerun SDK refused to set up the recording stream.
    #[error("rerun: {0}")]
    Stream(#[from] rerun::RecordingStreamError),
    /// The Rerun SDK refused to build a chunk of data.
    #[error("rerun chunk: {0}")]
    Chunk(#[from] rerun::log::ChunkError),
    /// Component data could not be serialised to Arrow.
    #[error("rerun serialisation: {0}")]
    Serialization(#[from] rerun::SerializationError),
    /// An `.rrd` file could not be opened or decoded (see `readback`).
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// Input data that cannot be drawn (mismatched lengths, bad indices, non-finite values).
    #[error("invalid input for {entity}: {message}")]
    InvalidInput {
        /// The entity path being logged.
        entity: String,
        /// What is wrong.
        message: String,
    },
}
