//! Keyframe answers from a live reasoner (`--cloud`, `--base-url`): each keyframe is
//! asked and waited for in turn, and its answer reaches the core at the keyframe's time
//! plus the measured round trip in whole milliseconds (virtual time, so the order is deterministic). Every
//! answer is logged to the report log `--reports` reads back.

use std::time::Instant;

use lac_edge::replay::answers::KeyframeAnswers;
use lac_edge::replay::report_log::ReportLogWriter;
use lac_edge::replay::reports::Answer;
use lac_shared::{HazardReport, KeyframeRequest};

/// Asks one keyframe and waits: the report, or why there is none.
pub trait LiveReasoner {
    fn ask(&mut self, request: &KeyframeRequest) -> Result<HazardReport, String>;
}

/// A live reasoner answering a replay, with its answers logged.
pub struct LiveAnswers<R> {
    reasoner: R,
    log: ReportLogWriter,
}

impl<R: LiveReasoner> LiveAnswers<R> {
    pub fn new(reasoner: R, log: ReportLogWriter) -> Self {
        Self { reasoner, log }
    }

    pub fn log(&self) -> &ReportLogWriter {
        &self.log
    }
}

impl<R: LiveReasoner> KeyframeAnswers for LiveAnswers<R> {
    fn answer(&mut self, request: &KeyframeRequest, now: f64, robot_id: &str) -> Answer {
        let sent = Instant::now();
        let outcome = self.reasoner.ask(request);
        // Whole milliseconds, so the logged value replays to the same time exactly.
        let round_trip_ms = sent.elapsed().as_millis() as f64;
        let round_trip_s = round_trip_ms / 1e3;
        let at = now + round_trip_s;
        let answer = match outcome {
            Ok(report) => {
                tracing::info!(seq = request.seq, hazards = ?report.labels(), round_trip_s,
                    "keyframe answered");
                Answer::Report { at, report: Box::new(report) }
            }
            Err(reason) => {
                tracing::warn!(seq = request.seq, %reason, round_trip_s, "keyframe not answered");
                Answer::Failed { at, reason }
            }
        };
        if let Err(e) = self.log.write(robot_id, request.seq, &answer, round_trip_ms) {
            tracing::warn!(error = %e, "answer not logged");
        }
        answer
    }
}
