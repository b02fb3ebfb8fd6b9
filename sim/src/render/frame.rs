//! A rendered camera frame: RGB8, depth in millimetres, instance labels, annotations of
//! the visible objects, intrinsics and the poses the edge needs to project depth.

use super::camera::Intrinsics;
use crate::geom::{Pose3, RigidPose};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One object seen in a frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Annotation {
    /// Value of its pixels in the label image.
    pub instance_id: u16,
    /// Object name in the scenario.
    pub name: String,
    pub label: String,
    pub attributes: BTreeMap<String, String>,
    pub pixel_count: u32,
    /// Inclusive pixel bounds [u_min, v_min, u_max, v_max].
    pub bbox: [u32; 4],
    /// Nearest valid depth among its pixels (metres), if any pixel has a depth return.
    pub min_depth_m: Option<f64>,
}

/// A frame as the simulated camera produced it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RenderedFrame {
    /// Frame sequence number given by the caller.
    pub seq: u64,
    /// Simulated time of the frame (seconds).
    pub stamp: f64,
    pub width: u32,
    pub height: u32,
    /// Row-major RGB8, `width * height * 3` bytes.
    pub rgb: Vec<u8>,
    /// Row-major depth along the optical axis in millimetres; 0 = no return.
    pub depth_mm: Vec<u16>,
    /// Row-major instance ids; 0 = floor or nothing.
    pub labels: Vec<u16>,
    /// (instance id, label) of every instance in view.
    pub instances: Vec<(u16, String)>,
    pub annotations: Vec<Annotation>,
    pub intrinsics: Intrinsics,
    /// Optical frame (z forward, x right, y down) in the robot base frame.
    pub camera_to_base: Pose3,
    /// Robot base frame (x forward, y left, z up, on the floor) in the world.
    pub base_in_world: Pose3,
}

impl RenderedFrame {
    /// Camera optical frame in the world.
    pub fn camera_in_world(&self) -> Pose3 {
        self.base_in_world.compose_rigid(&self.camera_to_base)
    }

    /// Depth of pixel (u, v) in metres, `None` for no return or outside the image.
    pub fn depth_m(&self, u: u32, v: u32) -> Option<f64> {
        if u >= self.width || v >= self.height {
            return None;
        }
        let mm = self.depth_mm[(v * self.width + u) as usize];
        (mm > 0).then(|| f64::from(mm) / 1000.0)
    }

    pub fn label(&self, u: u32, v: u32) -> Option<u16> {
        (u < self.width && v < self.height).then(|| self.labels[(v * self.width + u) as usize])
    }

    pub fn rgb_at(&self, u: u32, v: u32) -> Option<[u8; 3]> {
        (u < self.width && v < self.height).then(|| {
            let i = 3 * (v * self.width + u) as usize;
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        })
    }

    pub fn annotation(&self, instance_id: u16) -> Option<&Annotation> {
        self.annotations.iter().find(|a| a.instance_id == instance_id)
    }

    /// The annotation of the first instance with `label`.
    pub fn annotation_by_label(&self, label: &str) -> Option<&Annotation> {
        self.annotations.iter().find(|a| a.label == label)
    }
}
