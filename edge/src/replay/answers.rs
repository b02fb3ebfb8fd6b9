//! Where a replay's keyframes get their answers: recorded reports ([`ReportSchedule`]),
//! or a live reasoner the binary wires in (a running cloud, an OpenAI-compatible
//! backend). Each answer says when, in robot time, it reaches the core.

use lac_shared::KeyframeRequest;

use super::reports::{Answer, ReportSchedule};

/// Answers the keyframes a replayed core sends, one at a time, in the order sent.
pub trait KeyframeAnswers {
    /// The answer to `request`, sent at robot time `now` by robot `robot_id`.
    fn answer(&mut self, request: &KeyframeRequest, now: f64, robot_id: &str) -> Answer;

    /// Outcomes held and never asked for (recorded reports left over).
    fn unused(&self) -> usize {
        0
    }
}

impl KeyframeAnswers for ReportSchedule {
    fn answer(&mut self, request: &KeyframeRequest, now: f64, robot_id: &str) -> Answer {
        ReportSchedule::answer(self, request.seq, request.stamp, now, robot_id)
    }

    fn unused(&self) -> usize {
        self.remaining()
    }
}
