//! ROS 2 Jazzy message types as plain serde structs, fields in definition order with the
//! definition's types, so the `cdr` crate writes them as ROS 2 does. One module a package.

pub mod builtin_interfaces;
mod fixed_array;
pub mod geometry_msgs;
pub mod nav_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod visualization_msgs;

use serde::Serialize;
use serde::de::DeserializeOwned;

/// A message type with a ROS 2 name (`package/msg/Type`) and an embedded definition.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// Full ROS 2 type name, e.g. `sensor_msgs/msg/Image`.
    const TYPE_NAME: &'static str;
}

/// Implements [`RosMessage`] for a struct.
macro_rules! ros_message {
    ($ty:ty, $name:literal) => {
        impl $crate::ros2::msgs::RosMessage for $ty {
            const TYPE_NAME: &'static str = $name;
        }
    };
}
pub(crate) use ros_message;
