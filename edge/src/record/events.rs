//! What the frame loop hands the recorder's writer thread, and how the recorder is
//! configured: the types both sides of the queue share.

use std::collections::BTreeMap;

use lac_shared::{CostMapMsg, EdgeStatus, Pose2, VelocityCommand};
use serde::{Deserialize, Serialize};

use super::map_sample::MapSample;
use crate::core::replay_input::ReplayInput;
use crate::core::{EdgeConfig, FrameOutput};
use crate::map::{MapSnapshot, PriorMapFiles};

/// What to do when the writer falls behind and the queue is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backpressure {
    /// Drop the event and count it; the loop never waits (robots, `serve`).
    #[default]
    Drop,
    /// Wait for room (virtual-time runs, where a complete recording matters more).
    Block,
}

/// How the recorder behaves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecorderConfig {
    /// Events the queue holds before [`Backpressure`] applies.
    pub queue_capacity: usize,
    pub backpressure: Backpressure,
    /// Map channels (cost map, layers, hazard markers, status) at most this often, in
    /// robot seconds; 0 writes them every frame.
    pub map_period_s: f64,
    /// JPEG quality of the colour channel when frames arrive as raw RGB.
    pub jpeg_quality: u8,
    /// zstd level of the chunks.
    pub zstd_level: u32,
    /// Uncompressed bytes per chunk.
    pub chunk_size: u64,
}

impl Default for RecorderConfig {
    fn default() -> Self {
        Self {
            queue_capacity: 64,
            backpressure: Backpressure::Drop,
            map_period_s: 1.0,
            jpeg_quality: 85,
            zstd_level: 1,
            chunk_size: 4 << 20,
        }
    }
}

/// How the recorded run was set up.
#[derive(Debug, Clone)]
pub struct RecordSetup {
    pub config: EdgeConfig,
    /// The map the core started from, when it did not start empty at its first frame.
    pub initial_map: Option<MapSnapshot>,
    /// The files of the static prior map the config names, carried so a replay has them.
    pub prior_map: Option<PriorMapFiles>,
}

/// How a recording of the robot's side of a run is set up, when no edge core runs in the
/// recording process (e.g. `lac-sim serve`): no edge config or initial map is attached, so
/// a replay uses the configuration it is given.
#[derive(Debug, Clone, Default)]
pub struct RobotSideSetup {
    pub robot_id: String,
    /// Written to the `lac_recording` metadata as `recorded_by`.
    pub recorded_by: String,
    /// Further `lac_recording` metadata entries (e.g. scenario and route).
    pub metadata: BTreeMap<String, String>,
}

/// An event for the writer thread.
#[derive(Debug)]
pub enum RecordEvent {
    /// An input the core received (written to `/lac/edge_input` and, for frames, to the
    /// camera and transform channels).
    Input(ReplayInput),
    /// What the core returned for the frame at `t`.
    Output { t: f64, output: Box<FrameOutput> },
    /// The map at the map cadence.
    Map(Box<MapSample>),
    /// The core's status.
    Status { t: f64, status: Box<EdgeStatus> },
    /// A velocity command the robot received, at its receive time (`/cmd_vel`).
    Command { t: f64, cmd: VelocityCommand },
    /// A cost map the robot received from an edge, at its receive time (`/lac/costmap`).
    ObservedCostmap { t: f64, map: Box<CostMapMsg> },
    /// A planar pose in the map frame on `topic` (`geometry_msgs/PoseStamped`).
    Pose { topic: &'static str, t: f64, pose: Pose2 },
    /// JSON text on `topic` (`std_msgs/String`).
    Json { topic: &'static str, t: f64, value: serde_json::Value },
}

impl RecordEvent {
    pub(crate) fn kind(&self) -> &'static str {
        match self {
            Self::Input(ReplayInput::Frame { .. }) => "input_frame",
            Self::Input(_) => "input_other",
            Self::Output { .. } => "output",
            Self::Map(_) => "map",
            Self::Status { .. } => "status",
            Self::Command { .. } => "command",
            Self::ObservedCostmap { .. } => "observed_costmap",
            Self::Pose { .. } => "pose",
            Self::Json { .. } => "json",
        }
    }
}
