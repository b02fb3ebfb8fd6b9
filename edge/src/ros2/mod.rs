//! The edge's ROS 2 side without I/O: messages in (camera, depth, camera info, TF or
//! odometry, goals) assembled into frames, and the core's outputs out as ROS 2 messages.

pub mod inbound;
pub mod outbound;
