//! Perception backends: find the current hazard labels in each frame as per-pixel
//! masks. Every backend implements [`Segmenter`]; backends compose by merging their
//! masks, highest anxiety winning where they overlap.

pub mod label_image;
pub mod matching;
pub mod noun_phrase;
pub mod onnx;
pub mod raster;
pub mod text_signs;

use std::collections::BTreeMap;

use lac_shared::RgbdFrame;

use crate::map::Anxiety;

pub use label_image::LabelImageSegmenter;

/// A hazard the segmenter should look for: the label from the latest report and its score.
#[derive(Debug, Clone, PartialEq)]
pub struct HazardQuery {
    pub label: String,
    pub anxiety: Anxiety,
}

/// One hazard found in a frame: a `width x height` mask (non-zero = inside).
#[derive(Debug, Clone, PartialEq)]
pub struct HazardMask {
    pub label: String,
    pub anxiety: Anxiety,
    pub confidence: f32,
    pub mask: Vec<u8>,
    /// Text read on the object (sign readers), if any.
    pub text: Option<String>,
}

impl HazardMask {
    /// Number of pixels inside the mask.
    pub fn area(&self) -> usize {
        self.mask.iter().filter(|&&m| m != 0).count()
    }

    /// Bounding box `(u0, v0, u1, v1)` inclusive, or `None` for an empty mask.
    pub fn bounding_box(&self, width: usize) -> Option<(usize, usize, usize, usize)> {
        let mut bb: Option<(usize, usize, usize, usize)> = None;
        for (i, _) in self.mask.iter().enumerate().filter(|(_, m)| **m != 0) {
            let (u, v) = (i % width, i / width);
            bb = Some(match bb {
                None => (u, v, u, v),
                Some((a, b, c, d)) => (a.min(u), b.min(v), c.max(u), d.max(v)),
            });
        }
        bb
    }
}

/// What a segmenter found in one frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Segmentation {
    pub width: usize,
    pub height: usize,
    pub masks: Vec<HazardMask>,
    /// Milliseconds per stage, as measured by the backend.
    pub timings_ms: BTreeMap<String, f64>,
}

/// Why a segmenter could not process a frame (or start).
#[derive(Debug, thiserror::Error)]
pub enum PerceiveError {
    #[error("segmenter `{backend}` needs {what}")]
    MissingInput { backend: &'static str, what: String },
    #[error("segmenter `{backend}`: {reason}")]
    Backend { backend: &'static str, reason: String },
}

/// A perception backend. Backends are created once and reused for every frame.
pub trait Segmenter: Send {
    /// Backend name as used in configuration (`label-image`, `onnx-grounded`, ...).
    fn name(&self) -> &'static str;

    /// Finds `hazards` in `frame`; a hazard that is not visible yields no mask.
    fn segment(
        &mut self,
        frame: &RgbdFrame,
        hazards: &[HazardQuery],
    ) -> Result<Segmentation, PerceiveError>;
}

/// Several backends run on the same frame; their masks are concatenated (the map
/// merges overlapping masks by the highest anxiety).
pub struct CompositeSegmenter {
    backends: Vec<Box<dyn Segmenter>>,
}

impl CompositeSegmenter {
    pub fn new(backends: Vec<Box<dyn Segmenter>>) -> Self {
        Self { backends }
    }
}

impl Segmenter for CompositeSegmenter {
    fn name(&self) -> &'static str {
        "composite"
    }

    fn segment(
        &mut self,
        frame: &RgbdFrame,
        hazards: &[HazardQuery],
    ) -> Result<Segmentation, PerceiveError> {
        let mut out = Segmentation {
            width: frame.header.intrinsics.width as usize,
            height: frame.header.intrinsics.height as usize,
            ..Default::default()
        };
        for backend in &mut self.backends {
            let part = backend.segment(frame, hazards)?;
            let name = backend.name();
            out.masks.extend(part.masks);
            for (stage, ms) in part.timings_ms {
                out.timings_ms.insert(format!("{name}.{stage}"), ms);
            }
        }
        Ok(out)
    }
}
