//! One depth image as the map takes it in: pixels (u16 with a scale, or f32 metres),
//! pinhole intrinsics and the camera-to-world pose, with the checks run before any
//! pixel is used.

use nalgebra::Isometry3;

use super::error::MapError;

/// Largest accepted depth image side, in pixels.
pub const MAX_IMAGE_SIDE: usize = 8192;

/// Pinhole intrinsics of the depth image (optical frame: z forward, x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeIntrinsics {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

/// Depth pixels, row-major.
#[derive(Debug, Clone, Copy)]
pub enum DepthPixels<'a> {
    /// Integer depth times `metres_per_unit` (0.001 for millimetres); 0 = no return.
    U16 { values: &'a [u16], metres_per_unit: f32 },
    /// Depth in metres; 0, NaN or infinity = no return.
    F32(&'a [f32]),
}

/// One depth frame as the map sees it.
#[derive(Debug, Clone, Copy)]
pub struct DepthFrame<'a> {
    pub width: usize,
    pub height: usize,
    pub intrinsics: PinholeIntrinsics,
    pub depth: DepthPixels<'a>,
    /// Camera optical frame to world (base pose in world composed with camera-to-base).
    pub camera_to_world: Isometry3<f64>,
}

/// Checks sizes, intrinsics and pose before any pixel is used.
pub fn validate_frame(frame: &DepthFrame<'_>) -> Result<(), MapError> {
    let (w, h) = (frame.width, frame.height);
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(MapError::input("depth.size", format!("{w}x{h} out of 1..{MAX_IMAGE_SIDE}")));
    }
    let n = match frame.depth {
        DepthPixels::U16 { values, metres_per_unit } => {
            if !(metres_per_unit.is_finite() && metres_per_unit > 0.0) {
                return Err(MapError::input(
                    "depth.metres_per_unit",
                    format!("{metres_per_unit} must be > 0"),
                ));
            }
            values.len()
        }
        DepthPixels::F32(values) => values.len(),
    };
    if n != w * h {
        return Err(MapError::input("depth.data", format!("{n} pixels, expected {w}x{h}")));
    }
    let k = frame.intrinsics;
    for (name, v) in [("fx", k.fx), ("fy", k.fy)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(MapError::input(format!("intrinsics.{name}"), format!("{v} must be > 0")));
        }
    }
    for (name, v) in [("cx", k.cx), ("cy", k.cy)] {
        if !v.is_finite() {
            return Err(MapError::input(
                format!("intrinsics.{name}"),
                format!("{v} is not finite"),
            ));
        }
    }
    let t = frame.camera_to_world.translation.vector;
    let q = frame.camera_to_world.rotation.coords;
    if !(t.iter().all(|v| v.is_finite()) && q.iter().all(|v| v.is_finite())) {
        return Err(MapError::input("camera_to_world", "pose is not finite"));
    }
    Ok(())
}
