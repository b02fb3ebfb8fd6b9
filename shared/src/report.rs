//! The hazard report: the JSON contract between the cloud's reasoner and the edge.
//! One report lists the hazardous objects of one keyframe with their anxiety (1..3).

use crate::codec::{FORMAT_VERSION, JsonMessage};
use crate::error::{ReportError, WireError};
use crate::limits::Limits;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Largest accepted JSON report, in bytes.
pub const MAX_REPORT_BYTES: usize = 1 << 20;
/// Largest number of hazards a report may list.
pub const MAX_HAZARDS: usize = 256;
/// Longest accepted label or model name, in bytes.
pub const MAX_LABEL_BYTES: usize = 256;
/// Largest number of entries in `object_list`.
pub const MAX_OBJECTS: usize = 1024;
/// Largest number of entries in `models` or `latency_ms`.
pub const MAX_STAGES: usize = 32;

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

impl HazardReport {
    /// Parses and validates a report from JSON bytes. A `"format_version"` key is
    /// optional; when present it must be [`FORMAT_VERSION`].
    pub fn from_json(bytes: &[u8]) -> Result<Self, ReportError> {
        if bytes.len() > MAX_REPORT_BYTES {
            return Err(ReportError::TooLarge { size: bytes.len(), limit: MAX_REPORT_BYTES });
        }
        let json_error = |e: serde_json::Error| ReportError::Json(e.to_string());
        if let Some(found) = crate::codec::unsupported_json_version(bytes).map_err(json_error)? {
            return Err(ReportError::Field {
                field: "format_version".into(),
                reason: format!("{found} is not supported, this build speaks {FORMAT_VERSION}"),
            });
        }
        let report: HazardReport = serde_json::from_slice(bytes).map_err(json_error)?;
        report.validate()?;
        Ok(report)
    }

    /// Serialises the report as compact JSON, with `"format_version"` as its first key.
    pub fn to_json(&self) -> Vec<u8> {
        // Serialising plain data with string keys cannot fail.
        crate::codec::to_versioned_json(self).unwrap_or_default()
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
        if self.object_list.len() > MAX_OBJECTS {
            return Err(field(
                "object_list".into(),
                format!("{} entries, limit {MAX_OBJECTS}", self.object_list.len()),
            ));
        }
        for (name, map_len) in
            [("models", self.models.len()), ("latency_ms", self.latency_ms.len())]
        {
            if map_len > MAX_STAGES {
                return Err(field(name.into(), format!("{map_len} entries, limit {MAX_STAGES}")));
            }
        }
        for (stage, model) in &self.models {
            if model.len() > MAX_LABEL_BYTES {
                return Err(field(format!("models.{stage}"), "too long".into()));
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

impl JsonMessage for HazardReport {
    const NAME: &'static str = "hazard report";
    /// The report's own validation; `limits.max_json_bytes` bounds the size on decode.
    fn check(&self, _limits: &Limits) -> Result<(), WireError> {
        self.validate().map_err(|e| WireError::from_report("", e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> HazardReport {
        HazardReport {
            robot_id: "go1".into(),
            keyframe_seq: 42,
            stamp: 12.5,
            hazards: vec![Hazard { label: "closed door".into(), anxiety: 1, reasoning: "".into() }],
            ..Default::default()
        }
    }

    #[test]
    fn the_design_example_parses() {
        let json = br#"{ "robot_id": "go1", "keyframe_seq": 42, "stamp": 12.5,
          "description": "...", "object_list": ["desk", "closed door"],
          "hazard_reasoning": "The closed door may suddenly open ...",
          "hazards": [ { "label": "closed door", "anxiety": 1, "reasoning": "..." } ],
          "source": "openai", "models": { "reasoner": "gpt-4o-2024-11-20", "evaluator": "gpt-4o-mini" },
          "latency_ms": { "reasoner": 3100, "evaluator": 900 } }"#;
        let report = HazardReport::from_json(json).unwrap();
        assert_eq!(report.labels(), vec!["closed door".to_string()]);
        assert_eq!(report.latency_ms["reasoner"], 3100.0);
        assert_eq!(report.models["evaluator"], "gpt-4o-mini");
    }

    #[test]
    fn to_json_carries_the_format_version_and_parses_back() {
        let json = report().to_json();
        assert!(json.starts_with(br#"{"format_version":1,"robot_id":"go1""#));
        assert_eq!(HazardReport::from_json(&json), Ok(report()));
        let decoded: HazardReport = crate::codec::decode_json(&json, &Limits::default()).unwrap();
        assert_eq!(decoded, report());
    }

    #[test]
    fn unsupported_versions_are_rejected() {
        let json = br#"{"format_version": 2, "robot_id": "go1", "keyframe_seq": 1, "stamp": 0}"#;
        let err = HazardReport::from_json(json).unwrap_err();
        assert!(matches!(err, ReportError::Field { ref field, .. } if field == "format_version"));
        let err = crate::codec::decode_json::<HazardReport>(json, &Limits::default());
        assert_eq!(err, Err(WireError::UnsupportedVersion { found: 2, supported: 1 }));
    }

    #[test]
    fn validation_names_the_field() {
        let mut r = report();
        r.hazards[0].anxiety = 4;
        let err = crate::codec::decode_json::<HazardReport>(&r.to_json(), &Limits::default());
        assert_eq!(err.unwrap_err().field(), Some("hazards[0].anxiety"));
        let mut r = report();
        r.object_list = vec!["x".into(); MAX_OBJECTS + 1];
        assert!(
            matches!(r.validate(), Err(ReportError::Field { field, .. }) if field == "object_list")
        );
        let mut r = report();
        r.latency_ms.insert("reasoner".into(), -1.0);
        assert!(
            matches!(r.validate(), Err(ReportError::Field { field, .. }) if field == "latency_ms.reasoner")
        );
    }
}
