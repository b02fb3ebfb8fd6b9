//! Errors of the map engine: bad configuration, inputs of the wrong shape or range,
//! and file problems when loading or writing maps. Each names what was wrong.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("map config `{field}`: {reason}")]
    Config { field: String, reason: String },
    #[error("input `{field}`: {reason}")]
    Input { field: String, reason: String },
    #[error("map file {path}: {reason}")]
    File { path: PathBuf, reason: String },
}

impl MapError {
    pub fn input(field: impl Into<String>, reason: impl Into<String>) -> Self {
        MapError::Input { field: field.into(), reason: reason.into() }
    }

    pub fn file(path: impl Into<PathBuf>, reason: impl std::fmt::Display) -> Self {
        MapError::File { path: path.into(), reason: reason.to_string() }
    }
}
