//! The hazard report: the JSON contract between the cloud's reasoner and the edge.
//! One report lists the hazardous objects of one keyframe with their anxiety (1..3).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Largest accepted JSON report, in bytes.
pub const MAX_REPORT_BYTES: usize = 1 << 20;
/// Largest number of hazards a report may list.
pub const MAX_HAZARDS: usize = 256;
/// Longest accepted label or model name, in bytes.
pub const MAX_LABEL_BYTES: usize = 256;

/// One hazardous object and the anxiety it causes (1 = negligible .. 3 = high).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hazard {
    pub label: String,
    pub anxiety: u8,
    #[serde(default)]
    pub reasoning: String,
}

/// A reasoning cycle's answer for one keyframe, as defined in DESIGN.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct HazardReport {
    pub robot_id: String,
    pub keyframe_seq: u64,
    /// Keyframe time in seconds (the robot's clock).
    pub stamp: f64,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub object_list: Vec<String>,
    #[serde(default)]
    pub hazard_reasoning: String,
    #[serde(default)]
    pub hazards: Vec<Hazard>,
    /// Backend that produced the report: `openai`, `scene-oracle`, `replay`, ...
    #[serde(default)]
    pub source: String,
    /// Model per stage, e.g. `{"reasoner": "...", "evaluator": "..."}`.
    #[serde(default)]
    pub models: BTreeMap<String, String>,
    /// Latency per stage in milliseconds.
    #[serde(default)]
    pub latency_ms: BTreeMap<String, f64>,
}

/// Why a hazard report was rejected; names the offending field.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ReportError {
    #[error("hazard report is {size} bytes, limit {limit}")]
    TooLarge { size: usize, limit: usize },
    #[error("hazard report is not valid JSON: {0}")]
    Json(String),
    #[error("hazard report field `{field}` is invalid: {reason}")]
    Field { field: String, reason: String },
}

impl HazardReport {
    /// Parses and validates a report from JSON bytes.
    pub fn from_json(bytes: &[u8]) -> Result<Self, ReportError> {
        if bytes.len() > MAX_REPORT_BYTES {
            return Err(ReportError::TooLarge { size: bytes.len(), limit: MAX_REPORT_BYTES });
        }
        let report: HazardReport =
            serde_json::from_slice(bytes).map_err(|e| ReportError::Json(e.to_string()))?;
        report.validate()?;
        Ok(report)
    }

    /// Serialises the report as compact JSON.
    pub fn to_json(&self) -> Vec<u8> {
        // Serialising plain data with string keys cannot fail.
        serde_json::to_vec(self).unwrap_or_default()
    }

    /// Checks ranges and sizes: anxiety in 1..=3, finite stamp, bounded lists and labels.
    pub fn validate(&self) -> Result<(), ReportError> {
        let field = |field: String, reason: String| ReportError::Field { field, reason };
        if !self.stamp.is_finite() {
            return Err(field("stamp".into(), format!("{} is not finite", self.stamp)));
        }
        if self.robot_id.len() > MAX_LABEL_BYTES {
            return Err(field("robot_id".into(), "too long".into()));
        }
        if self.hazards.len() > MAX_HAZARDS {
            return Err(field(
                "hazards".into(),
                format!("{} entries, limit {MAX_HAZARDS}", self.hazards.len()),
            ));
        }
        for (i, hazard) in self.hazards.iter().enumerate() {
            if !(1..=3).contains(&hazard.anxiety) {
                return Err(field(
                    format!("hazards[{i}].anxiety"),
                    format!("{} is outside 1..3", hazard.anxiety),
                ));
            }
            if hazard.label.trim().is_empty() || hazard.label.len() > MAX_LABEL_BYTES {
                return Err(field(format!("hazards[{i}].label"), "empty or too long".into()));
            }
        }
        for (stage, ms) in &self.latency_ms {
            if !ms.is_finite() || *ms < 0.0 {
                return Err(field(
                    format!("latency_ms.{stage}"),
                    format!("{ms} is not a duration"),
                ));
            }
        }
        Ok(())
    }

    /// Labels of the listed hazards, in order.
    pub fn labels(&self) -> Vec<String> {
        self.hazards.iter().map(|h| h.label.clone()).collect()
    }
}
