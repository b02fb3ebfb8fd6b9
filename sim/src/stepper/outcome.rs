//! What a physics step reports: the contact that halted the robot, recorded as a
//! [`CollisionInfo`] for results and status.

use serde::{Deserialize, Serialize};

use crate::collision::Contact;

/// Where the robot hit an object and when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionInfo {
    pub object: String,
    pub label: String,
    pub time_s: f64,
    pub x: f64,
    pub y: f64,
}

/// The result of one [`super::WorldStepper::step`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepOutcome {
    /// The contact of this step, when the robot hit something (it is halted from now on).
    pub contact: Option<Contact>,
    /// The robot reached the route's goal in this step.
    pub reached_goal: bool,
}
