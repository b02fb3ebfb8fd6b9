//! One line of the report log: which robot and keyframe, when it was answered, and
//! either the hazard report or the error that ended the reasoning cycle.

use lac_shared::HazardReport;
use serde::{Deserialize, Serialize};
use std::time::{SystemTime, UNIX_EPOCH};

/// A logged reasoning outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogRecord {
    pub robot_id: String,
    pub keyframe_seq: u64,
    /// When the cloud finished the cycle, milliseconds since the Unix epoch.
    pub time_unix_ms: u64,
    /// The report, when the cycle succeeded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<HazardReport>,
    /// The error, when it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl LogRecord {
    pub fn report(report: HazardReport, time_unix_ms: u64) -> Self {
        Self {
            robot_id: report.robot_id.clone(),
            keyframe_seq: report.keyframe_seq,
            time_unix_ms,
            report: Some(report),
            error: None,
        }
    }

    pub fn failure(robot_id: &str, keyframe_seq: u64, error: String, time_unix_ms: u64) -> Self {
        Self {
            robot_id: robot_id.into(),
            keyframe_seq,
            time_unix_ms,
            report: None,
            error: Some(error),
        }
    }

    /// A record is well formed when it holds exactly one of report or error, and the
    /// report (if any) is valid and belongs to the record's robot and keyframe.
    pub fn is_well_formed(&self) -> bool {
        match (&self.report, &self.error) {
            (Some(report), None) => {
                report.validate().is_ok()
                    && report.robot_id == self.robot_id
                    && report.keyframe_seq == self.keyframe_seq
            }
            (None, Some(_)) => true,
            _ => false,
        }
    }
}

/// Milliseconds since the Unix epoch now (0 if the clock is before 1970).
pub fn now_unix_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_millis() as u64).unwrap_or(0)
}
