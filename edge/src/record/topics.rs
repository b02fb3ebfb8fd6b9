//! The recording's channel names: the ROS 2 camera topics of the ROS 2 issue's defaults,
//! the standard `/tf`, `/tf_static`, `/cmd_vel`, LaC's outputs under `/lac/` and the
//! simulator's ground truth under `/sim/`.

pub const COLOR: &str = "/camera/color/image_raw/compressed";
pub const DEPTH: &str = "/camera/aligned_depth_to_color/image_raw";
pub const CAMERA_INFO: &str = "/camera/color/camera_info";
pub const TF: &str = "/tf";
pub const TF_STATIC: &str = "/tf_static";
pub const GOAL: &str = "/goal_pose";
pub const CMD_VEL: &str = "/cmd_vel";
pub const COSTMAP: &str = "/lac/costmap";
pub const LAYER_HAZARD: &str = "/lac/layers/hazard";
pub const LAYER_OBSTACLE: &str = "/lac/layers/obstacle";
pub const HAZARDS: &str = "/lac/hazards";
pub const PATH: &str = "/lac/path";
pub const KEYFRAME: &str = "/lac/keyframe/compressed";
pub const HAZARD_REPORTS: &str = "/lac/hazard_reports";
pub const STATUS: &str = "/lac/status";
pub const EDGE_INPUT: &str = "/lac/edge_input";
/// The edge's active-hazards message as the robot received it (JSON text).
pub const ACTIVE_HAZARDS: &str = "/lac/active_hazards";
/// The simulator's true robot pose.
pub const SIM_GROUND_TRUTH: &str = "/sim/ground_truth";
/// The simulator's run events (collisions, hazard zones, scenario events, the end), JSON.
pub const SIM_EVENTS: &str = "/sim/events";

/// Name of the metadata record that opens every LaC recording (right after the header).
pub const RECORDING_METADATA: &str = "lac_recording";
/// Name of the metadata record written when the recording is finished (counts, drops).
pub const RECORDING_END_METADATA: &str = "lac_recording_end";
/// Attachment holding the run's `EdgeConfig` as JSON.
pub const CONFIG_ATTACHMENT: &str = "edge_config.json";
/// Attachment holding the map the run started from (`MapSnapshot::to_bytes`).
pub const INITIAL_MAP_ATTACHMENT: &str = "initial_map.lacmap";
