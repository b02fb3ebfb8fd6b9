//! The rmw_zenoh convention (rmw_zenoh_cpp 0.2.x, the ROS 2 Jazzy release, zenoh 1.x):
//! data key expressions, the attachment on every sample, and the liveliness tokens that
//! make nodes, publishers and subscriptions visible to `ros2 node list`/`ros2 topic list`.
//! Formats follow rmw_zenoh_cpp/src/detail/liveliness_utils.cpp, attachment_helpers.cpp
//! and qos.cpp of that release.

pub mod attachment;
pub mod keys;
pub mod liveliness;
pub mod qos;

pub use attachment::Attachment;
pub use keys::topic_key;
pub use liveliness::{EndpointKind, LivelinessToken, NodeIdentity, TopicIdentity};
pub use qos::{Durability, History, Liveliness, QosProfile, Reliability, RmwDuration};
