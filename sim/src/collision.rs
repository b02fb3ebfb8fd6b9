//! Collision and clearance between the robot's circular footprint and the world: an
//! object collides when it is visible, solid, overlaps the robot's height range and its
//! footprint comes closer to the robot's centre than the robot's radius.

use crate::geom::Vec2;
use crate::world::{Object, World};

/// One object touching or overlapping the robot's footprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Object index in the world.
    pub object: usize,
    pub name: String,
    /// Label of the object's instance (the object it is part of, if any).
    pub label: String,
    /// How far the footprint reaches into the object (metres, >= 0).
    pub penetration: f64,
}

/// Whether `object` can collide with a robot whose body spans `0..robot_height`.
pub fn is_obstacle(object: &Object, robot_height: f64) -> bool {
    object.visible && object.solid && object.z_min < robot_height && object.z_max > 0.0
}

/// Distance from a circle of `radius` at `center` to the object's footprint (negative when
/// they overlap).
pub fn clearance_to(object: &Object, center: Vec2, radius: f64) -> f64 {
    object.placed().signed_distance(center) - radius
}

/// All objects a robot of `radius` and `robot_height` at `center` collides with, deepest
/// first.
pub fn contacts(world: &World, center: Vec2, radius: f64, robot_height: f64) -> Vec<Contact> {
    let mut out: Vec<Contact> = world
        .objects()
        .iter()
        .enumerate()
        .filter(|(_, o)| is_obstacle(o, robot_height))
        .filter_map(|(i, o)| {
            let c = clearance_to(o, center, radius);
            (c < 0.0).then(|| Contact {
                object: i,
                name: o.name.clone(),
                label: world.objects()[world.root_of(i)].label.clone(),
                penetration: -c,
            })
        })
        .collect();
    out.sort_by(|a, b| b.penetration.total_cmp(&a.penetration));
    out
}

/// The deepest collision, if any.
pub fn first_contact(
    world: &World,
    center: Vec2,
    radius: f64,
    robot_height: f64,
) -> Option<Contact> {
    contacts(world, center, radius, robot_height).into_iter().next()
}

/// Smallest clearance from the footprint to any obstacle, with the object's index
/// (`None` when the world has no obstacles).
pub fn min_clearance(
    world: &World,
    center: Vec2,
    radius: f64,
    robot_height: f64,
) -> Option<(usize, f64)> {
    world
        .objects()
        .iter()
        .enumerate()
        .filter(|(_, o)| is_obstacle(o, robot_height))
        .map(|(i, o)| (i, clearance_to(o, center, radius)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}
