//! The node's optional MCAP recording: every input the core gets (frames, reports, goals,
//! failed keyframes) at the robot time the core gets it, each frame's outputs, and the
//! final map when the node finishes. The recorder drops rather than waits when behind.

use lac_shared::Goal;
use tracing::{error, info};

use super::edge_node::EdgeNode;
use crate::core::QueryFailure;
use crate::record::{RecordHook, RecordSummary};

impl EdgeNode {
    /// Records from now on with `hook` (started on this node's core, see
    /// [`RecordHook::start`]); a hook that is off records nothing.
    pub fn set_recording(&mut self, hook: RecordHook) {
        self.record = hook;
    }

    /// Whether the node is recording.
    pub fn is_recording(&self) -> bool {
        self.record.is_on()
    }

    /// What the finished recording holds, once [`super::Input::Finish`] closed it.
    pub fn record_summary(&self) -> Option<&RecordSummary> {
        self.record_summary.as_ref()
    }

    /// Reads how many events the recording dropped so far (queue full), for the status.
    pub(super) fn refresh_record_dropped(&mut self) {
        self.record_dropped = match &self.record_summary {
            Some(summary) => Some(summary.dropped.values().sum()),
            None => self.record.recorder().map(|r| r.dropped().values().sum()),
        };
    }

    /// Drives to `goal` from now on (a goal from the configuration or the goal topic).
    pub fn set_goal(&mut self, goal: Goal) {
        let now = self.now();
        self.record.goal(goal, now);
        self.core.set_goal(goal);
    }

    /// Ends the query for keyframe `seq` with `failure` (recorded when it ends the
    /// reasoning cycle in flight; otherwise the core ignores it).
    pub(super) fn fail_query(&mut self, seq: u64, now: f64, failure: QueryFailure) {
        if self.core.query_in_flight() == Some(seq) {
            self.record.keyframe_failed(seq, now, &failure.reason());
        }
        self.core.on_query_failed(seq, now, failure);
    }

    /// Writes the final map and closes the recording (summary and index).
    pub(super) fn finish_recording(&mut self) {
        if !self.record.is_on() {
            return;
        }
        let now = self.now();
        match self.record.finish(&self.core, now) {
            Ok(Some(summary)) => {
                let messages: u64 = summary.messages.values().sum();
                info!(
                    path = %summary.path.display(),
                    messages,
                    dropped = ?summary.dropped,
                    encode_errors = summary.encode_errors,
                    "recording finished"
                );
                self.record_summary = Some(summary);
            }
            Ok(None) => {}
            Err(e) => error!(error = %e, "recording not finished"),
        }
    }
}
