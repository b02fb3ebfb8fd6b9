//! A rendered frame as the wire's RGB-D frame (`lac_shared::RgbdFrame`), exactly what a
//! robot driver publishes on `lac/robot/{id}/rgbd`: RGB8, millimetre depth, the ground-
//! truth label image and the annotations of the objects in view.

use super::frame::RenderedFrame;
use lac_shared::frame::{
    Annotation as WireAnnotation, ColorImage, DepthImage, FrameHeader, InstanceLabel, LabelImage,
    RgbdFrame,
};
use lac_shared::geometry::CameraIntrinsics;

impl RenderedFrame {
    /// The wire frame of this rendering, published as robot `robot_id`.
    pub fn to_rgbd(&self, robot_id: &str) -> RgbdFrame {
        let k = self.intrinsics;
        RgbdFrame {
            header: FrameHeader {
                robot_id: robot_id.to_string(),
                seq: self.seq,
                stamp: self.stamp,
                intrinsics: CameraIntrinsics {
                    width: k.width,
                    height: k.height,
                    fx: k.fx,
                    fy: k.fy,
                    cx: k.cx,
                    cy: k.cy,
                },
                camera_to_base: self.camera_to_base,
                base_in_world: self.base_in_world,
            },
            color: ColorImage::rgb8(self.width, self.height, self.rgb.clone()),
            depth: DepthImage::millimetres(self.width, self.height, self.depth_mm.clone()),
            labels: Some(LabelImage {
                width: self.width,
                height: self.height,
                ids: self.labels.clone(),
                names: self
                    .instances
                    .iter()
                    .map(|(id, label)| InstanceLabel { id: *id, label: label.clone() })
                    .collect(),
            }),
            annotations: self
                .annotations
                .iter()
                .map(|a| WireAnnotation {
                    instance_id: a.instance_id,
                    label: a.label.clone(),
                    attributes: a.attributes.clone(),
                })
                .collect(),
        }
    }
}
