//! What the recorder writes, as ROS 2 messages: the frame's colour (JPEG), depth (32FC1),
//! camera info and transforms, the map layers as OccupancyGrids, hazard regions as
//! markers, the path, the velocity command, planar poses and JSON text for reports and
//! status.

use lac_shared::ros2::msgs::builtin_interfaces::{Duration, Time};
use lac_shared::ros2::msgs::geometry_msgs::{
    Point, Pose, PoseStamped, Quaternion, Transform, TransformStamped, Twist, Vector3,
};
use lac_shared::ros2::msgs::nav_msgs::{MapMetaData, OccupancyGrid, Path};
use lac_shared::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image};
use lac_shared::ros2::msgs::std_msgs::{ColorRGBA, Header};
use lac_shared::ros2::msgs::tf2_msgs::TFMessage;
use lac_shared::ros2::msgs::visualization_msgs::{Marker, MarkerArray};
use lac_shared::{DepthData, Pose2, Pose3, RgbdFrame, VelocityCommand};

use super::map_sample::MapSample;
use crate::map::export::occupancy_value;

/// The world frame the map and poses are in.
pub const MAP_FRAME: &str = "map";
/// The robot's base frame.
pub const BASE_FRAME: &str = "base_link";
/// The camera's optical frame.
pub const CAMERA_FRAME: &str = "camera_color_optical_frame";

/// A header at robot time `t` in `frame_id`.
pub fn header(t: f64, frame_id: &str) -> Header {
    Header { stamp: Time::from_seconds(t), frame_id: frame_id.to_owned() }
}

fn quaternion(wxyz: [f64; 4]) -> Quaternion {
    let [w, x, y, z] = wxyz;
    Quaternion { x, y, z, w }
}

fn transform(t: f64, parent: &str, child: &str, pose: &Pose3) -> TransformStamped {
    let [x, y, z] = pose.translation;
    TransformStamped {
        header: header(t, parent),
        child_frame_id: child.to_owned(),
        transform: Transform {
            translation: Vector3 { x, y, z },
            rotation: quaternion(pose.rotation),
        },
    }
}

/// `/tf`: map -> base_link at the frame's stamp.
pub fn base_tf(frame: &RgbdFrame) -> TFMessage {
    let h = &frame.header;
    TFMessage { transforms: vec![transform(h.stamp, MAP_FRAME, BASE_FRAME, &h.base_in_world)] }
}

/// `/tf_static`: base_link -> camera optical frame.
pub fn camera_tf(frame: &RgbdFrame) -> TFMessage {
    let h = &frame.header;
    TFMessage { transforms: vec![transform(h.stamp, BASE_FRAME, CAMERA_FRAME, &h.camera_to_base)] }
}

/// `/camera/color/camera_info`: pinhole, no distortion.
pub fn camera_info(frame: &RgbdFrame) -> CameraInfo {
    let h = &frame.header;
    let k = h.intrinsics;
    CameraInfo {
        header: header(h.stamp, CAMERA_FRAME),
        height: frame.color.height,
        width: frame.color.width,
        distortion_model: "plumb_bob".to_owned(),
        d: vec![0.0; 5],
        k: [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        ..CameraInfo::default()
    }
}

/// `/camera/color/image_raw/compressed` from JPEG bytes.
pub fn compressed_image(t: f64, frame_id: &str, jpeg: Vec<u8>) -> CompressedImage {
    CompressedImage { header: header(t, frame_id), format: "jpeg".to_owned(), data: jpeg }
}

/// `/camera/aligned_depth_to_color/image_raw`: metres as little-endian `32FC1`.
pub fn depth_image(frame: &RgbdFrame) -> Image {
    let d = &frame.depth;
    let data: Vec<u8> = match &d.data {
        DepthData::F32 { metres } => metres.iter().flat_map(|v| v.to_le_bytes()).collect(),
        DepthData::U16 { scale_m_per_unit, values } => values
            .iter()
            .flat_map(|&v| {
                let m = if v == 0 { f32::NAN } else { f32::from(v) * scale_m_per_unit };
                m.to_le_bytes()
            })
            .collect(),
    };
    Image {
        header: header(frame.header.stamp, CAMERA_FRAME),
        height: d.height,
        width: d.width,
        encoding: "32FC1".to_owned(),
        is_bigendian: 0,
        step: d.width * 4,
        data,
    }
}

/// `/cmd_vel`.
pub fn twist(cmd: &VelocityCommand) -> Twist {
    Twist {
        linear: Vector3 { x: cmd.linear_x, y: cmd.linear_y, z: 0.0 },
        angular: Vector3 { x: 0.0, y: 0.0, z: cmd.angular_z },
    }
}

/// A planar pose at robot time `t` in the map frame (e.g. `/sim/ground_truth`).
pub fn planar_pose(t: f64, pose: &Pose2) -> PoseStamped {
    let (s, c) = (pose.yaw / 2.0).sin_cos();
    PoseStamped {
        header: header(t, MAP_FRAME),
        pose: Pose {
            position: Point { x: pose.x, y: pose.y, z: 0.0 },
            orientation: Quaternion { x: 0.0, y: 0.0, z: s, w: c },
        },
    }
}

/// `/lac/path`: the planned path in the map frame, robot first.
pub fn path(t: f64, points: &[(f64, f64)]) -> Path {
    let poses = points
        .iter()
        .map(|&(x, y)| PoseStamped {
            header: header(t, MAP_FRAME),
            pose: Pose {
                position: Point { x, y, z: 0.0 },
                orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
            },
        })
        .collect();
    Path { header: header(t, MAP_FRAME), poses }
}

/// An OccupancyGrid of `values` (cost in [0, 1], the fused map's conversion) on the
/// sample's grid; cells the map never observed are -1 where their value is 0.
pub fn occupancy_grid(sample: &MapSample, values: &[f32]) -> OccupancyGrid {
    let g = &sample.geometry;
    OccupancyGrid {
        header: header(sample.t, MAP_FRAME),
        info: MapMetaData {
            map_load_time: Time::from_seconds(sample.t),
            resolution: g.resolution as f32,
            width: g.width as u32,
            height: g.height as u32,
            origin: Pose {
                position: Point { x: g.origin_x, y: g.origin_y, z: 0.0 },
                orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
            },
        },
        data: values
            .iter()
            .enumerate()
            .map(|(i, &c)| occupancy_value(c, sample.known.get(i).copied().unwrap_or(false)))
            .collect(),
    }
}

/// Marker colour of an anxiety level: yellow (unscored or 1), orange (2), red (3).
fn anxiety_colour(level: u8) -> ColorRGBA {
    match level {
        3 => ColorRGBA { r: 0.9, g: 0.1, b: 0.1, a: 0.8 },
        2 => ColorRGBA { r: 1.0, g: 0.5, b: 0.0, a: 0.8 },
        _ => ColorRGBA { r: 1.0, g: 0.9, b: 0.1, a: 0.8 },
    }
}

/// `/lac/hazards`: per label, a cube list of its hazard cells coloured by anxiety and a
/// text marker "label (anxiety N)" above their centroid. Starts with DELETEALL so a
/// viewer shows only the current regions.
pub fn hazard_markers(sample: &MapSample) -> MarkerArray {
    let g = &sample.geometry;
    let mut markers = vec![Marker {
        header: header(sample.t, MAP_FRAME),
        ns: "lac_hazards".to_owned(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    for (label_id, name) in sample.label_names.iter().enumerate() {
        let mut points = Vec::new();
        let mut colors = Vec::new();
        let mut top_level = 0u8;
        for (i, (&level, &label)) in
            sample.hazard_level.iter().zip(&sample.hazard_label).enumerate()
        {
            if level == 0 || usize::from(label) != label_id {
                continue;
            }
            let (x, y) = g.cell_center(i % g.width, i / g.width);
            points.push(Point { x, y, z: 0.05 });
            colors.push(anxiety_colour(level));
            top_level = top_level.max(level);
        }
        if points.is_empty() {
            continue;
        }
        let n = points.len() as f64;
        let (cx, cy) = points.iter().fold((0.0, 0.0), |(sx, sy), p| (sx + p.x / n, sy + p.y / n));
        let id = 2 * label_id as i32;
        let base = Marker {
            header: header(sample.t, MAP_FRAME),
            ns: "lac_hazards".to_owned(),
            action: Marker::ADD,
            lifetime: Duration::default(),
            ..Marker::default()
        };
        markers.push(Marker {
            id,
            marker_type: Marker::CUBE_LIST,
            pose: Pose {
                orientation: Quaternion { w: 1.0, ..Quaternion::default() },
                ..Pose::default()
            },
            scale: Vector3 { x: g.resolution, y: g.resolution, z: 0.1 },
            color: anxiety_colour(top_level),
            points,
            colors,
            ..base.clone()
        });
        markers.push(Marker {
            id: id + 1,
            marker_type: Marker::TEXT_VIEW_FACING,
            pose: Pose {
                position: Point { x: cx, y: cy, z: 0.6 },
                orientation: Quaternion { w: 1.0, ..Quaternion::default() },
            },
            scale: Vector3 { x: 0.0, y: 0.0, z: 0.2 },
            color: ColorRGBA { r: 1.0, g: 1.0, b: 1.0, a: 1.0 },
            text: format!("{name} (anxiety {top_level})"),
            ..base
        });
    }
    MarkerArray { markers }
}
