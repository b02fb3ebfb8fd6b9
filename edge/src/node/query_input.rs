//! How the node ends a keyframe query: a reply is parsed and applied (or rejected), and
//! every other outcome becomes one [`QueryFailure`] the core counts once.

use std::time::Duration;

use lac_shared::HazardReport;
use tracing::{info, warn};

use super::edge_node::{EdgeNode, ms};
use super::input::QueryOutcome;
use crate::core::{Counter, QueryFailure};

impl EdgeNode {
    pub(super) fn on_query(&mut self, seq: u64, outcome: QueryOutcome, round_trip: Duration) {
        let now = self.now();
        let failure = match outcome {
            QueryOutcome::Reply(bytes) => match HazardReport::from_json(&bytes) {
                Ok(report) => {
                    // Round trip edge -> cloud -> edge, and what of it was not the VLM.
                    let vlm_ms: f64 = report.latency_ms.values().sum();
                    let rtt_ms = ms(round_trip);
                    self.io_ms.insert("keyframe_rtt".into(), rtt_ms);
                    self.io_ms.insert("keyframe_overhead".into(), (rtt_ms - vlm_ms).max(0.0));
                    let hazards = report.labels();
                    let answered = report.keyframe_seq;
                    self.record.report(&report, now);
                    match self.core.on_report(report, now) {
                        Ok(()) => {
                            info!(seq, answered, ?hazards, "hazard report applied");
                            // A reply for another keyframe does not end this query.
                            if self.core.query_in_flight() != Some(seq) {
                                return;
                            }
                            QueryFailure::OtherKeyframe
                        }
                        Err(e) => {
                            warn!(seq, error = %e, "hazard report rejected");
                            QueryFailure::ReportRejected(e.to_string())
                        }
                    }
                }
                Err(e) => {
                    self.core.count(Counter::ReportsRejected);
                    warn!(seq, error = %e, "hazard report rejected");
                    QueryFailure::ReportRejected(e.to_string())
                }
            },
            QueryOutcome::ErrorReply(text) => QueryFailure::ErrorReply(text),
            QueryOutcome::NoReply { timed_out: true } => QueryFailure::Timeout,
            QueryOutcome::NoReply { timed_out: false } => QueryFailure::Unanswered,
            QueryOutcome::Failed(text) => QueryFailure::SendFailed(text),
        };
        self.fail_query(seq, now, failure);
    }
}
