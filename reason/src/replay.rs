//! The `replay` backend: answers from hazard reports recorded in a JSONL file (plain
//! reports, or records of this service's report log), for reproducible offline runs.
//! Reports are found by robot and keyframe sequence, or handed out in file order.

use crate::backend::{BoxFuture, ReasonError, Reasoner, SyncReasoner, checked};
use crate::record::LogRecord;
use lac_shared::{HazardReport, KeyframeRequest};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// How a keyframe is matched to a recorded report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplayMode {
    /// The report with the keyframe's robot id and sequence number.
    #[default]
    BySeq,
    /// The robot's next report in file order (wrapping around); robots without
    /// reports of their own take the file's reports in order.
    InOrder,
}

/// `[reasoning.replay]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ReplaySettings {
    pub file: PathBuf,
    pub mode: ReplayMode,
}

/// A replay file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("cannot read replay file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("replay file line {line}: {reason}")]
    Line { line: usize, reason: String },
    #[error("replay file has no reports")]
    Empty,
}

/// The replay backend.
#[derive(Debug)]
pub struct ReplayReasoner {
    reports: Vec<HazardReport>,
    by_key: HashMap<(String, u64), usize>,
    by_robot: HashMap<String, Vec<usize>>,
    mode: ReplayMode,
    cursors: Mutex<HashMap<String, usize>>,
}

impl ReplayReasoner {
    /// Parses JSONL text: each non-empty line is a hazard report or a report-log record
    /// (log records that hold a failure are skipped).
    pub fn parse(text: &str, mode: ReplayMode) -> Result<Self, ReplayError> {
        let mut reports = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            if line.trim().is_empty() {
                continue;
            }
            let value: serde_json::Value = serde_json::from_str(line)
                .map_err(|e| ReplayError::Line { line: line_no, reason: e.to_string() })?;
            let report = if value.get("time_unix_ms").is_some() {
                let record: LogRecord = serde_json::from_value(value)
                    .map_err(|e| ReplayError::Line { line: line_no, reason: e.to_string() })?;
                match record.report {
                    Some(report) => report,
                    None => continue,
                }
            } else {
                HazardReport::from_json(line.as_bytes())
                    .map_err(|e| ReplayError::Line { line: line_no, reason: e.to_string() })?
            };
            report
                .validate()
                .map_err(|e| ReplayError::Line { line: line_no, reason: e.to_string() })?;
            reports.push(report);
        }
        if reports.is_empty() {
            return Err(ReplayError::Empty);
        }
        let mut by_key = HashMap::new();
        let mut by_robot: HashMap<String, Vec<usize>> = HashMap::new();
        for (i, r) in reports.iter().enumerate() {
            by_key.insert((r.robot_id.clone(), r.keyframe_seq), i);
            by_robot.entry(r.robot_id.clone()).or_default().push(i);
        }
        Ok(Self { reports, by_key, by_robot, mode, cursors: Mutex::new(HashMap::new()) })
    }

    pub fn load(settings: &ReplaySettings, base: &Path) -> Result<Self, ReplayError> {
        let path = base.join(&settings.file);
        let text =
            std::fs::read_to_string(&path).map_err(|source| ReplayError::Read { path, source })?;
        Self::parse(&text, settings.mode)
    }

    pub fn len(&self) -> usize {
        self.reports.len()
    }

    pub fn is_empty(&self) -> bool {
        self.reports.is_empty()
    }

    fn pick(&self, keyframe: &KeyframeRequest) -> Option<&HazardReport> {
        match self.mode {
            ReplayMode::BySeq => self
                .by_key
                .get(&(keyframe.robot_id.clone(), keyframe.seq))
                .map(|&i| &self.reports[i]),
            ReplayMode::InOrder => {
                let mut cursors = self.cursors.lock().unwrap_or_else(|p| p.into_inner());
                let cursor = cursors.entry(keyframe.robot_id.clone()).or_insert(0);
                let index = match self.by_robot.get(&keyframe.robot_id) {
                    Some(own) => own[*cursor % own.len()],
                    None => *cursor % self.reports.len(),
                };
                *cursor += 1;
                Some(&self.reports[index])
            }
        }
    }
}

impl SyncReasoner for ReplayReasoner {
    fn reason_now(&self, keyframe: &KeyframeRequest) -> Result<HazardReport, ReasonError> {
        let recorded = self.pick(keyframe).ok_or_else(|| ReasonError::NoReplay {
            robot_id: keyframe.robot_id.clone(),
            seq: keyframe.seq,
        })?;
        let mut report = recorded.clone();
        // The answer is about this keyframe, whatever was recorded.
        report.robot_id = keyframe.robot_id.clone();
        report.keyframe_seq = keyframe.seq;
        report.stamp = keyframe.stamp;
        report.source = "replay".into();
        checked(report)
    }
}

impl Reasoner for ReplayReasoner {
    fn source(&self) -> &str {
        "replay"
    }

    fn reason<'a>(
        &'a self,
        keyframe: &'a KeyframeRequest,
    ) -> BoxFuture<'a, Result<HazardReport, ReasonError>> {
        Box::pin(async move { self.reason_now(keyframe) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lac_shared::Hazard;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn parse_never_panics(text in "(?s).{0,300}") {
            let _ = ReplayReasoner::parse(&text, ReplayMode::InOrder);
        }
    }

    fn report(robot: &str, seq: u64, label: &str) -> HazardReport {
        HazardReport {
            robot_id: robot.into(),
            keyframe_seq: seq,
            stamp: 1.0,
            hazards: vec![Hazard::new(label, 2, "")],
            source: "openai".into(),
            ..Default::default()
        }
    }

    fn keyframe(robot: &str, seq: u64) -> KeyframeRequest {
        KeyframeRequest {
            robot_id: robot.into(),
            seq,
            stamp: 9.0,
            jpeg: Vec::new(),
            previous_labels: Vec::new(),
            annotations: Vec::new(),
            sign_texts: Vec::new(),
        }
    }

    fn file() -> String {
        let log_line =
            serde_json::to_string(&LogRecord::report(report("b", 5, "cart"), 10)).unwrap();
        let failure = serde_json::to_string(&LogRecord::failure("b", 6, "x".into(), 11)).unwrap();
        let plain = |r: HazardReport| String::from_utf8(r.to_json()).unwrap();
        format!(
            "{}\n\n{log_line}\n{failure}\n{}\n",
            plain(report("a", 1, "door")),
            plain(report("a", 2, "sign"))
        )
    }

    #[test]
    fn by_seq_finds_the_recorded_keyframe() {
        let replay = ReplayReasoner::parse(&file(), ReplayMode::BySeq).unwrap();
        assert_eq!(replay.len(), 3);
        let got = replay.reason_now(&keyframe("b", 5)).unwrap();
        assert_eq!(
            (got.hazards[0].label.as_str(), got.stamp, got.source.as_str()),
            ("cart", 9.0, "replay")
        );
        assert_eq!(
            replay.reason_now(&keyframe("a", 3)),
            Err(ReasonError::NoReplay { robot_id: "a".into(), seq: 3 })
        );
    }

    #[test]
    fn in_order_cycles_per_robot() {
        let replay = ReplayReasoner::parse(&file(), ReplayMode::InOrder).unwrap();
        let labels: Vec<String> = (0..3)
            .map(|i| replay.reason_now(&keyframe("a", 100 + i)).unwrap().hazards[0].label.clone())
            .collect();
        assert_eq!(labels, ["door", "sign", "door"]);
        let other: Vec<String> = (0..4)
            .map(|i| replay.reason_now(&keyframe("zz", i)).unwrap().hazards[0].label.clone())
            .collect();
        assert_eq!(other, ["door", "cart", "sign", "door"]);
        assert_eq!(replay.reason_now(&keyframe("zz", 4)).unwrap().robot_id, "zz");
    }

    #[test]
    fn bad_files_name_the_line() {
        let err = ReplayReasoner::parse("{\"robot_id\":\"a\"}\n", ReplayMode::BySeq).unwrap_err();
        assert!(matches!(err, ReplayError::Line { line: 1, .. }), "{err}");
        let bad_score =
            r#"{"robot_id":"a","keyframe_seq":1,"stamp":0,"hazards":[{"label":"x","anxiety":7}]}"#;
        assert!(matches!(
            ReplayReasoner::parse(bad_score, ReplayMode::BySeq),
            Err(ReplayError::Line { line: 1, .. })
        ));
        assert!(matches!(
            ReplayReasoner::parse("\n\n", ReplayMode::BySeq),
            Err(ReplayError::Empty)
        ));
    }
}
