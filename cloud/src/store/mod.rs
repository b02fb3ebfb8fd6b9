//! Durable storage of every reasoning outcome: the record format and the segmented,
//! crash-safe, queryable log.

pub mod log;

pub use lac_reason::record::{LogRecord, now_unix_ms};
pub use log::{Commit, FsyncPolicy, Recovery, ReportLog, RobotSummary, StoreError, StoreSettings};
