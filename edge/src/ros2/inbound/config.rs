//! Configuration of the ROS 2 frame assembler: which topics carry colour, depth, camera
//! info and pose, where the pose comes from (TF or odometry), and how long pairs wait.

use lac_shared::Pose3;
use serde::{Deserialize, Serialize};

/// Default colour topic (RealSense ROS 2 wrapper naming).
pub const DEFAULT_COLOR_TOPIC: &str = "/camera/color/image_raw";
/// Default depth topic: depth aligned to the colour image.
pub const DEFAULT_DEPTH_TOPIC: &str = "/camera/aligned_depth_to_color/image_raw";
/// Default camera info topic of the colour camera.
pub const DEFAULT_CAMERA_INFO_TOPIC: &str = "/camera/color/camera_info";
pub const DEFAULT_TF_TOPIC: &str = "/tf";
pub const DEFAULT_TF_STATIC_TOPIC: &str = "/tf_static";
pub const DEFAULT_ODOMETRY_TOPIC: &str = "/odom";

/// Where a frame's pose comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum PoseSource {
    /// Looked up in the TF tree at the colour stamp (interpolated between TF stamps):
    /// `world_frame <- base_frame` is the base pose, `base_frame <- camera` the extrinsics.
    Tf {
        /// `map` or `odom`.
        world_frame: String,
        /// Usually `base_link`.
        base_frame: String,
        /// The camera's optical frame; `None` takes the colour image's `header.frame_id`.
        camera_frame: Option<String>,
    },
    /// The base pose from `nav_msgs/Odometry` (interpolated between messages), with fixed
    /// extrinsics (camera optical frame -> base).
    Odometry { camera_to_base: Pose3 },
}

impl Default for PoseSource {
    fn default() -> Self {
        PoseSource::Tf {
            world_frame: "map".into(),
            base_frame: "base_link".into(),
            camera_frame: None,
        }
    }
}

/// Everything the [`super::FrameAssembler`] needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AssemblerConfig {
    /// Robot id written into every frame header.
    pub robot_id: String,
    /// `sensor_msgs/Image` or `sensor_msgs/CompressedImage` colour topic.
    pub color_topic: String,
    /// `sensor_msgs/Image` depth topic (`16UC1` millimetres or `32FC1` metres).
    pub depth_topic: String,
    pub camera_info_topic: String,
    pub tf_topic: String,
    pub tf_static_topic: String,
    pub odometry_topic: String,
    pub pose: PoseSource,
    /// Colour and depth pair when their stamps differ by at most this (s).
    pub pair_tolerance_s: f64,
    /// Most images waiting for a partner, and most pairs waiting for pose or camera info;
    /// the oldest is dropped (and counted) beyond it.
    pub max_pending: usize,
    /// How much TF / odometry history is kept behind the newest stamp (s).
    pub tf_buffer_s: f64,
    /// Largest image side accepted (pixels).
    pub max_image_side: u32,
}

impl Default for AssemblerConfig {
    fn default() -> Self {
        Self {
            robot_id: "go1".into(),
            color_topic: DEFAULT_COLOR_TOPIC.into(),
            depth_topic: DEFAULT_DEPTH_TOPIC.into(),
            camera_info_topic: DEFAULT_CAMERA_INFO_TOPIC.into(),
            tf_topic: DEFAULT_TF_TOPIC.into(),
            tf_static_topic: DEFAULT_TF_STATIC_TOPIC.into(),
            odometry_topic: DEFAULT_ODOMETRY_TOPIC.into(),
            pose: PoseSource::default(),
            pair_tolerance_s: 0.02,
            max_pending: 16,
            tf_buffer_s: 10.0,
            max_image_side: 8192,
        }
    }
}

impl AssemblerConfig {
    /// Checks the numbers and that topics are set; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.pair_tolerance_s.is_finite() && self.pair_tolerance_s >= 0.0) {
            return Err(format!("pair_tolerance_s: {} must be >= 0", self.pair_tolerance_s));
        }
        if self.max_pending == 0 {
            return Err("max_pending: must be >= 1".into());
        }
        if !(self.tf_buffer_s.is_finite() && self.tf_buffer_s > 0.0) {
            return Err(format!("tf_buffer_s: {} must be > 0", self.tf_buffer_s));
        }
        if self.max_image_side == 0 {
            return Err("max_image_side: must be >= 1".into());
        }
        for (field, topic) in [
            ("color_topic", &self.color_topic),
            ("depth_topic", &self.depth_topic),
            ("camera_info_topic", &self.camera_info_topic),
        ] {
            if topic.is_empty() {
                return Err(format!("{field}: empty"));
            }
        }
        if let PoseSource::Odometry { camera_to_base } = &self.pose {
            camera_to_base.validate("pose.camera_to_base").map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}
