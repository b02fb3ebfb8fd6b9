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
/// Largest accepted hazard reach (`reach_m`), in metres.
pub const MAX_REACH_M: f32 = 5.0;

/// One hazardous object and the anxiety it causes (1 = negligible .. 3 = high).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hazard {
    pub label: String,
    pub anxiety: u8,
    #[serde(default)]
    pub reasoning: String,
    /// How far the object can move from where it is seen (a door leaf's width about its
    /// hinge, a chair's roll), in metres, 0..=[`MAX_REACH_M`]; absent when the reasoner
    /// did not say, and then the edge uses the extent of the hazard's footprint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_m: Option<f32>,
}

impl Hazard {
    /// A hazard without a reach.
    pub fn new(label: impl Into<String>, anxiety: u8, reasoning: impl Into<String>) -> Self {
        Self { label: label.into(), anxiety, reasoning: reasoning.into(), reach_m: None }
    }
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

    /// Checks ranges and sizes: anxiety in 1..=3, reach in 0..=[`MAX_REACH_M`], finite
    /// stamp, bounded lists and labels.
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
            if let Some(reach) = hazard.reach_m
                && !(reach.is_finite() && (0.0..=MAX_REACH_M).contains(&reach))
            {
                return Err(field(
                    format!("hazards[{i}].reach_m"),
                    format!("{reach} m for `{}` is outside 0..={MAX_REACH_M} m", hazard.label),
                ));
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
    use proptest::prelude::*;

    fn report() -> HazardReport {
        HazardReport {
            robot_id: "go1".into(),
            keyframe_seq: 42,
            stamp: 12.5,
            hazards: vec![Hazard::new("closed door", 1, "")],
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
    fn reach_is_optional_and_round_trips() {
        let old = br#"{"robot_id":"go1","keyframe_seq":1,"stamp":0,
          "hazards":[{"label":"closed door","anxiety":2}]}"#;
        assert_eq!(HazardReport::from_json(old).unwrap().hazards[0].reach_m, None);
        let json = report().to_json();
        assert!(!String::from_utf8_lossy(&json).contains("reach_m"), "absent stays absent");
        let mut r = report();
        r.hazards[0].reach_m = Some(0.9);
        let json = r.to_json();
        assert!(String::from_utf8_lossy(&json).contains(r#""reach_m":0.9"#));
        assert_eq!(HazardReport::from_json(&json), Ok(r.clone()));
        for edge in [0.0, MAX_REACH_M] {
            r.hazards[0].reach_m = Some(edge);
            assert_eq!(r.validate(), Ok(()), "{edge}");
        }
        let null = br#"{"robot_id":"go1","keyframe_seq":1,"stamp":0,
          "hazards":[{"label":"door","anxiety":2,"reach_m":null}]}"#;
        assert_eq!(HazardReport::from_json(null).unwrap().hazards[0].reach_m, None);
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
        for bad in [-0.1, 5.01, f32::NAN, f32::INFINITY] {
            let mut r = report();
            r.hazards[0].reach_m = Some(bad);
            let err = r.validate().unwrap_err().to_string();
            assert!(err.contains("hazards[0].reach_m") && err.contains("closed door"), "{err}");
        }
        let mut r = report();
        r.latency_ms.insert("reasoner".into(), -1.0);
        assert!(
            matches!(r.validate(), Err(ReportError::Field { field, .. }) if field == "latency_ms.reasoner")
        );
    }

    proptest! {
        /// Any number written as `reach_m` decodes, and is accepted exactly when it lies
        /// in 0..=5 m; a rejection names the hazard's field.
        #[test]
        fn any_written_reach_is_accepted_iff_in_range(reach in -10.0f64..10.0, i in 0usize..3) {
            let mut hazards: Vec<String> = (0..3)
                .map(|k| format!(r#"{{"label":"h{k}","anxiety":2}}"#))
                .collect();
            hazards[i] = format!(r#"{{"label":"h{i}","anxiety":2,"reach_m":{reach}}}"#);
            let json = format!(
                r#"{{"robot_id":"go1","keyframe_seq":1,"stamp":0,"hazards":[{}]}}"#,
                hazards.join(",")
            );
            let as_f32 = reach as f32;
            match HazardReport::from_json(json.as_bytes()) {
                Ok(report) => {
                    prop_assert!((0.0..=MAX_REACH_M).contains(&as_f32));
                    prop_assert_eq!(report.hazards[i].reach_m, Some(as_f32));
                }
                Err(ReportError::Field { field, reason }) => {
                    prop_assert!(!(0.0..=MAX_REACH_M).contains(&as_f32));
                    prop_assert_eq!(field, format!("hazards[{i}].reach_m"));
                    let named = format!("`h{i}`");
                    prop_assert!(reason.contains(&named), "{} lacks {}", reason, named);
                }
                Err(other) => prop_assert!(false, "{other}"),
            }
        }
    }
}
