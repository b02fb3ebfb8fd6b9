//! The edge core's outputs as ROS 2 messages: cost map, hazard markers, path and velocity
//! command, and the inverse for goals (`geometry_msgs/PoseStamped` to a [`lac_shared::Goal`]).
//! Pure conversions; the shell chooses keys, QoS and when to publish.

pub mod command;
pub mod costmap;
pub mod goal;
pub mod hazard_regions;
pub mod markers;
pub mod path;
pub mod stamp;

pub use command::{twist, twist_stamped};
pub use costmap::occupancy_grid;
pub use goal::{GoalError, goal_from_pose};
pub use hazard_regions::{HazardRegion, MAX_REGIONS, hazard_regions};
pub use markers::{MARKER_NAMESPACE, hazard_markers};
pub use path::path_message;
pub use stamp::header;
