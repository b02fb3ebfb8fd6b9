//! The record of a run's events for results: when each fired, where the robot was, and
//! how close the robot's footprint came to the objects the event changes, at the firing
//! and over the run, so that "passed clear of the swing" is told apart from "nothing moved".

use serde::{Deserialize, Serialize};

use crate::collision::clearance_to;
use crate::geom::Vec2;
use crate::world::World;
use crate::world::events::FiredEvent;

/// One fired event with the robot's clearances to the objects it changes (the objects
/// named by its actions). Clearances are from the robot's footprint to the objects'
/// footprints (negative when they overlap), over those objects that are visible; `None`
/// when none is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecord {
    pub name: String,
    /// Simulated time it fired.
    pub time_s: f64,
    /// The robot's centre at the end of the step it fired in.
    pub x: f64,
    pub y: f64,
    /// Names of the objects its actions change.
    pub objects: Vec<String>,
    /// Clearance at the end of the step it fired in, with the actions due then applied.
    pub clearance_m: Option<f64>,
    /// Smallest clearance from the firing to the end of the run.
    pub min_clearance_after_m: Option<f64>,
    /// Smallest clearance over the whole run, before the firing included.
    pub min_clearance_m: Option<f64>,
}

/// Tracks clearances to every event's objects and records events as they fire.
#[derive(Debug, Clone, PartialEq)]
pub struct EventLog {
    /// Per event of the world: the objects its actions change.
    objects: Vec<Vec<usize>>,
    /// Per event: smallest clearance so far.
    run_min: Vec<Option<f64>>,
    /// (event index, record) in firing order.
    records: Vec<(usize, EventRecord)>,
}

fn min_option(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

impl EventLog {
    /// A log of `world`'s events with a robot of `radius` standing at `robot`.
    pub fn new(world: &World, robot: Vec2, radius: f64) -> Self {
        let objects = world
            .events()
            .events()
            .iter()
            .map(|e| {
                let mut v: Vec<usize> = e.actions.iter().map(|a| a.action.object()).collect();
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect::<Vec<_>>();
        let mut log = Self { run_min: vec![None; objects.len()], objects, records: Vec::new() };
        log.observe(world, &[], robot, radius);
        log
    }

    /// Clearance of a robot of `radius` at `robot` to the nearest visible object of event `i`.
    fn clearance(&self, world: &World, i: usize, robot: Vec2, radius: f64) -> Option<f64> {
        self.objects[i]
            .iter()
            .filter_map(|&o| world.object(o))
            .filter(|o| o.visible)
            .map(|o| clearance_to(o, robot, radius))
            .reduce(f64::min)
    }

    /// Takes the world after a step in which `fired` fired, with the robot at `robot`.
    pub fn observe(&mut self, world: &World, fired: &[FiredEvent], robot: Vec2, radius: f64) {
        let now: Vec<Option<f64>> =
            (0..self.objects.len()).map(|i| self.clearance(world, i, robot, radius)).collect();
        for (i, c) in now.iter().enumerate() {
            self.run_min[i] = min_option(self.run_min[i], *c);
        }
        for f in fired {
            let Some(&clearance) = now.get(f.event) else { continue };
            let objects = self.objects[f.event]
                .iter()
                .filter_map(|&o| world.object(o).map(|o| o.name.clone()))
                .collect();
            let record = EventRecord {
                name: f.name.clone(),
                time_s: f.time,
                x: robot.x,
                y: robot.y,
                objects,
                clearance_m: clearance,
                min_clearance_after_m: clearance,
                min_clearance_m: self.run_min[f.event],
            };
            self.records.push((f.event, record));
        }
        for (i, r) in &mut self.records {
            r.min_clearance_after_m = min_option(r.min_clearance_after_m, now[*i]);
            r.min_clearance_m = self.run_min[*i];
        }
    }

    /// The fired events, in firing order.
    pub fn records(&self) -> impl Iterator<Item = &EventRecord> {
        self.records.iter().map(|(_, r)| r)
    }
}
