//! The scenario file's TOML schema, exactly as written by users (see docs/scenarios.md).
//! Validation and conversion into a world happen in `build`.

use crate::robot::RobotConfig;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub world: WorldSection,
    pub robot: Option<RobotConfig>,
    #[serde(default)]
    pub walls: Vec<WallFile>,
    #[serde(default)]
    pub objects: Vec<ObjectFile>,
    #[serde(default)]
    pub events: Vec<EventFile>,
    #[serde(default)]
    pub routes: Vec<RouteFile>,
    #[serde(default)]
    pub hazard_zones: Vec<HazardZoneFile>,
    /// `[prior_map]`: the floor plan the edge is given before the run.
    pub prior_map: Option<PriorMapFile>,
}

/// `[prior_map]`: `walls = true` gives the edge a floor plan of the static walls.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PriorMapFile {
    #[serde(default)]
    pub walls: bool,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    pub bounds: Option<BoundsFile>,
    pub floor_color: Option<[u8; 3]>,
    pub floor_tile_color: Option<[u8; 3]>,
    pub floor_tile_size: Option<f64>,
    pub sky_color: Option<[u8; 3]>,
    pub wall_color: Option<[u8; 3]>,
    pub wall_height: Option<f64>,
    pub wall_thickness: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsFile {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallFile {
    pub name: Option<String>,
    pub from: [f64; 2],
    pub to: [f64; 2],
    pub thickness: Option<f64>,
    pub z: Option<[f64; 2]>,
    pub color: Option<[u8; 3]>,
    pub label: Option<String>,
    #[serde(default)]
    pub attributes: BTreeMap<String, toml::Value>,
}

/// A footprint: `type` is "box" (`size`), "cylinder" (`radius`), "polygon" (`vertices`)
/// or "door" (`width`, `thickness`). Kept flat (not a tagged enum) so that parse errors
/// point at the offending key.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeFile {
    #[serde(rename = "type")]
    pub kind: String,
    pub size: Option<[f64; 2]>,
    pub radius: Option<f64>,
    pub vertices: Option<Vec<[f64; 2]>>,
    pub width: Option<f64>,
    pub thickness: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignFile {
    pub text: String,
    pub text_color: Option<[u8; 3]>,
    pub background: Option<[u8; 3]>,
    pub faces: Option<String>,
    pub band: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFile {
    pub name: String,
    pub label: String,
    pub shape: ShapeFile,
    pub position: [f64; 2],
    #[serde(default)]
    pub yaw_deg: f64,
    pub z: [f64; 2],
    pub color: [u8; 3],
    #[serde(default)]
    pub attributes: BTreeMap<String, toml::Value>,
    pub sign: Option<SignFile>,
    pub visible: Option<bool>,
    pub solid: Option<bool>,
    pub part_of: Option<String>,
}

/// A trigger: `type` is "time" (`at`), "robot_near" (`point`, `distance`),
/// "robot_near_object" (`object`, `distance`) or "robot_crosses" (`from`, `to`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriggerFile {
    #[serde(rename = "type")]
    pub kind: String,
    pub at: Option<f64>,
    pub point: Option<[f64; 2]>,
    pub object: Option<String>,
    pub distance: Option<f64>,
    pub from: Option<[f64; 2]>,
    pub to: Option<[f64; 2]>,
}

/// An action: `type` is "rotate", "move", "set", "show" or "hide"; which of the other
/// keys apply depends on it (see docs/scenarios.md).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionFile {
    #[serde(rename = "type")]
    pub kind: String,
    pub object: String,
    #[serde(default)]
    pub delay_s: f64,
    // rotate
    pub to_yaw_deg: Option<f64>,
    pub speed_deg_s: Option<f64>,
    // move
    pub to: Option<[f64; 2]>,
    pub by: Option<[f64; 2]>,
    pub speed: Option<f64>,
    // set
    pub label: Option<String>,
    pub z: Option<[f64; 2]>,
    pub shape: Option<ShapeFile>,
    pub color: Option<[u8; 3]>,
    pub attributes: Option<BTreeMap<String, toml::Value>>,
    pub part_of: Option<String>,
    pub solid: Option<bool>,
    pub sign: Option<SignFile>,
    pub remove_sign: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventFile {
    pub name: String,
    pub trigger: TriggerFile,
    #[serde(default)]
    pub delay_s: f64,
    pub actions: Vec<ActionFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartFile {
    pub position: [f64; 2],
    #[serde(default)]
    pub yaw_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteFile {
    pub name: String,
    pub start: StartFile,
    pub goal: [f64; 2],
    pub goal_tolerance: Option<f64>,
    pub time_limit_s: f64,
}

/// A hazard zone: the footprint of non-solid object `object`; with `warning`, entering
/// counts once that object has shown `warning_min_pixels` pixels in a camera frame.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HazardZoneFile {
    pub name: String,
    pub object: String,
    pub warning: Option<String>,
    pub warning_min_pixels: Option<u32>,
}
