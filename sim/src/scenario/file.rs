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

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeFile {
    Box { size: [f64; 2] },
    Cylinder { radius: f64 },
    Polygon { vertices: Vec<[f64; 2]> },
    Door { width: f64, thickness: f64 },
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

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum TriggerFile {
    Time { at: f64 },
    RobotNear { point: [f64; 2], distance: f64 },
    RobotNearObject { object: String, distance: f64 },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActionFile {
    Rotate {
        object: String,
        to_yaw_deg: f64,
        speed_deg_s: f64,
        #[serde(default)]
        delay_s: f64,
    },
    Move {
        object: String,
        to: Option<[f64; 2]>,
        by: Option<[f64; 2]>,
        speed: f64,
        #[serde(default)]
        delay_s: f64,
    },
    Set {
        object: String,
        label: Option<String>,
        z: Option<[f64; 2]>,
        shape: Option<ShapeFile>,
        color: Option<[u8; 3]>,
        #[serde(default)]
        attributes: BTreeMap<String, toml::Value>,
        part_of: Option<String>,
        solid: Option<bool>,
        sign: Option<SignFile>,
        #[serde(default)]
        remove_sign: bool,
        #[serde(default)]
        delay_s: f64,
    },
    Show {
        object: String,
        #[serde(default)]
        delay_s: f64,
    },
    Hide {
        object: String,
        #[serde(default)]
        delay_s: f64,
    },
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
