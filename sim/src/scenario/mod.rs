//! Scenarios: loading and validating scenario TOML files (format in docs/scenarios.md)
//! into a world, the robot configuration and the routes a run follows; the paper's three
//! scenarios are built in.

mod build;
pub mod file;
mod floor_plan;
mod zone;

pub use build::{MAX_OBJECTS, MAX_POLYGON_VERTICES, MAX_SIGN_CHARS};
pub use floor_plan::FloorPlan;
pub use zone::{DEFAULT_WARNING_MIN_PIXELS, HazardZone};

use crate::geom::{PlanarPose, Pose2, Vec2};
use crate::robot::RobotConfig;
use crate::world::World;
use std::path::Path;

/// Largest scenario file accepted, in bytes.
pub const MAX_SCENARIO_BYTES: u64 = 4 << 20;

/// The paper's scenarios, shipped in `sim/scenarios/` and compiled in: (name, TOML).
pub const BUILTIN: [(&str, &str); 3] = [
    ("danger_sign", include_str!("../../scenarios/danger_sign.toml")),
    ("dynamic_door", include_str!("../../scenarios/dynamic_door.toml")),
    ("seated_chair", include_str!("../../scenarios/seated_chair.toml")),
];

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("scenario {path} is {size} bytes, more than the {MAX_SCENARIO_BYTES} accepted")]
    TooLarge { path: String, size: u64 },
    #[error("scenario {origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("scenario {origin}: {field}: {reason}")]
    Invalid { origin: String, field: String, reason: String },
    #[error("no built-in scenario named {0:?} (known: danger_sign, dynamic_door, seated_chair)")]
    UnknownBuiltin(String),
}

impl ScenarioError {
    /// The field a validation error is about (`objects[2] (door).shape.width`), if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// One way through a scenario: where the robot starts, where it must get to, how close
/// and how fast.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub name: String,
    pub start: Pose2,
    pub goal: Vec2,
    /// The goal is reached when the robot's centre is within this distance (metres).
    pub goal_tolerance: f64,
    /// A run fails if the goal is not reached within this simulated time (seconds).
    pub time_limit_s: f64,
}

impl Route {
    pub fn is_reached(&self, robot: Vec2) -> bool {
        robot.distance(self.goal) <= self.goal_tolerance
    }

    /// Straight-line distance from start to goal.
    pub fn length(&self) -> f64 {
        self.start.position().distance(self.goal)
    }

    /// Where a robot driving straight from start to goal at `speed` m/s is at time `t`
    /// (heading to the goal, stopping there). A reference path for previews and checks.
    pub fn straight_line_pose(&self, t: f64, speed: f64) -> Pose2 {
        let start = self.start.position();
        let span = self.goal - start;
        let length = span.norm();
        if length == 0.0 {
            return self.start;
        }
        let s = (speed * t.max(0.0)).min(length);
        let p = start + span * (s / length);
        Pose2::new(p.x, p.y, span.y.atan2(span.x))
    }
}

/// A loaded scenario: the world at time 0, the robot and the routes.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// The world at time 0; clone it for each run.
    pub world: World,
    pub routes: Vec<Route>,
    pub robot: RobotConfig,
    /// Regions a run must keep out of (after their warning is seen).
    pub hazard_zones: Vec<HazardZone>,
    /// The floor plan the edge is given (`[prior_map] walls = true`), if any.
    pub floor_plan: Option<FloorPlan>,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let shown = path.display().to_string();
        let io = |source| ScenarioError::Io { path: shown.clone(), source };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_SCENARIO_BYTES {
            return Err(ScenarioError::TooLarge { path: shown, size });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::from_toml(&text, &shown)
    }

    /// Parses and validates scenario TOML; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        if text.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(ScenarioError::TooLarge {
                path: origin.to_string(),
                size: text.len() as u64,
            });
        }
        let file: file::ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        build::build(file, origin)
    }

    /// One of the paper's scenarios by name (`danger_sign`, `dynamic_door`, `seated_chair`).
    pub fn builtin(name: &str) -> Result<Scenario, ScenarioError> {
        let (n, text) = BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| ScenarioError::UnknownBuiltin(name.to_string()))?;
        Self::from_toml(text, &format!("sim/scenarios/{n}.toml"))
    }

    /// A scenario file path, or a built-in name when no such file exists.
    pub fn load_or_builtin(spec: &str) -> Result<Scenario, ScenarioError> {
        let path = Path::new(spec);
        if path.exists() || spec.ends_with(".toml") {
            Self::load(path)
        } else {
            Self::builtin(spec)
        }
    }

    pub fn route(&self, name: &str) -> Option<&Route> {
        self.routes.iter().find(|r| r.name == name)
    }
}
