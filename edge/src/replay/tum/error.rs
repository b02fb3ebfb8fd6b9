//! Errors of the TUM RGB-D reader, each naming the file (and line) it comes from.

use std::path::PathBuf;

/// What went wrong reading a TUM RGB-D sequence.
#[derive(Debug, thiserror::Error)]
pub enum TumError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: {reason}: {text:?}")]
    Malformed { file: String, line: usize, reason: String, text: String },
    #[error("cannot decode image {path}: {source}")]
    Image {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    #[error("{path}: {reason}")]
    BadImage { path: PathBuf, reason: String },
    #[error("{file} holds no entries")]
    Empty { file: String },
}
