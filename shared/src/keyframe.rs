//! The reasoning query payload the edge sends on `lac/cloud/reason/{id}`: one keyframe as
//! JPEG plus the context the prompts need (previous hazard labels, simulator annotations,
//! sign texts read on the robot). The reply is a [`crate::HazardReport`] as JSON.

use crate::error::WireError;
use crate::frame::{Annotation, validate_annotations};
use crate::jpeg::jpeg_dimensions;
use crate::limits::{Limits, check_finite, check_robot_id};
use serde::{Deserialize, Serialize};

/// A keyframe to reason about.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyframeRequest {
    pub robot_id: String,
    /// Sequence number of the frame the keyframe was taken from.
    pub seq: u64,
    /// Capture time in seconds on the robot's clock.
    pub stamp: f64,
    /// The keyframe image, JPEG encoded.
    #[serde(with = "serde_bytes")]
    pub jpeg: Vec<u8>,
    /// Hazardous objects of the previous keyframe, to keep labels consistent.
    #[serde(default)]
    pub previous_labels: Vec<String>,
    /// Ground-truth annotations (simulator) the scene oracle answers from.
    #[serde(default)]
    pub annotations: Vec<Annotation>,
    /// Text read from signs in view (OCR on the robot).
    #[serde(default)]
    pub sign_texts: Vec<String>,
}

impl KeyframeRequest {
    /// Width and height of the JPEG, read from its frame header.
    pub fn image_size(&self) -> Result<(u32, u32), WireError> {
        let (w, h) = jpeg_dimensions(&self.jpeg).map_err(|r| WireError::invalid("jpeg", r))?;
        Ok((u32::from(w), u32::from(h)))
    }

    /// Checks the robot id, the stamp, that `jpeg` is a JPEG within the image limits, and
    /// the lengths of every list and string.
    pub fn validate(&self, limits: &Limits) -> Result<(), WireError> {
        check_robot_id("robot_id", &self.robot_id)?;
        check_finite("stamp", self.stamp)?;
        let (w, h) = self.image_size()?;
        limits.check_image("jpeg", w, h)?;
        limits.check_strings("previous_labels", &self.previous_labels)?;
        validate_annotations("annotations", &self.annotations, limits)?;
        limits.check_strings("sign_texts", &self.sign_texts)
    }
}
