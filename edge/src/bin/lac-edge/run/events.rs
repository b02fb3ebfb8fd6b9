//! What reaches the core loop: frame wake-ups, oversized-payload notices, keyframe query outcomes, goals, cloud
//! liveliness changes, snapshot results and the shutdown request.

use std::time::{Duration, Instant};

use zenoh::bytes::ZBytes;

use super::snapshots::WriteResult;

/// A raw rgbd payload and when it arrived.
#[derive(Debug)]
pub struct Arrived {
    pub payload: ZBytes,
    pub at: Instant,
}

/// How a keyframe query ended.
#[derive(Debug, Clone, PartialEq)]
pub enum QueryOutcome {
    /// The first successful reply's payload (a hazard report as JSON, to be parsed).
    Reply(Vec<u8>),
    /// Only error replies came; the first one's payload as text.
    ErrorReply(String),
    /// No reply at all: no cloud serves the key, or none answered within the timeout.
    NoReply { timed_out: bool },
    /// The query could not be sent.
    Failed(String),
}

/// One input of the core loop.
#[derive(Debug)]
pub enum Event {
    /// A frame is waiting in the latest-frame slot.
    FrameReady,
    /// An rgbd payload of `bytes` bytes, over the payload limit, was turned away.
    PayloadOversized { bytes: usize },
    /// The query for keyframe `seq` ended, `round_trip` after it was sent.
    Query { seq: u64, outcome: QueryOutcome, round_trip: Duration },
    /// A goal payload (JSON) arrived.
    Goal(Vec<u8>),
    /// A cloud liveliness token appeared (`alive`) or went away.
    CloudToken { key: String, alive: bool },
    /// A snapshot write finished.
    SnapshotWritten(WriteResult),
    /// Stop: final snapshot, then return.
    Shutdown,
}
