//! The 2.5-D world: walls and objects extruded from floor footprints, their current
//! state, and the event queue that changes them as simulated time advances.

pub mod crossing;
pub mod events;
pub mod object;
pub mod shape;

pub use object::{Object, RotationMotion, Sign, SignFaces, TranslationMotion};
pub use shape::{Obb, PlacedShape, Shape};

use crate::geom::{PlanarPose, Pose2, Vec2};
use events::{Action, EventQueue, FiredEvent, PendingAction};

/// Colours of the parts of the scene that are not objects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Appearance {
    pub floor_color: [u8; 3],
    /// Second colour of the floor's checker tiles.
    pub floor_tile_color: [u8; 3],
    /// Edge of one floor tile (metres); 0 disables the tiles.
    pub floor_tile_size: f64,
    /// Colour of rays that hit nothing.
    pub sky_color: [u8; 3],
}

impl Default for Appearance {
    fn default() -> Self {
        Self {
            floor_color: [168, 166, 160],
            floor_tile_color: [152, 150, 145],
            floor_tile_size: 0.5,
            sky_color: [205, 215, 228],
        }
    }
}

/// The simulated world at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    time: f64,
    objects: Vec<Object>,
    events: EventQueue,
    appearance: Appearance,
    bounds: (Vec2, Vec2),
    log: Vec<FiredEvent>,
    /// Where the robot's centre was at the end of the last step (or where it was placed),
    /// the start of the next step's path for line triggers.
    robot_at: Option<Vec2>,
}

impl World {
    /// A world at time 0. `bounds` is the floor area of interest (min, max); objects'
    /// `part_of` and event object indices must refer to `objects` (the scenario loader
    /// checks this).
    pub fn new(
        objects: Vec<Object>,
        events: EventQueue,
        appearance: Appearance,
        bounds: (Vec2, Vec2),
    ) -> Self {
        Self { time: 0.0, objects, events, appearance, bounds, log: Vec::new(), robot_at: None }
    }

    /// Puts the robot's centre at `at` without moving it there: the next step's path for
    /// line triggers starts here (a robot placed at a route's start, or moved by hand).
    /// Before the first step or placement, the first step's path is its end point alone.
    pub fn place_robot(&mut self, at: Vec2) {
        self.robot_at = Some(at);
    }

    /// Simulated time in seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    pub fn object(&self, index: usize) -> Option<&Object> {
        self.objects.get(index)
    }

    /// Index of the object called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }

    /// The instance id of object `index` in label images (index + 1; 0 is the floor).
    pub fn instance_id(index: usize) -> u16 {
        u16::try_from(index + 1).unwrap_or(u16::MAX)
    }

    /// The object index of an instance id, if it names one.
    pub fn index_of_instance(&self, id: u16) -> Option<usize> {
        let i = usize::from(id).checked_sub(1)?;
        (i < self.objects.len()).then_some(i)
    }

    /// The object that `index` is ultimately part of (itself when it is not part of any).
    pub fn root_of(&self, index: usize) -> usize {
        let mut i = index;
        for _ in 0..self.objects.len() {
            match self.objects[i].part_of {
                Some(p) if p < self.objects.len() && p != i => i = p,
                _ => break,
            }
        }
        i
    }

    pub fn events(&self) -> &EventQueue {
        &self.events
    }

    /// Every event that has fired, in firing order.
    pub fn fired_events(&self) -> &[FiredEvent] {
        &self.log
    }

    pub fn appearance(&self) -> &Appearance {
        &self.appearance
    }

    /// Floor area of interest (min, max corners).
    pub fn bounds(&self) -> (Vec2, Vec2) {
        self.bounds
    }

    /// True while any object is swinging or sliding.
    pub fn is_animating(&self) -> bool {
        self.objects.iter().any(|o| o.is_moving(self.time))
    }

    /// Advances simulated time by `dt` seconds with the robot at `robot` at the end of the
    /// step, having moved in a straight line from where it was at the end of the last
    /// step: fires time triggers due in the step (at their own time), distance triggers
    /// that hold at the end and line triggers the step's path met (at the end of the
    /// step), applies the actions that fall due, and moves objects. Returns the events
    /// fired in this step.
    pub fn step(&mut self, dt: f64, robot: Pose2) -> Vec<FiredEvent> {
        let now = self.time + dt.max(0.0);
        let end = robot.position();
        let previous = self.robot_at.unwrap_or(end);
        self.robot_at = Some(end);
        let mut fired = self.events.poll_time(now);
        self.update_motions(now);
        fired.extend(self.events.poll_robot(now, previous, end, &self.objects));
        for pending in self.events.take_due(now) {
            self.apply(pending);
        }
        self.update_motions(now);
        self.time = now;
        self.log.extend(fired.iter().cloned());
        fired
    }

    /// Steps the world to time `t` in increments of at most `max_dt`, with the robot
    /// standing at `robot` throughout.
    pub fn advance_to(&mut self, t: f64, robot: Pose2, max_dt: f64) -> Vec<FiredEvent> {
        let mut fired = Vec::new();
        let max_dt = if max_dt > 0.0 { max_dt } else { 0.05 };
        while self.time < t {
            let dt = (t - self.time).min(max_dt);
            fired.extend(self.step(dt, robot));
        }
        fired
    }

    fn update_motions(&mut self, t: f64) {
        for o in &mut self.objects {
            o.update_motion(t);
        }
    }

    fn apply(&mut self, pending: PendingAction) {
        let at = pending.due;
        let Some(object) = self.objects.get_mut(pending.action.object()) else {
            return;
        };
        object.update_motion(at);
        match pending.action {
            Action::Rotate { to_yaw, speed, .. } => {
                object.rotation =
                    Some(RotationMotion { start_time: at, from_yaw: object.yaw, to_yaw, speed });
            }
            Action::Move { to, speed, .. } => {
                object.translation =
                    Some(TranslationMotion { start_time: at, from: object.position, to, speed });
            }
            Action::Set { changes, .. } => {
                if let Some(label) = changes.label {
                    object.label = label;
                }
                if let Some((lo, hi)) = changes.z {
                    object.z_min = lo;
                    object.z_max = hi;
                }
                if let Some(shape) = changes.shape {
                    object.shape = shape;
                }
                if let Some(color) = changes.color {
                    object.color = color;
                }
                for (k, v) in changes.attributes {
                    if v.is_empty() {
                        object.attributes.remove(&k);
                    } else {
                        object.attributes.insert(k, v);
                    }
                }
                if let Some(part_of) = changes.part_of {
                    object.part_of = part_of;
                }
                if let Some(solid) = changes.solid {
                    object.solid = solid;
                }
                if let Some(sign) = changes.sign {
                    object.sign = sign;
                }
            }
            Action::Show { .. } => object.visible = true,
            Action::Hide { .. } => object.visible = false,
        }
    }
}
