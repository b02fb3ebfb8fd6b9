//! The one world stepper of the simulator: a robot on one route of a scenario, stepped at
//! the physics rate with the latest velocity command (and an optional command watchdog),
//! the world's events (with clearances recorded), collision and hazard-zone halts, goal
//! and time-limit bookkeeping. No clocks, threads or I/O: callers pass time and the
//! camera frames they render. `experiment`, `serve` and later drivers use it.

mod event_log;
mod outcome;
mod settings;
mod warnings;

pub use event_log::{EventLog, EventRecord};
pub use outcome::{CollisionInfo, HazardZoneEntry, StepOutcome};
pub use settings::{DEFAULT_CMD_TIMEOUT_S, DEFAULT_PHYSICS_DT_S, StepperError, StepperSettings};
pub use warnings::warnings_in_view;

use lac_shared::VelocityCommand;

use crate::collision::{clearance_to, first_contact};
use crate::geom::{PlanarPose, Vec2};
use crate::render::RenderedFrame;
use crate::robot::Robot;
use crate::scenario::{HazardZone, Route, Scenario};
use crate::world::World;

/// Tolerance of the watchdog's and `advance_to`'s time comparisons (seconds).
const TIME_EPS: f64 = 1e-9;

/// The simulated world, robot and run bookkeeping of one route.
#[derive(Debug, Clone)]
pub struct WorldStepper {
    route: Route,
    world: World,
    robot: Robot,
    settings: StepperSettings,
    time_s: f64,
    /// The latest command and the simulated time it arrived.
    command: Option<(VelocityCommand, f64)>,
    collisions: Vec<CollisionInfo>,
    halted: bool,
    /// Distance driven before a halt reset the robot's odometer with its velocity.
    odometer_before_halt_m: f64,
    goal_time_s: Option<f64>,
    timed_out: bool,
    zones: Vec<HazardZone>,
    /// Per zone: when its warning was first seen.
    warned_at: Vec<Option<f64>>,
    zone_entry: Option<HazardZoneEntry>,
    event_log: EventLog,
}

impl WorldStepper {
    /// The robot at the start of route `route`, at rest, at time 0.
    pub fn new(
        scenario: &Scenario,
        route: usize,
        settings: StepperSettings,
    ) -> Result<Self, StepperError> {
        settings.validate()?;
        let route = scenario
            .routes
            .get(route)
            .ok_or_else(|| StepperError::NoRoute { scenario: scenario.name.clone(), route })?
            .clone();
        let mut world = scenario.world.clone();
        let start = route.start.position();
        world.place_robot(start);
        let event_log = EventLog::new(&world, start, scenario.robot.radius);
        Ok(Self {
            robot: Robot::new(scenario.robot, route.start),
            world,
            route,
            settings,
            time_s: 0.0,
            command: None,
            collisions: Vec::new(),
            halted: false,
            odometer_before_halt_m: 0.0,
            goal_time_s: None,
            timed_out: false,
            zones: scenario.hazard_zones.clone(),
            warned_at: vec![None; scenario.hazard_zones.len()],
            zone_entry: None,
            event_log,
        })
    }

    pub fn time(&self) -> f64 {
        self.time_s
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn route(&self) -> &Route {
        &self.route
    }

    pub fn settings(&self) -> StepperSettings {
        self.settings
    }

    /// Takes `cmd` as the latest command, received at simulated time `now`.
    pub fn apply_command(&mut self, cmd: VelocityCommand, now: f64) {
        self.command = Some((cmd, now));
    }

    /// Simulated seconds since the last command arrived.
    pub fn command_age(&self) -> Option<f64> {
        self.command.map(|(_, at)| (self.time_s - at).max(0.0))
    }

    /// No command drives the robot because none came yet or the latest is too old
    /// (never while halted: then the collision stops it).
    pub fn watchdog_stopped(&self) -> bool {
        !self.halted && !self.command_fresh()
    }

    /// The latest command exists and is younger than the timeout (if any).
    fn command_fresh(&self) -> bool {
        match (self.command, self.settings.cmd_timeout_s) {
            (None, _) => false,
            (Some(_), None) => true,
            (Some((_, at)), Some(timeout)) => self.time_s - at < timeout - TIME_EPS,
        }
    }

    /// The command that drives the robot now: the latest one through the robot's clamp,
    /// or zero when halted or when the watchdog stopped it.
    pub fn effective_command(&self) -> VelocityCommand {
        match self.command {
            Some((cmd, _)) if !self.halted && self.command_fresh() => self.robot.clamp_command(cmd),
            _ => VelocityCommand::default(),
        }
    }

    /// Takes a camera frame rendered from the robot at the current time: a hazard zone's
    /// warning counts as seen once a frame shows at least the zone's
    /// `warning_min_pixels` of it (the label image holds only unobstructed pixels).
    pub fn note_camera_view(&mut self, frame: &RenderedFrame) {
        let seen = warnings_in_view(&self.zones, &self.world, frame);
        self.note_warnings_seen(&seen, self.time_s);
    }

    /// Records that the warnings of `zones` (indices in the scenario, as
    /// [`warnings_in_view`] lists them) were seen in a frame stamped `seen_at_s`; zones
    /// already warned of keep their first time, unknown indices are ignored. For drivers
    /// that render on another thread: entering a zone counts from the next step on.
    pub fn note_warnings_seen(&mut self, zones: &[usize], seen_at_s: f64) {
        for &z in zones {
            let (Some(zone), Some(warned)) = (self.zones.get(z), self.warned_at.get_mut(z)) else {
                continue;
            };
            if zone.warning.is_some() && warned.is_none() {
                *warned = Some(seen_at_s);
                tracing::debug!(zone = %zone.name, time = seen_at_s, "hazard zone warning seen");
            }
        }
    }

    /// The scenario's hazard zones, in file order.
    pub fn hazard_zones(&self) -> &[HazardZone] {
        &self.zones
    }

    /// When the warning of hazard zone `zone` (index in the scenario) was first seen.
    pub fn zone_warned_at(&self, zone: usize) -> Option<f64> {
        self.warned_at.get(zone).copied().flatten()
    }

    /// The first zone, in file order, whose footprint (visible, warned of) the robot's
    /// footprint at `pos` overlaps.
    fn zone_entered(&self, pos: Vec2) -> Option<HazardZoneEntry> {
        let radius = self.robot.config().radius;
        self.zones.iter().zip(&self.warned_at).find_map(|(zone, warned)| {
            if zone.warning.is_some() && warned.is_none() {
                return None;
            }
            let object = self.world.object(zone.object).filter(|o| o.visible)?;
            (clearance_to(object, pos, radius) < 0.0).then(|| HazardZoneEntry {
                zone: zone.name.clone(),
                object: object.name.clone(),
                time_s: self.time_s,
                x: pos.x,
                y: pos.y,
                warned_at_s: *warned,
            })
        })
    }

    /// One physics step: drive, move the world (events), then check contact, hazard
    /// zones, goal and time limit at the new time. A contact or entering a hazard zone
    /// halts the robot for good.
    pub fn step(&mut self) -> StepOutcome {
        let dt = self.settings.physics_dt_s;
        if !self.halted {
            let cmd = self.effective_command();
            self.robot.step(cmd, dt);
        }
        self.time_s += dt;
        let events = self.world.step(dt, self.robot.pose());
        let robot = *self.robot.config();
        let pos = self.robot.pose().position();
        self.event_log.observe(&self.world, &events, pos, robot.radius);
        let mut outcome = StepOutcome { events, ..StepOutcome::default() };
        if !self.halted
            && let Some(contact) = first_contact(&self.world, pos, robot.radius, robot.height)
        {
            self.collisions.push(CollisionInfo {
                object: contact.name.clone(),
                label: contact.label.clone(),
                time_s: self.time_s,
                x: pos.x,
                y: pos.y,
            });
            self.halted = true;
            self.odometer_before_halt_m += self.robot.odometer();
            let pose = self.robot.pose();
            self.robot.reset(pose);
            outcome.contact = Some(contact);
        }
        if !self.halted
            && self.zone_entry.is_none()
            && let Some(entry) = self.zone_entered(pos)
        {
            tracing::debug!(zone = %entry.zone, time = entry.time_s, "hazard zone entered");
            self.zone_entry = Some(entry.clone());
            self.halted = true;
            self.odometer_before_halt_m += self.robot.odometer();
            let pose = self.robot.pose();
            self.robot.reset(pose);
            outcome.entered_zone = Some(entry);
        }
        if self.goal_time_s.is_none() && !self.halted && self.route.is_reached(pos) {
            self.goal_time_s = Some(self.time_s);
            outcome.reached_goal = true;
        }
        if self.goal_time_s.is_none() && !self.timed_out && self.time_s > self.route.time_limit_s {
            self.timed_out = true;
        }
        outcome
    }

    /// Steps while a whole physics step fits before simulated time `t`, at most
    /// `max_steps` times; returns the steps taken.
    pub fn advance_to(&mut self, t: f64, max_steps: usize) -> usize {
        let mut n = 0;
        while n < max_steps && self.time_s + self.settings.physics_dt_s <= t + TIME_EPS {
            self.step();
            n += 1;
        }
        n
    }

    pub fn collisions(&self) -> &[CollisionInfo] {
        &self.collisions
    }

    /// Halted by a contact or by entering a hazard zone.
    pub fn halted(&self) -> bool {
        self.halted
    }

    /// The hazard zone the robot entered, which halted it.
    pub fn zone_entry(&self) -> Option<&HazardZoneEntry> {
        self.zone_entry.as_ref()
    }

    /// The events fired so far with the robot's clearances to what they changed.
    pub fn event_records(&self) -> impl Iterator<Item = &EventRecord> {
        self.event_log.records()
    }

    /// Distance driven so far, across a collision halt.
    pub fn odometer(&self) -> f64 {
        self.odometer_before_halt_m + self.robot.odometer()
    }

    pub fn goal_time(&self) -> Option<f64> {
        self.goal_time_s
    }

    /// Simulated time passed the route's time limit before the goal was reached.
    pub fn timed_out(&self) -> bool {
        self.timed_out
    }

    /// Goal reached, collision, hazard zone entered, or time limit passed.
    pub fn finished(&self) -> bool {
        self.halted || self.goal_time_s.is_some() || self.timed_out
    }
}
