//! Recorded hazard reports replayed at the keyframe cadence the edge configuration sets.
//! Reads the cloud's report log (JSON lines of `{robot_id, keyframe_seq, time_unix_ms,
//! report | error}`) or plain hazard report JSON lines, and answers each keyframe the
//! core sends with one recorded outcome.
//!
//! Matching rule: when the core sends keyframe `k`, the unused record whose
//! `keyframe_seq` equals `k` answers it; if there is none, the unused record with the
//! lowest `keyframe_seq` (file order for ties) does. A report takes effect at the
//! keyframe's time plus the round trip its log line records (`round_trip_ms`, written by
//! a replay that asked a cloud), else plus the latency it records (the sum of its
//! `latency_ms` stages); a recorded failure takes effect at the keyframe's time plus its
//! `round_trip_ms` (0 without). The answer carries the
//! keyframe's seq, stamp and the replaying robot's id. With no record left, the
//! keyframe fails ("no recorded report left").

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use lac_shared::HazardReport;
use serde::Deserialize;

/// Largest report file read.
pub const MAX_REPORTS_BYTES: u64 = 256 << 20;

/// A line of the cloud's report log.
#[derive(Debug, Clone, Deserialize)]
struct LogLine {
    keyframe_seq: u64,
    #[serde(default)]
    report: Option<HazardReport>,
    #[serde(default)]
    error: Option<String>,
    /// Keyframe sent to answer received (ms), when the log's writer measured it.
    #[serde(default)]
    round_trip_ms: Option<f64>,
}

/// One recorded reasoning outcome.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Report(Box<HazardReport>),
    Failed(String),
}

/// A recorded outcome for keyframe `keyframe_seq`.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedOutcome {
    pub keyframe_seq: u64,
    pub outcome: Outcome,
    /// Seconds from keyframe to answer, when recorded (replaces the report's latency).
    pub delay_s: Option<f64>,
}

/// What answers a keyframe, and when.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// Apply `report` at `at` (s, robot time).
    Report { at: f64, report: Box<HazardReport> },
    /// The keyframe fails at `at`.
    Failed { at: f64, reason: String },
}

impl Answer {
    pub fn at(&self) -> f64 {
        match self {
            Answer::Report { at, .. } | Answer::Failed { at, .. } => *at,
        }
    }
}

/// A report file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ReportsError {
    #[error("cannot read {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path} is {size} bytes, limit {MAX_REPORTS_BYTES}")]
    TooLarge { path: PathBuf, size: u64 },
    #[error("{path}:{line}: {reason}")]
    Line { path: PathBuf, line: usize, reason: String },
}

/// The recorded outcomes not yet used, in the order the matching rule takes them.
#[derive(Debug, Clone, Default)]
pub struct ReportSchedule {
    outcomes: Vec<RecordedOutcome>,
    /// (keyframe_seq, index) of the unused outcomes.
    unused: BTreeSet<(u64, usize)>,
}

/// Seconds a report's stages took, from its `latency_ms`.
pub fn recorded_latency_s(report: &HazardReport) -> f64 {
    let ms: f64 = report.latency_ms.values().filter(|v| v.is_finite() && **v > 0.0).sum();
    ms / 1e3
}

/// Parses one JSON line: a report-log record or a bare hazard report.
fn parse_line(text: &str) -> Result<RecordedOutcome, String> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let is_log = value.get("report").is_some() || value.get("error").is_some();
    if is_log {
        let line: LogLine = serde_json::from_value(value).map_err(|e| e.to_string())?;
        let outcome = match (line.report, line.error) {
            (Some(report), _) => {
                report.validate().map_err(|e| format!("report: {e}"))?;
                Outcome::Report(Box::new(report))
            }
            (None, Some(error)) => Outcome::Failed(error),
            (None, None) => return Err("a log record with neither report nor error".into()),
        };
        let delay_s = match line.round_trip_ms {
            Some(ms) if ms.is_finite() && ms >= 0.0 => Some(ms / 1e3),
            Some(ms) => return Err(format!("round_trip_ms {ms}: must be finite and >= 0")),
            None => None,
        };
        Ok(RecordedOutcome { keyframe_seq: line.keyframe_seq, outcome, delay_s })
    } else {
        let report: HazardReport = serde_json::from_value(value).map_err(|e| e.to_string())?;
        report.validate().map_err(|e| e.to_string())?;
        Ok(RecordedOutcome {
            keyframe_seq: report.keyframe_seq,
            outcome: Outcome::Report(Box::new(report)),
            delay_s: None,
        })
    }
}

impl ReportSchedule {
    pub fn new(outcomes: Vec<RecordedOutcome>) -> Self {
        let unused = outcomes.iter().enumerate().map(|(i, o)| (o.keyframe_seq, i)).collect();
        Self { outcomes, unused }
    }

    /// Parses JSON lines; blank lines are skipped, a bad line is an error naming it.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ReportsError> {
        let mut outcomes = Vec::new();
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let outcome = parse_line(line).map_err(|reason| ReportsError::Line {
                path: path.to_owned(),
                line: n + 1,
                reason,
            })?;
            outcomes.push(outcome);
        }
        Ok(Self::new(outcomes))
    }

    /// Reads a JSON-lines file.
    pub fn load(path: &Path) -> Result<Self, ReportsError> {
        let io = |source| ReportsError::Io { path: path.to_owned(), source };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_REPORTS_BYTES {
            return Err(ReportsError::TooLarge { path: path.to_owned(), size });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::parse(&text, path)
    }

    /// Outcomes not used yet.
    pub fn remaining(&self) -> usize {
        self.unused.len()
    }

    pub fn len(&self) -> usize {
        self.outcomes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.outcomes.is_empty()
    }

    /// The answer to keyframe `seq` sent at `now` (stamp `stamp`) by robot `robot_id`.
    pub fn answer(&mut self, seq: u64, stamp: f64, now: f64, robot_id: &str) -> Answer {
        let exact = self.unused.range((seq, 0)..=(seq, usize::MAX)).next().copied();
        let Some(key) = exact.or_else(|| self.unused.iter().next().copied()) else {
            return Answer::Failed { at: now, reason: "no recorded report left".into() };
        };
        self.unused.remove(&key);
        let recorded = &self.outcomes[key.1];
        match &recorded.outcome {
            Outcome::Failed(reason) => {
                Answer::Failed { at: now + recorded.delay_s.unwrap_or(0.0), reason: reason.clone() }
            }
            Outcome::Report(report) => {
                let mut report = report.clone();
                let at = now + recorded.delay_s.unwrap_or_else(|| recorded_latency_s(&report));
                report.keyframe_seq = seq;
                report.stamp = stamp;
                report.robot_id = robot_id.to_owned();
                Answer::Report { at, report }
            }
        }
    }
}
