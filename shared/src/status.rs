//! The edge's status published on `lac/robot/{id}/status` as JSON: input and output
//! rates, per-stage timings, the cloud link state, the age of the hazard report in use,
//! and counters (rejected frames, failed queries ...), for dashboards and alerting.

use crate::codec::{JsonMessage, decode_json, encode_json};
use crate::error::WireError;
use crate::limits::{Limits, check_finite, check_non_negative, check_robot_id};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Whether the edge can currently reach a cloud reasoner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CloudLink {
    /// A cloud liveliness token is present and recent queries were answered.
    Up,
    /// No cloud token, or queries get no replies.
    Down,
    /// Not yet known (just started).
    #[default]
    Unknown,
}

/// One status snapshot of a robot's edge process.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EdgeStatus {
    pub robot_id: String,
    /// Time of the snapshot, seconds on the robot's clock.
    pub stamp: f64,
    /// Rate of accepted RGB-D frames, Hz.
    #[serde(default)]
    pub frame_rate_hz: f64,
    /// Rate of published cost maps, Hz.
    #[serde(default)]
    pub costmap_rate_hz: f64,
    /// Recent duration of each pipeline stage in milliseconds (`segment`, `project`, ...).
    #[serde(default)]
    pub stage_ms: BTreeMap<String, f64>,
    #[serde(default)]
    pub cloud_link: CloudLink,
    /// Age of the hazard report in use, seconds; `None` before the first report.
    #[serde(default)]
    pub report_age_s: Option<f64>,
    /// Keyframe sequence number of the hazard report in use.
    #[serde(default)]
    pub report_keyframe_seq: Option<u64>,
    /// The report in use is older than the configured staleness limit.
    #[serde(default)]
    pub report_stale: bool,
    /// Monotonic counters since start (`frames_rejected`, `reason_timeouts`, ...).
    #[serde(default)]
    pub counters: BTreeMap<String, u64>,
}

impl EdgeStatus {
    /// Checks the robot id, finite stamp, non-negative rates, timings and age, and the
    /// sizes of both maps.
    pub fn validate(&self, limits: &Limits) -> Result<(), WireError> {
        check_robot_id("robot_id", &self.robot_id)?;
        check_finite("stamp", self.stamp)?;
        check_non_negative("frame_rate_hz", self.frame_rate_hz)?;
        check_non_negative("costmap_rate_hz", self.costmap_rate_hz)?;
        limits.check_list("stage_ms", self.stage_ms.len())?;
        for (stage, ms) in &self.stage_ms {
            limits.check_string("stage_ms key", stage)?;
            check_non_negative(&format!("stage_ms.{stage}"), *ms)?;
        }
        if let Some(age) = self.report_age_s {
            check_non_negative("report_age_s", age)?;
        }
        limits.check_list("counters", self.counters.len())?;
        for name in self.counters.keys() {
            limits.check_string("counters key", name)?;
        }
        Ok(())
    }

    /// Validates (value rules only, see [`crate::codec::encode_json`]) and encodes as JSON
    /// with `format_version`.
    pub fn to_json(&self) -> Result<Vec<u8>, WireError> {
        encode_json(self)
    }

    /// Decodes and validates JSON.
    pub fn from_json(bytes: &[u8], limits: &Limits) -> Result<Self, WireError> {
        decode_json(bytes, limits)
    }
}

impl JsonMessage for EdgeStatus {
    const NAME: &'static str = "edge status";
    fn check(&self, limits: &Limits) -> Result<(), WireError> {
        self.validate(limits)
    }
}
