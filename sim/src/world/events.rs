//! Scenario events: triggers (a time, the robot coming within a distance of a point or
//! an object, or the robot crossing a line segment) and the actions they start (swing,
//! slide, change, appear, vanish).
//! Everything is a function of simulated time, so runs are deterministic.

use super::crossing::step_meets_segment;
use super::object::{Object, Sign};
use super::shape::Shape;
use crate::geom::Vec2;
use std::collections::BTreeMap;

/// Tolerance of time comparisons (seconds), so that a clock advanced by repeated steps
/// (0.1 + 0.1 + ...) still meets times written in the file.
pub const TIME_EPSILON: f64 = 1e-9;

/// What makes an event fire. Each event fires at most once.
#[derive(Debug, Clone, PartialEq)]
pub enum Trigger {
    /// At simulated time `time` (seconds).
    AtTime { time: f64 },
    /// When the robot's centre comes within `distance` of `point`.
    RobotNearPoint { point: Vec2, distance: f64 },
    /// When the robot's centre comes within `distance` of the footprint of object `object`
    /// (index into the world's objects; distance 0 inside it).
    RobotNearObject { object: usize, distance: f64 },
    /// When the robot's centre crosses (or touches) the segment from `from` to `to`, in
    /// either direction: the straight path of one step is intersected with the segment,
    /// so however far the robot moves in a step it cannot pass over unseen.
    RobotCrossesLine { from: Vec2, to: Vec2 },
}

/// Property changes applied at once by a `Set` action; `None` leaves a property alone.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjectChanges {
    pub label: Option<String>,
    pub z: Option<(f64, f64)>,
    pub shape: Option<Shape>,
    pub color: Option<[u8; 3]>,
    /// Merged into the attributes; an empty value removes the key.
    pub attributes: BTreeMap<String, String>,
    /// `Some(None)` detaches the object from the one it was part of.
    pub part_of: Option<Option<usize>>,
    pub solid: Option<bool>,
    /// `Some(None)` removes the sign.
    pub sign: Option<Option<Sign>>,
}

/// What an event does to an object.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Turns the object about its own origin (a door about its hinge) to `to_yaw`
    /// radians at `speed` rad/s.
    Rotate { object: usize, to_yaw: f64, speed: f64 },
    /// Slides the object's origin in a straight line to `to` at `speed` m/s.
    Move { object: usize, to: Vec2, speed: f64 },
    /// Changes properties at once.
    Set { object: usize, changes: ObjectChanges },
    /// Makes the object visible (and collidable if solid).
    Show { object: usize },
    /// Removes the object from view and from collision.
    Hide { object: usize },
}

impl Action {
    pub fn object(&self) -> usize {
        match self {
            Action::Rotate { object, .. }
            | Action::Move { object, .. }
            | Action::Set { object, .. }
            | Action::Show { object }
            | Action::Hide { object } => *object,
        }
    }
}

/// An action with its delay after the event fires.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledAction {
    pub delay: f64,
    pub action: Action,
}

/// A named trigger with the actions it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub name: String,
    pub trigger: Trigger,
    /// Seconds between the trigger and the actions (added to each action's own delay).
    pub delay: f64,
    pub actions: Vec<ScheduledAction>,
}

/// A record of an event firing.
#[derive(Debug, Clone, PartialEq)]
pub struct FiredEvent {
    pub event: usize,
    pub name: String,
    /// Simulated time the trigger condition held (the time itself for time triggers).
    pub time: f64,
}

/// An action waiting for its due time.
#[derive(Debug, Clone, PartialEq)]
pub struct PendingAction {
    pub due: f64,
    /// Order of scheduling, to keep equal due times in file order.
    pub order: u64,
    pub action: Action,
}

/// The events of a world, which have fired, and the actions not yet due.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EventQueue {
    events: Vec<Event>,
    fired_at: Vec<Option<f64>>,
    pending: Vec<PendingAction>,
    next_order: u64,
}

impl EventQueue {
    pub fn new(events: Vec<Event>) -> Self {
        let fired_at = vec![None; events.len()];
        Self { events, fired_at, pending: Vec::new(), next_order: 0 }
    }

    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// When event `i` fired, if it has.
    pub fn fired_at(&self, i: usize) -> Option<f64> {
        self.fired_at.get(i).copied().flatten()
    }

    pub fn pending(&self) -> &[PendingAction] {
        &self.pending
    }

    /// Fires the time triggers due by `now`.
    pub fn poll_time(&mut self, now: f64) -> Vec<FiredEvent> {
        let due: Vec<(usize, f64)> = self
            .events
            .iter()
            .enumerate()
            .filter(|(i, _)| self.fired_at[*i].is_none())
            .filter_map(|(i, e)| match e.trigger {
                Trigger::AtTime { time } if time <= now + TIME_EPSILON => Some((i, time)),
                _ => None,
            })
            .collect();
        due.into_iter().map(|(i, time)| self.fire(i, time)).collect()
    }

    /// Fires the distance triggers that hold for a robot centred at `robot` at time `now`,
    /// with objects in their state at `now` (line triggers need the step: see
    /// [`EventQueue::poll_robot`]).
    pub fn poll_distance(&mut self, now: f64, robot: Vec2, objects: &[Object]) -> Vec<FiredEvent> {
        self.poll_robot(now, robot, robot, objects)
    }

    /// Fires the robot triggers of a step in which the robot's centre moved in a straight
    /// line from `previous` to `robot`, ending at time `now`: distance triggers that hold
    /// at the end (objects in their state at `now`) and line triggers the step met.
    pub fn poll_robot(
        &mut self,
        now: f64,
        previous: Vec2,
        robot: Vec2,
        objects: &[Object],
    ) -> Vec<FiredEvent> {
        let due: Vec<usize> = self
            .events
            .iter()
            .enumerate()
            .filter(|(i, _)| self.fired_at[*i].is_none())
            .filter(|(_, e)| match e.trigger {
                Trigger::AtTime { .. } => false,
                Trigger::RobotNearPoint { point, distance } => robot.distance(point) <= distance,
                Trigger::RobotNearObject { object, distance } => objects
                    .get(object)
                    .is_some_and(|o| o.placed().signed_distance(robot).max(0.0) <= distance),
                Trigger::RobotCrossesLine { from, to } => {
                    step_meets_segment(previous, robot, from, to)
                }
            })
            .map(|(i, _)| i)
            .collect();
        due.into_iter().map(|i| self.fire(i, now)).collect()
    }

    fn fire(&mut self, i: usize, time: f64) -> FiredEvent {
        self.fired_at[i] = Some(time);
        let event = &self.events[i];
        for a in &event.actions {
            self.pending.push(PendingAction {
                due: time + event.delay + a.delay,
                order: self.next_order,
                action: a.action.clone(),
            });
            self.next_order += 1;
        }
        tracing::debug!(event = %event.name, time, "event fired");
        FiredEvent { event: i, name: event.name.clone(), time }
    }

    /// Removes and returns the actions due by `now`, earliest first.
    pub fn take_due(&mut self, now: f64) -> Vec<PendingAction> {
        let (mut due, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending)
            .into_iter()
            .partition(|p| p.due <= now + TIME_EPSILON);
        self.pending = rest;
        due.sort_by(|a, b| a.due.total_cmp(&b.due).then(a.order.cmp(&b.order)));
        due
    }
}
