//! The velocity command the edge publishes on `lac/robot/{id}/cmd_vel` for the robot
//! driver or simulator, in the base frame (x forward, y left, yaw rate about +z).

use crate::error::WireError;
use crate::limits::check_finite;
use serde::{Deserialize, Serialize};

/// A body-frame velocity command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VelocityCommand {
    /// Time the command was computed, seconds on the robot's clock.
    pub stamp: f64,
    /// Forward velocity, m/s.
    pub linear_x: f64,
    /// Leftward velocity, m/s (0 for non-holonomic bases).
    pub linear_y: f64,
    /// Yaw rate, rad/s, counter-clockwise positive.
    pub angular_z: f64,
}

impl VelocityCommand {
    /// A command of these velocities with stamp 0.
    pub const fn new(linear_x: f64, linear_y: f64, angular_z: f64) -> Self {
        VelocityCommand { stamp: 0.0, linear_x, linear_y, angular_z }
    }

    /// A zero-velocity command at `stamp`.
    pub fn stop(stamp: f64) -> Self {
        VelocityCommand { stamp, ..Default::default() }
    }

    /// Checks that every component is finite.
    pub fn validate(&self) -> Result<(), WireError> {
        check_finite("stamp", self.stamp)?;
        check_finite("linear_x", self.linear_x)?;
        check_finite("linear_y", self.linear_y)?;
        check_finite("angular_z", self.angular_z)
    }
}
