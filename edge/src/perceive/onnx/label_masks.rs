//! The grounded backend's per-label masks: each box's frame mask is OR-ed into its
//! label's mask over the box mask's rectangle only, and a label's confidence is its best
//! box score; with the full-frame version of the same union kept as the reference.

use super::edge_sam::{BoxMask, SamImage, reference_mask_to_frame};
use super::grounding_dino::Detection;
use super::mask_upsample::{MaskCrop, MaskUpsampleError, MaskUpsampler};

/// Frame masks of the boxes and of the labels.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelMasks {
    /// One per box, in the order given.
    pub boxes: Vec<MaskCrop>,
    /// Per label: the union of its boxes' masks (row-major, 1 inside) and the best score
    /// of its boxes (0 when it has none).
    pub labels: Vec<(Vec<u8>, f64)>,
}

/// The masks of `labels` caption labels from the decoded `masks` of `detections` (paired
/// in order). Boxes whose label is not among the labels are not counted.
pub fn label_masks(
    upsampler: &mut MaskUpsampler,
    detections: &[Detection],
    masks: &[BoxMask],
    labels: usize,
) -> Result<LabelMasks, MaskUpsampleError> {
    let (w, h) = upsampler.frame_size();
    let mut out = LabelMasks {
        boxes: Vec::with_capacity(masks.len()),
        labels: (0..labels).map(|_| (vec![0u8; w * h], 0.0)).collect(),
    };
    for (d, low) in detections.iter().zip(masks) {
        let crop = upsampler.upsample(low)?;
        if let Some((union, confidence)) = out.labels.get_mut(d.label) {
            crop.or_into(union);
            *confidence = confidence.max(d.score);
        }
        out.boxes.push(crop);
    }
    Ok(out)
}

/// [`LabelMasks`] with every box mask over the whole frame.
#[doc(hidden)]
#[derive(Debug, Clone, PartialEq)]
pub struct FullFrameMasks {
    pub boxes: Vec<Vec<u8>>,
    pub labels: Vec<(Vec<u8>, f64)>,
}

/// Per box its full-frame mask, per label the union and best score: the definition
/// [`label_masks`] is checked against, and the baseline of `lac-bench perceive`.
#[doc(hidden)]
pub fn reference_label_masks(
    image: &SamImage,
    threshold: f32,
    detections: &[Detection],
    masks: &[BoxMask],
    labels: usize,
) -> FullFrameMasks {
    let mut label_masks: Vec<(Vec<u8>, f64)> = (0..labels).map(|_| (Vec::new(), 0.0)).collect();
    let mut box_masks = Vec::with_capacity(masks.len());
    for (d, low) in detections.iter().zip(masks) {
        let mask = reference_mask_to_frame(low, image, threshold);
        if let Some((union, confidence)) = label_masks.get_mut(d.label) {
            if union.is_empty() {
                union.clone_from(&mask);
            } else {
                union.iter_mut().zip(&mask).for_each(|(u, m)| *u |= m);
            }
            *confidence = confidence.max(d.score);
        }
        box_masks.push(mask);
    }
    for (mask, _) in &mut label_masks {
        if mask.is_empty() {
            *mask = vec![0; image.frame_w * image.frame_h];
        }
    }
    FullFrameMasks { boxes: box_masks, labels: label_masks }
}
