//! MCAP recordings of edge runs: every core input on `/lac/edge_input` (exact, postcard)
//! for deterministic replay, and what a roboticist wants to look at (camera, depth,
//! transforms, cost map and layers, hazard markers, path, commands, keyframes, reports).
//!
//! The viewable channels use ROS 2 message types with their `.msg` definitions embedded
//! (schema encoding `ros2msg`, message encoding `cdr`), as rosbag2 writes them: Foxglove
//! renders `sensor_msgs`, `nav_msgs`, `tf2_msgs` and `visualization_msgs` with no
//! plug-ins, `ros2 bag` (rosbag2_storage_mcap) and the `rosbags` Python package read the
//! same file, and the edge's ROS 2 shell publishes the same types, so one set of tools
//! serves live robots and recordings. Foxglove's own schemas would be no better viewed
//! and would not open in `ros2 bag`.
//!
//! Map channels (cost map, layers, markers, status) are throttled to
//! [`RecorderConfig::map_period_s`] (1 s of robot time by default).

pub mod error;
pub mod events;
pub mod hook;
pub mod input_codec;
pub mod map_sample;
pub mod recorder;
pub mod ros_messages;
pub mod topics;
pub mod writer;

pub use error::RecordError;
pub use events::{Backpressure, RecordEvent, RecordSetup, RecorderConfig};
pub use hook::{RecordHook, numbered_path};
pub use input_codec::{InputDecodeError, RecordedInput, decode_input, encode_input};
pub use map_sample::MapSample;
pub use recorder::{RecordSummary, Recorder};
