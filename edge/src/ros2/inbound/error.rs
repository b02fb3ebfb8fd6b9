//! Why the frame assembler rejected a ROS 2 message: an image it cannot decode, a camera
//! info or transform with bad numbers. Each names the topic's message and the problem.

use thiserror::Error;

/// A message the assembler could not use; it is counted and dropped, the rest goes on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InboundError {
    /// An image with an unsupported encoding, a wrong size or bytes that do not decode.
    #[error("{what} (stamp {stamp:.6}): {reason}")]
    BadImage { what: &'static str, stamp: f64, reason: String },
    /// A camera info whose intrinsics are unusable.
    #[error("camera info (stamp {stamp:.6}): {reason}")]
    BadCameraInfo { stamp: f64, reason: String },
    /// A transform or odometry pose with non-finite numbers or a non-unit quaternion.
    #[error("{what} {parent} -> {child} (stamp {stamp:.6}): {reason}")]
    BadPose { what: &'static str, parent: String, child: String, stamp: f64, reason: String },
    /// The assembler configuration is invalid.
    #[error("assembler config: {0}")]
    Config(String),
}
