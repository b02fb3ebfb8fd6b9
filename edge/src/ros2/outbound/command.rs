//! The velocity command as `geometry_msgs/Twist` or `TwistStamped` (Jazzy's Nav2 sends
//! the stamped form when `enable_stamped_cmd_vel` is set): body frame, x forward, y left,
//! yaw rate about +z.

use lac_shared::VelocityCommand;
use lac_shared::ros2::msgs::geometry_msgs::{Twist, TwistStamped, Vector3};

use super::stamp::header;

/// The command's velocities.
pub fn twist(cmd: &VelocityCommand) -> Twist {
    Twist {
        linear: Vector3 { x: cmd.linear_x, y: cmd.linear_y, z: 0.0 },
        angular: Vector3 { x: 0.0, y: 0.0, z: cmd.angular_z },
    }
}

/// The command stamped with its own stamp, in the robot's base frame `frame_id`.
pub fn twist_stamped(cmd: &VelocityCommand, frame_id: &str) -> TwistStamped {
    TwistStamped { header: header(frame_id, cmd.stamp), twist: twist(cmd) }
}
