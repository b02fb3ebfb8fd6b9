//! Readers for recorded RGB-D runs that the edge can replay offline: each yields colour,
//! depth and pose frames in time order, decoded lazily one frame at a time.

pub mod answers;
pub mod camera_pose;
pub mod driver;
pub mod lac_mcap;
pub mod outputs;
pub mod report_log;
pub mod reports;
pub mod rosbag2;
pub mod tum;
pub mod tum_frames;

pub use crate::core::replay_input::{ReplayInput, ReplaySetup};
