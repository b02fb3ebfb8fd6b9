//! A camera pose in the world split into the frame header's two poses: a z-up base under
//! the camera (at the camera's x, y on the ground, heading where the optical axis points)
//! and the camera's extrinsics on that base. Used for recordings that give only the
//! camera's pose (TUM RGB-D ground truth).

use lac_shared::Pose3;

/// `(camera_to_base, base_in_world)` with `base_in_world * camera_to_base == camera_in_world`.
pub fn split_camera_pose(camera_in_world: &Pose3) -> (Pose3, Pose3) {
    // The optical axis (camera +z) in the world; its heading is the base's yaw. Looking
    // straight up or down, the camera's +x axis turned by -90 degrees gives it instead.
    let forward = camera_in_world.rotate([0.0, 0.0, 1.0]);
    let right = camera_in_world.rotate([1.0, 0.0, 0.0]);
    let yaw = if forward[0].hypot(forward[1]) > 1e-6 {
        forward[1].atan2(forward[0])
    } else {
        right[1].atan2(right[0]) + std::f64::consts::FRAC_PI_2
    };
    let t = camera_in_world.translation;
    let base_in_world = Pose3::from_xyz_yaw(t[0], t[1], 0.0, yaw);
    let camera_to_base = base_in_world.inverse().compose(camera_in_world);
    (camera_to_base, base_in_world)
}
