//! The planned path as `nav_msgs/Path`: one pose per waypoint in the world frame, each
//! heading along the segment that leaves it (the last keeps the previous heading).

use lac_shared::ros2::msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use lac_shared::ros2::msgs::nav_msgs::Path;

use super::stamp::header;

/// The quaternion of a rotation by `yaw` about +z.
pub fn yaw_quaternion(yaw: f64) -> Quaternion {
    let half = yaw / 2.0;
    Quaternion { x: 0.0, y: 0.0, z: half.sin(), w: half.cos() }
}

/// `points` (world x, y; robot first) as a path in `frame_id` stamped `seconds`.
pub fn path_message(points: &[(f64, f64)], frame_id: &str, seconds: f64) -> Path {
    let header = header(frame_id, seconds);
    let mut yaw = 0.0;
    let poses = points
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            if let Some(&(nx, ny)) = points.get(i + 1)
                && (nx != x || ny != y)
            {
                yaw = (ny - y).atan2(nx - x);
            }
            PoseStamped {
                header: header.clone(),
                pose: Pose { position: Point { x, y, z: 0.0 }, orientation: yaw_quaternion(yaw) },
            }
        })
        .collect();
    Path { header, poses }
}
