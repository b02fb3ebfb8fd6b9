//! What reaches the node: frame bytes with their arrival time, oversized-payload notices,
//! keyframe query outcomes, goals, cloud liveliness changes, ticks, results of the
//! actions it asked for, and the two steps of shutdown.

use std::time::Duration;

use lac_shared::RgbdFrame;

use super::action::Topic;

/// How a keyframe query ended, as the transport saw it.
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

/// How a snapshot write went.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotWrite {
    pub duration: Duration,
    pub error: Option<String>,
}

/// One input. Times are readings of the node's clock.
#[derive(Debug, Clone, PartialEq)]
pub enum Input<'a> {
    /// An rgbd payload that arrived at `arrived_at`; `dropped_before` newer-frame
    /// replacements happened since the last one taken.
    Frame { payload: &'a [u8], arrived_at: Duration, dropped_before: u64 },
    /// A frame another front end already decoded (the ROS 2 inbound assembler); it takes
    /// the same checks and path as a decoded payload.
    DecodedFrame { frame: &'a RgbdFrame, arrived_at: Duration, dropped_before: u64 },
    /// An rgbd payload of `bytes` bytes was turned away by the [`super::PayloadGate`].
    PayloadOversized { bytes: usize },
    /// The query for keyframe `seq` ended, `round_trip` after it was sent.
    QueryEnded { seq: u64, outcome: QueryOutcome, round_trip: Duration },
    /// A goal payload (JSON).
    Goal(&'a [u8]),
    /// A cloud liveliness token appeared (`alive`) or went away.
    CloudToken { key: String, alive: bool },
    /// Timers may be due.
    Tick,
    /// The shell carried out the actions of the last input.
    ActionsDone,
    /// A publish on `topic` failed.
    PublishFailed { topic: Topic, error: String },
    /// Whether the writer took an offered snapshot.
    SnapshotOffered { accepted: bool },
    /// A snapshot write finished.
    SnapshotWritten(SnapshotWrite),
    /// Stop: asks for the final snapshot.
    Shutdown,
    /// After shutdown's actions: the last status.
    Finish,
}
