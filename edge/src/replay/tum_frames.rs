//! A TUM RGB-D sequence as replay inputs: each associated pair becomes an [`RgbdFrame`]
//! (colour RGB8, depth in metres, the given pinhole intrinsics) posed by its ground truth,
//! split into base and camera poses by [`split_camera_pose`].

use lac_shared::{CameraIntrinsics, ColorImage, DepthImage, FrameHeader, Pose3, RgbdFrame};

use super::ReplayInput;
use super::camera_pose::split_camera_pose;
use super::tum::{TumError, TumFrame, TumSequence};

/// The TUM ROS default intrinsics of the 640x480 Kinect images (fx, fy, cx, cy).
pub const TUM_DEFAULT_INTRINSICS: [f64; 4] = [525.0, 525.0, 319.5, 239.5];

fn pose3(frame: &TumFrame) -> Pose3 {
    let t = frame.pose.translation.vector;
    let q = frame.pose.rotation.quaternion();
    Pose3 { translation: [t.x, t.y, t.z], rotation: [q.w, q.i, q.j, q.k] }
}

/// The frame of one TUM pair; `k` is `[fx, fy, cx, cy]`.
pub fn tum_rgbd_frame(frame: TumFrame, seq: u64, robot_id: &str, k: [f64; 4]) -> RgbdFrame {
    let (camera_to_base, base_in_world) = split_camera_pose(&pose3(&frame));
    let (width, height) = frame.rgb.dimensions();
    RgbdFrame {
        header: FrameHeader {
            robot_id: robot_id.to_owned(),
            seq,
            stamp: frame.stamp,
            intrinsics: CameraIntrinsics { width, height, fx: k[0], fy: k[1], cx: k[2], cy: k[3] },
            camera_to_base,
            base_in_world,
        },
        color: ColorImage::rgb8(width, height, frame.rgb.into_raw()),
        depth: DepthImage::metres(frame.depth.width, frame.depth.height, frame.depth.metres),
        labels: None,
        annotations: Vec::new(),
    }
}

/// Every frame of `sequence` in time order, decoded as the iterator reaches it.
pub fn tum_inputs<'a>(
    sequence: &'a TumSequence,
    robot_id: &'a str,
    k: [f64; 4],
) -> impl Iterator<Item = Result<ReplayInput, TumError>> + 'a {
    sequence.frames().enumerate().map(move |(i, frame)| {
        let frame = tum_rgbd_frame(frame?, i as u64, robot_id, k);
        Ok(ReplayInput::Frame { t: frame.header.stamp, frame: Box::new(frame) })
    })
}
