//! The edge's event counters as a closed set: each [`Counter`] renders to the metric name
//! status JSON and `/metrics` have always used, so a typo cannot create a new counter.

use std::collections::BTreeMap;

/// One thing the edge counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Counter {
    /// RGB-D payloads rejected: undecodable, oversized, wrong robot, or failed in the core.
    FramesRejected,
    /// Frames whose stamp is not after the last accepted frame's.
    FramesOutOfOrder,
    /// Frames replaced in the latest-frame slot before the core took them.
    FramesDropped,
    /// Frames that went through the whole pipeline.
    FramesProcessed,
    /// RGB-D payloads over the payload limit.
    PayloadsOversized,
    /// Keyframe queries that ended without a report.
    ReasonFailures,
    /// Keyframe queries that timed out (counted once per query).
    ReasonTimeouts,
    /// Keyframe queries no cloud answered.
    ReasonUnanswered,
    /// Keyframe queries answered with an error, or that could not be sent.
    ReasonErrors,
    ReportsRejected,
    ReportsOutOfOrder,
    ReportsApplied,
    KeyframesSent,
    KeyframeEncodeFailures,
    SegmentFailures,
    PlanNoFreeCell,
    PlanNoPath,
    PlanIncomplete,
    /// Plan steps left to the next frame because the map's window moved in this one.
    PlanDeferred,
    Replans,
    CloudLinkLost,
    PublishFailures,
    SnapshotsSkipped,
    SnapshotFailures,
    SnapshotsWritten,
    /// The snapshot found at start could not be used.
    SnapshotRejected,
    GoalsRejected,
}

impl Counter {
    /// Every counter, in declaration order.
    pub const ALL: [Counter; 27] = [
        Counter::FramesRejected,
        Counter::FramesOutOfOrder,
        Counter::FramesDropped,
        Counter::FramesProcessed,
        Counter::PayloadsOversized,
        Counter::ReasonFailures,
        Counter::ReasonTimeouts,
        Counter::ReasonUnanswered,
        Counter::ReasonErrors,
        Counter::ReportsRejected,
        Counter::ReportsOutOfOrder,
        Counter::ReportsApplied,
        Counter::KeyframesSent,
        Counter::KeyframeEncodeFailures,
        Counter::SegmentFailures,
        Counter::PlanNoFreeCell,
        Counter::PlanNoPath,
        Counter::PlanIncomplete,
        Counter::PlanDeferred,
        Counter::Replans,
        Counter::CloudLinkLost,
        Counter::PublishFailures,
        Counter::SnapshotsSkipped,
        Counter::SnapshotFailures,
        Counter::SnapshotsWritten,
        Counter::SnapshotRejected,
        Counter::GoalsRejected,
    ];

    /// The metric name (status `counters` key, `/metrics` `counter` label, log field).
    pub fn name(self) -> &'static str {
        match self {
            Counter::FramesRejected => "frames_rejected",
            Counter::FramesOutOfOrder => "frames_out_of_order",
            Counter::FramesDropped => "frames_dropped",
            Counter::FramesProcessed => "frames_processed",
            Counter::PayloadsOversized => "payloads_oversized",
            Counter::ReasonFailures => "reason_failures",
            Counter::ReasonTimeouts => "reason_timeouts",
            Counter::ReasonUnanswered => "reason_unanswered",
            Counter::ReasonErrors => "reason_errors",
            Counter::ReportsRejected => "reports_rejected",
            Counter::ReportsOutOfOrder => "reports_out_of_order",
            Counter::ReportsApplied => "reports_applied",
            Counter::KeyframesSent => "keyframes_sent",
            Counter::KeyframeEncodeFailures => "keyframe_encode_failures",
            Counter::SegmentFailures => "segment_failures",
            Counter::PlanNoFreeCell => "plan_no_free_cell",
            Counter::PlanNoPath => "plan_no_path",
            Counter::PlanIncomplete => "plan_incomplete",
            Counter::PlanDeferred => "plan_deferred",
            Counter::Replans => "replans",
            Counter::CloudLinkLost => "cloud_link_lost",
            Counter::PublishFailures => "publish_failures",
            Counter::SnapshotsSkipped => "snapshots_skipped",
            Counter::SnapshotFailures => "snapshot_failures",
            Counter::SnapshotsWritten => "snapshots_written",
            Counter::SnapshotRejected => "snapshot_rejected",
            Counter::GoalsRejected => "goals_rejected",
        }
    }
}

impl std::fmt::Display for Counter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Counts per [`Counter`]; a counter appears in [`Counters::by_name`] once it was counted.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Counters {
    counts: BTreeMap<Counter, u64>,
}

impl Counters {
    pub fn add(&mut self, counter: Counter, n: u64) {
        *self.counts.entry(counter).or_default() += n;
    }

    pub fn bump(&mut self, counter: Counter) {
        self.add(counter, 1);
    }

    /// The count so far (0 when never counted).
    pub fn get(&self, counter: Counter) -> u64 {
        self.counts.get(&counter).copied().unwrap_or(0)
    }

    /// The counts under their metric names, as status reports them.
    pub fn by_name(&self) -> BTreeMap<String, u64> {
        self.counts.iter().map(|(c, n)| (c.name().to_string(), *n)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_distinct_snake_case_and_cover_every_variant() {
        let names: std::collections::BTreeSet<&str> =
            Counter::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names.len(), Counter::ALL.len());
        assert!(names.iter().all(|n| n.chars().all(|c| c.is_ascii_lowercase() || c == '_')));
        let mut counters = Counters::default();
        counters.bump(Counter::ReasonTimeouts);
        counters.add(Counter::FramesDropped, 3);
        assert_eq!(counters.get(Counter::ReasonTimeouts), 1);
        assert_eq!(counters.get(Counter::Replans), 0);
        assert_eq!(
            counters.by_name(),
            BTreeMap::from([("frames_dropped".into(), 3), ("reason_timeouts".into(), 1)])
        );
    }
}
