//! Errors of the rosbag2 MCAP reader. Every one names the byte offset in the file where
//! reading stopped and what had been read up to there, so a truncated or corrupt bag says
//! how much of it is usable.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// How far reading got before an error.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Progress {
    /// Top-level records read whole.
    pub records: u64,
    /// Chunks read whole.
    pub chunks: u64,
    /// Messages read (on every topic).
    pub messages: u64,
    /// Frames assembled.
    pub frames: u64,
    /// Log time of the last message read (s), if any.
    pub last_log_time_s: Option<f64>,
}

impl fmt::Display for Progress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "read so far: {} records, {} chunks, {} messages, {} frames",
            self.records, self.chunks, self.messages, self.frames
        )?;
        if let Some(t) = self.last_log_time_s {
            write!(f, ", last log time {t:.6} s")?;
        }
        Ok(())
    }
}

/// Why a rosbag2 MCAP could not be read (further).
#[derive(Debug, Error)]
pub enum Rosbag2Error {
    #[error("cannot read {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// Not an MCAP file at all.
    #[error("{path}: not an MCAP file ({reason})")]
    NotMcap { path: PathBuf, reason: String },
    /// The file ends inside a record or before its footer.
    #[error("{path}: truncated at offset {offset}: {what}; {progress}")]
    Truncated { path: PathBuf, offset: u64, what: String, progress: Progress },
    /// A record that does not parse, a chunk that does not decompress, a bad CRC.
    #[error("{path}: corrupt record at offset {offset}: {what}; {progress}")]
    Corrupt { path: PathBuf, offset: u64, what: String, progress: Progress },
    /// A configured topic whose messages are not CDR.
    #[error("{path}: topic {topic} has message encoding {encoding:?}, expected cdr")]
    NotCdr { path: PathBuf, topic: String, encoding: String },
}
