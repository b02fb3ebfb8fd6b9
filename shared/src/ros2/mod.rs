//! ROS 2 messages over zenoh, without I/O: Jazzy message types as serde structs, their CDR
//! encoding (`cdr` crate, bounded decoding), RIHS01 type hashes computed from the embedded
//! `.msg` definitions, and key expressions and metadata for rmw_zenoh and the DDS bridge.
//!
//! | item | what |
//! | --- | --- |
//! | [`msgs`] | `sensor_msgs`, `geometry_msgs`, `nav_msgs`, `tf2_msgs`, `visualization_msgs`, `std_msgs`, `builtin_interfaces` |
//! | [`encode`] / [`decode`] | CDR with header `00 01 00 00` (big-endian `00 00` read too) |
//! | [`type_hash`] | `RIHS01_<sha256 hex>` of a type, as rosidl computes it |
//! | [`dds_type_name`] | `sensor_msgs::msg::dds_::Image_` |
//! | [`Ros2Naming`] | the data key of a topic in the configured convention |
//! | [`rmw_zenoh`] | data keys, sample attachment, liveliness tokens and QoS encoding (rmw_zenoh_cpp 0.2, Jazzy) |
//! | [`bridge`] | zenoh-bridge-ros2dds keys |
//!
//! ```
//! use lac_shared::ros2::msgs::geometry_msgs::Twist;
//! use lac_shared::ros2::{Ros2Naming, decode, encode};
//!
//! let cmd = Twist::default();
//! let bytes = encode(&cmd).unwrap();
//! assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
//! assert_eq!(decode::<Twist>(&bytes).unwrap(), cmd);
//! let key = Ros2Naming::default().data_key::<Twist>("/cmd_vel").unwrap();
//! assert!(key.starts_with("0/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_"));
//! ```

pub mod bridge;
mod cdr_bounds;
mod cdr_codec;
pub mod definitions;
pub mod error;
pub mod msg_spec;
pub mod msgs;
pub mod naming;
pub mod rmw_zenoh;
pub mod schema;
pub mod topic_names;
pub mod type_hash;
pub mod type_names;

pub use bridge::bridge_key;
pub use cdr_codec::{ENCAPSULATION_HEADER_LEN, decode, encode};
pub use error::{CdrError, DefinitionError, NameError, ParseError};
pub use msgs::RosMessage;
pub use naming::{Convention, Ros2Naming};
pub use type_hash::type_hash;
pub use type_names::dds_type_name;
