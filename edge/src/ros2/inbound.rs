//! ROS 2 sensor messages assembled into posed RGB-D frames, colour and depth paired by stamp.
//! Used by the live ROS 2 shell and by the rosbag2 replay reader: both hand every message
//! of the configured topics to one [`FrameAssembler`] and get [`lac_shared::RgbdFrame`]s back.

pub mod assembler;
pub mod config;
pub mod counters;
pub mod error;
pub mod images;
pub mod tf_buffer;

pub use assembler::{FrameAssembler, InboundMessage, stamp_seconds};
pub use config::{AssemblerConfig, PoseSource};
pub use counters::AssemblerCounters;
pub use error::InboundError;
pub use tf_buffer::{LookupError, TfBuffer};
