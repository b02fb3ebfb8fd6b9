//! The answers a replay got from a live reasoner (a cloud, an OpenAI-compatible
//! backend), written as JSON lines in the cloud's report-log shape plus the measured
//! `round_trip_ms`, so `--reports` repeats the replay offline with the same timing.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::Serialize;

use super::reports::Answer;
use lac_shared::HazardReport;

/// A report log that cannot be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the report log {path}: {source}")]
pub struct ReportLogError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

#[derive(Serialize)]
struct Line<'a> {
    robot_id: &'a str,
    keyframe_seq: u64,
    time_unix_ms: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    report: Option<&'a HazardReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<&'a str>,
    round_trip_ms: f64,
}

/// An open report log; every line is flushed as it is written.
pub struct ReportLogWriter {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
    lines: u64,
}

impl ReportLogWriter {
    /// Creates (truncates) `path`.
    pub fn create(path: &Path) -> Result<Self, ReportLogError> {
        let file = std::fs::File::create(path)
            .map_err(|source| ReportLogError { path: path.to_owned(), source })?;
        Ok(Self { path: path.to_owned(), out: BufWriter::new(file), lines: 0 })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Lines written.
    pub fn lines(&self) -> u64 {
        self.lines
    }

    /// Logs the answer to keyframe `seq` of `robot_id`, `round_trip_ms` after it was sent.
    pub fn write(
        &mut self,
        robot_id: &str,
        seq: u64,
        answer: &Answer,
        round_trip_ms: f64,
    ) -> Result<(), ReportLogError> {
        let time_unix_ms =
            SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_millis() as u64).unwrap_or(0);
        let (report, error) = match answer {
            Answer::Report { report, .. } => (Some(report.as_ref()), None),
            Answer::Failed { reason, .. } => (None, Some(reason.as_str())),
        };
        let line = Line { robot_id, keyframe_seq: seq, time_unix_ms, report, error, round_trip_ms };
        let io = |source| ReportLogError { path: self.path.clone(), source };
        let text = serde_json::to_string(&line).map_err(|e| io(std::io::Error::other(e)))?;
        writeln!(self.out, "{text}").and_then(|()| self.out.flush()).map_err(io)?;
        self.lines += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::reports::ReportSchedule;
    use lac_shared::Hazard;

    #[test]
    fn a_written_log_answers_at_the_logged_round_trip() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("reports.jsonl");
        let mut log = ReportLogWriter::create(&path).expect("create");
        let mut report = HazardReport {
            robot_id: "go1".into(),
            keyframe_seq: 4,
            stamp: 1.5,
            hazard_reasoning: "a door may open".into(),
            hazards: vec![Hazard::new("door".to_string(), 2, "it may swing".to_string())],
            ..Default::default()
        };
        report.latency_ms.insert("reasoner".into(), 900.0);
        let answer = Answer::Report { at: 0.0, report: Box::new(report.clone()) };
        log.write("go1", 4, &answer, 37.0).expect("write");
        let failed = Answer::Failed { at: 0.0, reason: "timeout".into() };
        log.write("go1", 9, &failed, 5001.0).expect("write");
        assert_eq!(log.lines(), 2);
        drop(log);

        let mut schedule = ReportSchedule::load(&path).expect("the log loads");
        assert_eq!(schedule.len(), 2);
        // The round trip, not the report's 900 ms latency.
        match schedule.answer(4, 2.0, 10.0, "go2") {
            Answer::Report { at, report: got } => {
                assert_eq!(at, 10.0 + 37.0 / 1e3);
                assert_eq!(got.hazards, report.hazards);
                assert_eq!((got.robot_id.as_str(), got.keyframe_seq, got.stamp), ("go2", 4, 2.0));
            }
            other => panic!("expected a report, got {other:?}"),
        }
        assert_eq!(
            schedule.answer(9, 3.0, 20.0, "go2"),
            Answer::Failed { at: 20.0 + 5001.0 / 1e3, reason: "timeout".into() }
        );
    }

    #[test]
    fn a_negative_round_trip_is_refused_by_line() {
        let text = r#"{"keyframe_seq":1,"error":"x","round_trip_ms":-1}"#;
        let err = ReportSchedule::parse(text, std::path::Path::new("r.jsonl")).unwrap_err();
        assert!(err.to_string().contains("r.jsonl:1") && err.to_string().contains("round_trip_ms"));
    }
}
