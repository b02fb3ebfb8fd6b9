//! What reaches the node loop from the other threads: frame wake-ups, oversized-payload
//! notices, keyframe query outcomes, goals, cloud liveliness changes, snapshot results
//! and the shutdown request.

use std::time::Duration;

use lac_edge::node::{QueryOutcome, SnapshotWrite};
use lac_shared::RgbdFrame;
use zenoh::bytes::ZBytes;

/// A raw rgbd payload and the clock reading when it arrived.
#[derive(Debug)]
pub struct Arrived {
    pub payload: ZBytes,
    pub at: Duration,
}

/// A frame the ROS 2 inputs assembled, and the clock reading when it was complete.
#[derive(Debug)]
pub struct DecodedArrived {
    pub frame: Box<RgbdFrame>,
    pub at: Duration,
}

/// One input of the node loop.
#[derive(Debug)]
pub enum Event {
    /// A frame is waiting in the latest-frame slot.
    FrameReady,
    /// A ROS 2 frame is waiting in the decoded-frame slot.
    DecodedFrameReady,
    /// An rgbd payload of `bytes` bytes, over the payload limit, was turned away.
    PayloadOversized { bytes: usize },
    /// The query for keyframe `seq` ended, `round_trip` after it was sent.
    Query { seq: u64, outcome: QueryOutcome, round_trip: Duration },
    /// A goal payload (JSON) arrived.
    Goal(Vec<u8>),
    /// A cloud liveliness token appeared (`alive`) or went away.
    CloudToken { key: String, alive: bool },
    /// A snapshot write finished.
    SnapshotWritten(SnapshotWrite),
    /// Stop: final snapshot, then return.
    Shutdown,
}
