//! The deterministic world of `lac-sim serve`: one route of a scenario stepped at the
//! physics rate with the latest velocity command, a command watchdog, events, collision
//! stop, goal and time-limit bookkeeping. No clocks, threads or I/O: callers pass time.

use serde::Serialize;

use crate::collision::first_contact;
use crate::experiment::runner::CollisionInfo;
use crate::robot::{Robot, VelocityCommand};
use crate::scenario::{Route, Scenario};
use crate::world::World;

/// Tolerance on simulated-time comparisons (seconds).
const TIME_EPS: f64 = 1e-9;

/// How the core steps and when it stops obeying a silent commander.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreSettings {
    /// Physics step, simulated seconds.
    pub physics_dt_s: f64,
    /// A command older than this (simulated seconds) no longer drives the robot.
    pub cmd_timeout_s: f64,
}

impl Default for CoreSettings {
    fn default() -> Self {
        Self { physics_dt_s: 0.02, cmd_timeout_s: 0.5 }
    }
}

/// Why the core cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    #[error("scenario {scenario} has no route {route}")]
    NoRoute { scenario: String, route: usize },
    #[error("{field} must be a positive finite number, got {value}")]
    BadSetting { field: &'static str, value: f64 },
}

/// A fired event as shown in the status.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventRecord {
    pub name: String,
    pub time_s: f64,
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

/// What the core's state looks like at one instant (the simulated part of `/status`).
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
    /// The robot hit something and no longer moves.
    pub halted: bool,
    pub goal: GoalRecord,
    pub goal_reached: bool,
    pub goal_time_s: Option<f64>,
    pub timed_out: bool,
    pub time_limit_s: f64,
    /// Goal reached, collision or time limit passed.
    pub finished: bool,
    pub events: Vec<EventRecord>,
}

/// The simulated world, robot and run bookkeeping of one served route.
#[derive(Debug, Clone)]
pub struct ServeCore {
    route: Route,
    world: World,
    robot: Robot,
    settings: CoreSettings,
    time_s: f64,
    /// The latest command and the simulated time it arrived.
    command: Option<(VelocityCommand, f64)>,
    collisions: Vec<CollisionInfo>,
    halted: bool,
    /// Distance driven before a halt reset the robot's odometer with its velocity.
    odometer_before_halt_m: f64,
    goal_time_s: Option<f64>,
    timed_out: bool,
}

impl ServeCore {
    /// The robot at the start of route `route`, at rest, at time 0.
    pub fn new(
        scenario: &Scenario,
        route: usize,
        settings: CoreSettings,
    ) -> Result<Self, CoreError> {
        for (field, value) in
            [("physics_dt_s", settings.physics_dt_s), ("cmd_timeout_s", settings.cmd_timeout_s)]
        {
            if !(value.is_finite() && value > 0.0) {
                return Err(CoreError::BadSetting { field, value });
            }
        }
        let route = scenario
            .routes
            .get(route)
            .ok_or_else(|| CoreError::NoRoute { scenario: scenario.name.clone(), route })?
            .clone();
        Ok(Self {
            robot: Robot::new(scenario.robot, route.start),
            world: scenario.world.clone(),
            route,
            settings,
            time_s: 0.0,
            command: None,
            collisions: Vec::new(),
            halted: false,
            odometer_before_halt_m: 0.0,
            goal_time_s: None,
            timed_out: false,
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

    pub fn settings(&self) -> CoreSettings {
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

    /// The command that drives the robot now: the latest one through the robot's clamp,
    /// or zero when halted or when the latest is `cmd_timeout_s` old or older.
    pub fn effective_command(&self) -> VelocityCommand {
        if self.halted {
            return VelocityCommand::default();
        }
        match self.command {
            Some((cmd, at)) if self.time_s - at < self.settings.cmd_timeout_s - TIME_EPS => {
                self.robot.clamp_command(cmd)
            }
            _ => VelocityCommand::default(),
        }
    }

    /// One physics step: drive, move the world (events), then check contact, goal and
    /// time limit at the new time.
    pub fn step(&mut self) {
        let dt = self.settings.physics_dt_s;
        if !self.halted {
            let cmd = self.effective_command();
            self.robot.step(cmd, dt);
        }
        self.time_s += dt;
        self.world.step(dt, self.robot.pose());
        let robot = *self.robot.config();
        let pos = self.robot.pose().position();
        if !self.halted
            && let Some(contact) = first_contact(&self.world, pos, robot.radius, robot.height)
        {
            self.collisions.push(CollisionInfo {
                object: contact.name,
                label: contact.label,
                time_s: self.time_s,
                x: pos.x,
                y: pos.y,
            });
            self.halted = true;
            self.odometer_before_halt_m += self.robot.odometer();
            let pose = self.robot.pose();
            self.robot.reset(pose);
        }
        if self.goal_time_s.is_none() && !self.halted && self.route.is_reached(pos) {
            self.goal_time_s = Some(self.time_s);
        }
        if self.goal_time_s.is_none()
            && !self.timed_out
            && self.time_s > self.route.time_limit_s + TIME_EPS
        {
            self.timed_out = true;
        }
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

    pub fn halted(&self) -> bool {
        self.halted
    }

    pub fn goal_time(&self) -> Option<f64> {
        self.goal_time_s
    }

    pub fn timed_out(&self) -> bool {
        self.timed_out
    }

    /// Goal reached, collision, or time limit passed.
    pub fn finished(&self) -> bool {
        self.halted || self.goal_time_s.is_some() || self.timed_out
    }

    pub fn snapshot(&self) -> CoreSnapshot {
        let pose = self.robot.pose();
        let effective = self.effective_command();
        CoreSnapshot {
            sim_time_s: self.time_s,
            pose: PoseRecord { x: pose.x, y: pose.y, yaw: pose.yaw },
            velocity: self.robot.velocity().into(),
            effective_command: effective.into(),
            odometer_m: self.odometer_before_halt_m + self.robot.odometer(),
            last_cmd_age_s: self.command_age(),
            watchdog_stopped: !self.halted
                && self
                    .command_age()
                    .is_none_or(|age| age >= self.settings.cmd_timeout_s - TIME_EPS),
            collisions: self.collisions.clone(),
            halted: self.halted,
            goal: GoalRecord {
                x: self.route.goal.x,
                y: self.route.goal.y,
                tolerance_m: self.route.goal_tolerance,
            },
            goal_reached: self.goal_time_s.is_some(),
            goal_time_s: self.goal_time_s,
            timed_out: self.timed_out,
            time_limit_s: self.route.time_limit_s,
            finished: self.finished(),
            events: self
                .world
                .fired_events()
                .iter()
                .map(|e| EventRecord { name: e.name.clone(), time_s: e.time })
                .collect(),
        }
    }
}
