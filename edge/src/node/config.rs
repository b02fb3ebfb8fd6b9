//! What the node needs besides the core: input limits and the wall-clock periods of its
//! timers (status, periodic snapshot, summary log line).

use std::time::Duration;

use lac_shared::Limits;

/// Periods of the node's timers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periods {
    pub status: Duration,
    /// `None`: no snapshot writer, no snapshots.
    pub snapshot: Option<Duration>,
    /// `None`: no summary lines.
    pub summary: Option<Duration>,
}

/// The node's configuration.
#[derive(Debug, Clone)]
pub struct NodeConfig {
    /// Bounds for decoding frames and goals.
    pub limits: Limits,
    pub periods: Periods,
    /// Interval between two warnings of one kind (the rest are counted and left out).
    pub warn_interval: Duration,
}

impl NodeConfig {
    pub fn new(limits: Limits, periods: Periods) -> Self {
        Self { limits, periods, warn_interval: Duration::from_secs(1) }
    }
}
