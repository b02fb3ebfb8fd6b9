//! Types every LaC process agrees on: the wire messages exchanged over zenoh, their
//! codecs and size limits, the key expressions, and configuration shared by edge,
//! cloud and simulator. Nothing here performs I/O beyond encoding and decoding.

mod compact;
pub mod error;
pub mod geometry;
pub mod jpeg;
pub mod keys;
pub mod limits;
pub mod report;

pub use error::WireError;
pub use geometry::{CameraIntrinsics, Pose2, Pose3};
pub use keys::{KeyError, KeySpace, ParsedKey, RobotId, RobotTopic};
pub use limits::Limits;
pub use report::{Hazard, HazardReport, ReportError};
