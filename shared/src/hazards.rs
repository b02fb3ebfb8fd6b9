//! The hazard state the edge publishes on `lac/robot/{id}/hazards` as JSON: the hazard
//! report it is navigating with (if any), how old it is, and whether it is stale, so
//! any zenoh tool can see what the robot currently fears.

use crate::codec::{JsonMessage, decode_json, encode_json};
use crate::error::WireError;
use crate::limits::{Limits, check_finite, check_non_negative, check_robot_id};
use crate::report::HazardReport;
use serde::{Deserialize, Serialize};

/// The hazard report in use on one robot.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ActiveHazards {
    pub robot_id: String,
    /// Time of publication, seconds on the robot's clock.
    pub stamp: f64,
    /// The report the hazard layer is built from; `None` before the first one.
    #[serde(default)]
    pub report: Option<HazardReport>,
    /// `stamp` minus the time the report was received, seconds.
    #[serde(default)]
    pub report_age_s: Option<f64>,
    /// The report is older than the configured staleness limit.
    #[serde(default)]
    pub stale: bool,
}

impl ActiveHazards {
    /// Checks the robot id, stamp, age, and the embedded report's own validation.
    pub fn validate(&self, _limits: &Limits) -> Result<(), WireError> {
        check_robot_id("robot_id", &self.robot_id)?;
        check_finite("stamp", self.stamp)?;
        if let Some(age) = self.report_age_s {
            check_non_negative("report_age_s", age)?;
        }
        if let Some(report) = &self.report {
            report.validate().map_err(|e| WireError::from_report("report", e))?;
        }
        Ok(())
    }

    /// Labels of the hazards in use (empty without a report).
    pub fn labels(&self) -> Vec<String> {
        self.report.as_ref().map(HazardReport::labels).unwrap_or_default()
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

impl JsonMessage for ActiveHazards {
    const NAME: &'static str = "active hazards";
    fn check(&self, limits: &Limits) -> Result<(), WireError> {
        self.validate(limits)
    }
}
