//! A rendered frame as an imperfect sensor would deliver it: the perception error
//! model's segmentation errors on the label image and depth errors on the depth image.

use rand::Rng;

use super::depth_errors;
use super::mask_errors::{self, LabelImageMut};
use super::profile::{DepthErrorParams, MaskErrorParams};
use crate::render::RenderedFrame;

impl RenderedFrame {
    /// Segmentation errors on the label image and its instance names.
    pub fn apply_segmentation_errors(&mut self, params: &MaskErrorParams, rng: &mut impl Rng) {
        let image = LabelImageMut {
            ids: &mut self.labels,
            width: self.width as usize,
            height: self.height as usize,
            names: &mut self.instances,
        };
        mask_errors::apply(params, image, rng);
    }

    /// Noise and holes on the depth image.
    pub fn apply_depth_errors(&mut self, params: &DepthErrorParams, rng: &mut impl Rng) {
        depth_errors::apply(params, &mut self.depth_mm, rng);
    }
}
