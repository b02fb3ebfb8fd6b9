//! Types every LaC process agrees on: the wire messages exchanged over zenoh, their
//! codecs and size limits, the key expressions, and configuration shared by edge,
//! cloud and simulator. Nothing here performs I/O beyond encoding and decoding.

pub mod cmd;
pub mod codec;
mod compact;
pub mod costmap;
pub mod error;
pub mod frame;
pub mod geometry;
pub mod goal;
pub mod hazards;
pub mod jpeg;
pub mod keyframe;
pub mod keys;
pub mod limits;
pub mod report;
pub mod status;
pub mod zenoh_config;

pub use cmd::VelocityCommand;
pub use codec::{AnyBinary, BinaryMessage, FORMAT_VERSION, JsonMessage, MessageKind};
pub use costmap::CostMapMsg;
pub use error::WireError;
pub use frame::{
    Annotation, ColorEncoding, ColorImage, DepthData, DepthImage, FrameHeader, InstanceLabel,
    LabelImage, RgbdFrame,
};
pub use geometry::{CameraIntrinsics, Pose2, Pose3};
pub use goal::Goal;
pub use hazards::ActiveHazards;
pub use keyframe::KeyframeRequest;
pub use keys::{KeyError, KeySpace, ParsedKey, RobotId, RobotTopic};
pub use limits::Limits;
pub use report::{Hazard, HazardReport, ReportError};
pub use status::{CloudLink, EdgeStatus};
pub use zenoh_config::{ConfigError, ZenohMode, ZenohSettings};
