//! Conversions between wire types and the map engine's inputs and outputs: frame
//! geometry to nalgebra poses, depth views, keyframe JPEGs and cost-map messages.

use lac_shared::{
    ColorEncoding, CostMapMsg, DepthData, Pose2, Pose3, RgbdFrame,
    frame::{ColorImage, DepthImage},
};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use crate::map::{CostMapEngine, DepthFrame, DepthPixels, PinholeIntrinsics};

/// A wire pose as an isometry (the quaternion is renormalised).
pub fn isometry(p: &Pose3) -> Isometry3<f64> {
    let [w, x, y, z] = p.rotation;
    let q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
    Isometry3::from_parts(
        Translation3::new(p.translation[0], p.translation[1], p.translation[2]),
        q,
    )
}

/// The base's planar pose in the world.
pub fn base_pose2(frame: &RgbdFrame) -> Pose2 {
    frame.header.base_in_world.to_pose2()
}

/// The depth image of a frame as the map engine's view of it.
pub fn depth_frame(frame: &RgbdFrame) -> DepthFrame<'_> {
    let k = frame.header.intrinsics;
    let DepthImage { width, height, data } = &frame.depth;
    let depth = match data {
        DepthData::U16 { scale_m_per_unit, values } => {
            DepthPixels::U16 { values, metres_per_unit: *scale_m_per_unit }
        }
        DepthData::F32 { metres } => DepthPixels::F32(metres),
    };
    DepthFrame {
        width: *width as usize,
        height: *height as usize,
        intrinsics: PinholeIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy },
        depth,
        camera_to_world: isometry(&frame.header.base_in_world)
            * isometry(&frame.header.camera_to_base),
    }
}

/// Encodes the frame's colour image as JPEG (passes JPEG through unchanged).
pub fn keyframe_jpeg(color: &ColorImage, quality: u8) -> Result<Vec<u8>, image::ImageError> {
    match color.encoding {
        ColorEncoding::Jpeg => Ok(color.data.clone()),
        ColorEncoding::Rgb8 => {
            let mut out = Vec::new();
            let encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality);
            image::ImageEncoder::write_image(
                encoder,
                &color.data,
                color.width,
                color.height,
                image::ExtendedColorType::Rgb8,
            )?;
            Ok(out)
        }
    }
}

/// The fused map as an OccupancyGrid-style message, with `data` its OccupancyGrid values
/// (`to_occupancy_grid` of the fused cost, or a cache of them).
pub fn costmap_message(
    engine: &CostMapEngine,
    data: &[i8],
    robot_id: &str,
    stamp: f64,
    robot_pose: Pose2,
) -> CostMapMsg {
    let g = engine.geometry();
    CostMapMsg {
        robot_id: robot_id.to_string(),
        stamp,
        width: g.width as u32,
        height: g.height as u32,
        resolution: g.resolution,
        origin_x: g.origin_x,
        origin_y: g.origin_y,
        robot_pose,
        data: data.to_vec(),
    }
}
