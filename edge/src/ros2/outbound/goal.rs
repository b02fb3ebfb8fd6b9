//! A goal from `/goal_pose` (`geometry_msgs/PoseStamped`, what RViz's "2D Goal Pose" and
//! Foxglove send) as the core's [`Goal`]: the position, and the heading when the
//! orientation is a usable quaternion. Goals in another frame than the map's are refused.

use lac_shared::Goal;
use lac_shared::ros2::msgs::geometry_msgs::PoseStamped;
use thiserror::Error;

/// Why a goal pose was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GoalError {
    /// The goal is in a frame the edge does not map in (no TF lookup is done).
    #[error("goal frame {got:?} is not the map frame {expected:?}")]
    WrongFrame { got: String, expected: String },
    /// A position or orientation component is NaN or infinite.
    #[error("goal field {0} is not finite")]
    NotFinite(&'static str),
}

/// Quaternions shorter than this carry no heading.
const MIN_QUATERNION_NORM: f64 = 1e-6;

/// The goal of `msg`. An empty `frame_id` is taken as `map_frame`.
pub fn goal_from_pose(msg: &PoseStamped, map_frame: &str) -> Result<Goal, GoalError> {
    let frame = msg.header.frame_id.trim_start_matches('/');
    if !frame.is_empty() && frame != map_frame.trim_start_matches('/') {
        return Err(GoalError::WrongFrame {
            got: msg.header.frame_id.clone(),
            expected: map_frame.to_owned(),
        });
    }
    let p = msg.pose.position;
    let q = msg.pose.orientation;
    for (name, value) in [
        ("pose.position.x", p.x),
        ("pose.position.y", p.y),
        ("pose.orientation.x", q.x),
        ("pose.orientation.y", q.y),
        ("pose.orientation.z", q.z),
        ("pose.orientation.w", q.w),
    ] {
        if !value.is_finite() {
            return Err(GoalError::NotFinite(name));
        }
    }
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    let yaw = (norm > MIN_QUATERNION_NORM).then(|| {
        let (x, y, z, w) = (q.x / norm, q.y / norm, q.z / norm, q.w / norm);
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    });
    Ok(Goal { x: p.x, y: p.y, yaw })
}
