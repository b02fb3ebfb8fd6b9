//! The simulated part of `lac-sim serve`'s `/status`: the stepper's state at one instant
//! (pose, velocities, watchdog, collisions, hazard zones, goal, time limit, fired events)
//! as JSON.

use lac_shared::VelocityCommand;
use serde::Serialize;

use crate::stepper::{CollisionInfo, HazardZoneEntry, WorldStepper};

/// A fired event as shown in the status.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventRecord {
    pub name: String,
    pub time_s: f64,
}

/// A hazard zone of the scenario and when its warning was first seen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneRecord {
    pub name: String,
    /// Whether the zone has a warning; one without counts from the start.
    pub has_warning: bool,
    /// When the warning was first seen in a rendered frame (`None`: not yet, or none).
    pub warned_at_s: Option<f64>,
    /// Entering the zone now fails the run (no warning needed, or its warning was seen).
    pub armed: bool,
}

/// A planar pose for the status.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseRecord {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

/// The route's goal for the status.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GoalRecord {
    pub x: f64,
    pub y: f64,
    pub tolerance_m: f64,
}

/// A body velocity for the status.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct VelocityRecord {
    pub linear_x: f64,
    pub linear_y: f64,
    pub angular_z: f64,
}

impl From<VelocityCommand> for VelocityRecord {
    fn from(v: VelocityCommand) -> Self {
        Self { linear_x: v.linear_x, linear_y: v.linear_y, angular_z: v.angular_z }
    }
}

/// What the stepper's state looks like at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoreSnapshot {
    pub sim_time_s: f64,
    pub pose: PoseRecord,
    /// The body velocity after limits.
    pub velocity: VelocityRecord,
    /// The command currently driving the robot (zero when stopped by watchdog or collision).
    pub effective_command: VelocityRecord,
    pub odometer_m: f64,
    /// Simulated seconds since the last command arrived; `None` before the first.
    pub last_cmd_age_s: Option<f64>,
    /// No command is driving the robot because the last one is too old (or none came).
    pub watchdog_stopped: bool,
    pub collisions: Vec<CollisionInfo>,
    /// The scenario's hazard zones, in file order.
    pub hazard_zones: Vec<ZoneRecord>,
    /// The hazard zone the robot entered after being warned (a failure, like a collision).
    pub entered_hazard_zone: Option<HazardZoneEntry>,
    /// The robot hit something or entered a hazard zone and no longer moves.
    pub halted: bool,
    pub goal: GoalRecord,
    pub goal_reached: bool,
    pub goal_time_s: Option<f64>,
    pub timed_out: bool,
    pub time_limit_s: f64,
    /// Goal reached, collision, hazard zone entered or time limit passed.
    pub finished: bool,
    pub events: Vec<EventRecord>,
}

impl CoreSnapshot {
    /// The state of `stepper` now.
    pub fn of(stepper: &WorldStepper) -> Self {
        let pose = stepper.robot().pose();
        let route = stepper.route();
        Self {
            sim_time_s: stepper.time(),
            pose: PoseRecord { x: pose.x, y: pose.y, yaw: pose.yaw },
            velocity: stepper.robot().velocity().into(),
            effective_command: stepper.effective_command().into(),
            odometer_m: stepper.odometer(),
            last_cmd_age_s: stepper.command_age(),
            watchdog_stopped: stepper.watchdog_stopped(),
            collisions: stepper.collisions().to_vec(),
            hazard_zones: stepper
                .hazard_zones()
                .iter()
                .enumerate()
                .map(|(i, z)| {
                    let warned_at_s = stepper.zone_warned_at(i);
                    ZoneRecord {
                        name: z.name.clone(),
                        has_warning: z.warning.is_some(),
                        warned_at_s,
                        armed: z.warning.is_none() || warned_at_s.is_some(),
                    }
                })
                .collect(),
            entered_hazard_zone: stepper.zone_entry().cloned(),
            halted: stepper.halted(),
            goal: GoalRecord {
                x: route.goal.x,
                y: route.goal.y,
                tolerance_m: route.goal_tolerance,
            },
            goal_reached: stepper.goal_time().is_some(),
            goal_time_s: stepper.goal_time(),
            timed_out: stepper.timed_out(),
            time_limit_s: route.time_limit_s,
            finished: stepper.finished(),
            events: stepper
                .world()
                .fired_events()
                .iter()
                .map(|e| EventRecord { name: e.name.clone(), time_s: e.time })
                .collect(),
        }
    }
}
