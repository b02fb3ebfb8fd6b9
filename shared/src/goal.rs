//! The navigation goal accepted on `lac/robot/{id}/goal` as JSON: a world position and
//! an optional final heading, from a dashboard, the simulator or an operator tool.

use crate::codec::{JsonMessage, decode_json, encode_json};
use crate::error::WireError;
use crate::limits::{Limits, check_finite};
use serde::{Deserialize, Serialize};

/// Where the robot should go, in world coordinates (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Goal {
    pub x: f64,
    pub y: f64,
    /// Final heading; `None` means any heading.
    #[serde(default)]
    pub yaw: Option<f64>,
}

impl Goal {
    /// Checks that the position and heading are finite.
    pub fn validate(&self) -> Result<(), WireError> {
        check_finite("x", self.x)?;
        check_finite("y", self.y)?;
        if let Some(yaw) = self.yaw {
            check_finite("yaw", yaw)?;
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

impl JsonMessage for Goal {
    const NAME: &'static str = "goal";
    fn check(&self, _limits: &Limits) -> Result<(), WireError> {
        self.validate()
    }
}
