//! What a physics step reports: the contact that halted the robot, recorded as a
//! [`CollisionInfo`] for results and status, the hazard zone it entered
//! ([`HazardZoneEntry`]) and the events that fired.

use serde::{Deserialize, Serialize};

use crate::collision::Contact;
use crate::world::events::FiredEvent;

/// Where the robot hit an object and when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionInfo {
    pub object: String,
    pub label: String,
    pub time_s: f64,
    pub x: f64,
    pub y: f64,
}

/// Where and when the robot's footprint entered a hazard zone it had been warned of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HazardZoneEntry {
    pub zone: String,
    /// The object whose footprint is the zone.
    pub object: String,
    pub time_s: f64,
    pub x: f64,
    pub y: f64,
    /// When the zone's warning was first seen (`None` for a zone without a warning).
    pub warned_at_s: Option<f64>,
}

/// The result of one [`super::WorldStepper::step`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepOutcome {
    /// The contact of this step, when the robot hit something (it is halted from now on).
    pub contact: Option<Contact>,
    /// The hazard zone entered in this step (the robot is halted from now on).
    pub entered_zone: Option<HazardZoneEntry>,
    /// The robot reached the route's goal in this step.
    pub reached_goal: bool,
    /// Events fired in this step.
    pub events: Vec<FiredEvent>,
}
