//! One world object: a footprint extruded between two heights, with colour, semantic
//! label, attributes, optional sign text, and the motions events give it over time.

use super::shape::{PlacedShape, Shape};
use crate::geom::{Pose2, Vec2};
use std::collections::BTreeMap;

/// Which faces of a rectangular object carry the sign text. The front face is the one
/// whose outward normal is the object's local +x axis (the direction `yaw` points).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignFaces {
    Front,
    Back,
    Both,
}

/// Text printed on the faces of a rectangular object.
#[derive(Debug, Clone, PartialEq)]
pub struct Sign {
    /// Text; `\n` forces a line break, long text is word-wrapped to fit the face.
    pub text: String,
    pub text_color: [u8; 3],
    /// Colour of the text panel; the object's colour when `None`.
    pub background: Option<[u8; 3]>,
    pub faces: SignFaces,
    /// Height range (metres above the floor) the text panel spans; the whole face when `None`.
    pub band: Option<(f64, f64)>,
}

/// A rotation of an object about its own origin at constant angular speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationMotion {
    pub start_time: f64,
    pub from_yaw: f64,
    pub to_yaw: f64,
    /// Radians per second, positive.
    pub speed: f64,
}

impl RotationMotion {
    /// Yaw at time `t` (closed form).
    pub fn yaw_at(&self, t: f64) -> f64 {
        let span = self.to_yaw - self.from_yaw;
        let travelled = (self.speed * (t - self.start_time).max(0.0)).min(span.abs());
        self.from_yaw + span.signum() * travelled
    }

    pub fn finished_at(&self) -> f64 {
        self.start_time + (self.to_yaw - self.from_yaw).abs() / self.speed
    }
}

/// A straight-line translation of an object at constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TranslationMotion {
    pub start_time: f64,
    pub from: Vec2,
    pub to: Vec2,
    /// Metres per second, positive.
    pub speed: f64,
}

impl TranslationMotion {
    /// Position at time `t` (closed form).
    pub fn position_at(&self, t: f64) -> Vec2 {
        let span = self.to - self.from;
        let length = span.norm();
        if length == 0.0 {
            return self.to;
        }
        let travelled = (self.speed * (t - self.start_time).max(0.0)).min(length);
        self.from + span * (travelled / length)
    }

    pub fn finished_at(&self) -> f64 {
        self.start_time + (self.to - self.from).norm() / self.speed
    }
}

/// A world object in its current state.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Unique name in the scenario (what events refer to).
    pub name: String,
    /// Semantic label, as a person would name it ("closed door", "danger sign").
    pub label: String,
    pub shape: Shape,
    /// Position of the object frame's origin in the world.
    pub position: Vec2,
    /// Heading of the object frame (radians).
    pub yaw: f64,
    /// Bottom and top heights above the floor (metres).
    pub z_min: f64,
    pub z_max: f64,
    pub color: [u8; 3],
    /// Free key/values reported with the object in frame annotations.
    pub attributes: BTreeMap<String, String>,
    pub sign: Option<Sign>,
    /// Invisible objects are neither rendered nor collided with.
    pub visible: bool,
    /// Non-solid objects (floor markings, spills) are rendered but never collided with.
    pub solid: bool,
    /// Index of the object this one is part of: its pixels take that object's instance
    /// id and label (e.g. a seated person is part of "chair with a seated person").
    pub part_of: Option<usize>,
    pub rotation: Option<RotationMotion>,
    pub translation: Option<TranslationMotion>,
}

impl Object {
    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.position.x, self.position.y, self.yaw)
    }

    pub fn placed(&self) -> PlacedShape {
        self.shape.place(self.pose())
    }

    /// Puts the object where its motions have it at time `t` (closed form; a finished
    /// motion keeps the object at its end).
    pub fn update_motion(&mut self, t: f64) {
        if let Some(r) = self.rotation {
            self.yaw = r.yaw_at(t);
        }
        if let Some(m) = self.translation {
            self.position = m.position_at(t);
        }
    }

    /// True while a rotation or translation is in progress at time `t`.
    pub fn is_moving(&self, t: f64) -> bool {
        self.rotation.is_some_and(|r| t < r.finished_at())
            || self.translation.is_some_and(|m| t < m.finished_at())
    }
}
