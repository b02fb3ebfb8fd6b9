//! Why a recording could not be created or finished.

use std::path::PathBuf;

/// A recorder failure. Per-message encoding problems are counted, not raised.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot create recording {path}: {source}")]
    Create { path: PathBuf, source: std::io::Error },
    #[error("writing recording {path}: {source}")]
    Mcap { path: PathBuf, source: mcap::McapError },
    #[error("encoding the recording's set-up ({what}): {reason}")]
    Setup { what: &'static str, reason: String },
    #[error("the recorder's writer thread for {0} panicked")]
    WriterPanicked(PathBuf),
    #[error("cannot start the recorder's writer thread: {0}")]
    Spawn(std::io::Error),
}
