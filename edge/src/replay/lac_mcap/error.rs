//! The error of reading a LaC recording: which file, at which byte, after how many
//! records and edge inputs, and what went wrong.

use std::path::{Path, PathBuf};

/// A LaC recording could not be read past `offset`.
#[derive(Debug, thiserror::Error)]
#[error("{path}: at byte {offset} (after {records} records, {inputs_read} edge inputs): {what}")]
pub struct LacMcapError {
    pub path: PathBuf,
    /// Bytes of the file consumed when the problem showed.
    pub offset: u64,
    /// MCAP records read before it (inside chunks included).
    pub records: u64,
    /// Edge inputs returned before it.
    pub inputs_read: u64,
    pub what: String,
}

impl LacMcapError {
    pub(crate) fn open(path: &Path, e: std::io::Error) -> Self {
        Self {
            path: path.to_path_buf(),
            offset: 0,
            records: 0,
            inputs_read: 0,
            what: format!("cannot open: {e}"),
        }
    }

    pub(crate) fn with_inputs_read(mut self, n: u64) -> Self {
        self.inputs_read = n;
        self
    }
}
