//! Durable storage of every reasoning outcome: the record format and the segmented,
//! crash-safe, queryable log.

pub mod log;
pub mod record;

pub use log::{Commit, FsyncPolicy, Recovery, ReportLog, RobotSummary, StoreError, StoreSettings};
pub use record::{LogRecord, now_unix_ms};
