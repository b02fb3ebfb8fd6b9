//! The `onnx-grounded` backend: Grounding DINO turns the hazard labels into boxes,
//! EdgeSAM turns the boxes into masks (one encoder pass per frame), and the masks of
//! each label are merged into one, with the label's best box score as confidence.

use std::path::PathBuf;
use std::time::Instant;

use lac_shared::RgbdFrame;
use serde::{Deserialize, Serialize};

use super::edge_sam::{BoxMask, EdgeSam, SamImage};
use super::grounding_dino::{Caption, Detection, DinoImage, GroundingDino, decode_detections, nms};
use super::label_masks::{FullFrameMasks, LabelMasks, label_masks, reference_label_masks};
use super::manifest::GroundedManifest;
use super::mask_upsample::{MaskCrop, MaskUpsampler, PixelRect};
use super::runtime::RuntimeConfig;
use crate::perceive::raster::RgbImage;
use crate::perceive::{HazardMask, HazardQuery, PerceiveError, Segmentation, Segmenter};

const BACKEND: &str = "onnx-grounded";

/// Configuration of the grounded backend (defaults as the public reference).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GroundedConfig {
    /// Directory with `models.toml` and the model files.
    pub models: PathBuf,
    pub runtime: RuntimeConfig,
    pub box_threshold: f64,
    pub text_threshold: f64,
    pub nms_iou: f64,
    /// Boxes segmented per frame at most (highest scores first).
    pub max_boxes: usize,
}

impl Default for GroundedConfig {
    fn default() -> Self {
        GroundedConfig {
            models: PathBuf::from("models/grounded"),
            runtime: RuntimeConfig::default(),
            box_threshold: 0.4,
            text_threshold: 0.8,
            nms_iou: 0.8,
            max_boxes: 32,
        }
    }
}

/// Everything one pass computed, for inspection and comparison.
#[derive(Debug, Clone)]
pub struct GroundedOutput {
    pub caption: Caption,
    pub dino_image: DinoImage,
    /// After thresholds and NMS, in descending score.
    pub detections: Vec<Detection>,
    pub sam_image: Option<SamImage>,
    /// Decoder answer and frame mask (held as its rectangle) per detection.
    pub box_masks: Vec<(BoxMask, MaskCrop)>,
    /// Per caption label: the union mask and the best box score (0 when not found).
    pub label_masks: Vec<(Vec<u8>, f64)>,
    pub timings_ms: std::collections::BTreeMap<String, f64>,
}

/// Grounding DINO + EdgeSAM, sessions created once.
pub struct GroundedSegmenter {
    dino: GroundingDino,
    sam: EdgeSam,
    /// Kept between frames of the same geometry.
    upsampler: Option<MaskUpsampler>,
    full_frame_masks: bool,
    config: GroundedConfig,
}

fn backend_error(e: impl std::fmt::Display) -> PerceiveError {
    PerceiveError::Backend { backend: BACKEND, reason: e.to_string() }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

impl GroundedSegmenter {
    /// Loads the manifest and all three models; fails naming the file and the expected
    /// input when something is missing or does not match.
    pub fn new(config: GroundedConfig) -> Result<Self, PerceiveError> {
        for (name, v) in [
            ("box_threshold", config.box_threshold),
            ("text_threshold", config.text_threshold),
            ("nms_iou", config.nms_iou),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(backend_error(format!("{name} {v} not in 0..=1")));
            }
        }
        let manifest = GroundedManifest::load(&config.models).map_err(backend_error)?;
        let dino = GroundingDino::load(&manifest.grounding_dino, &config.runtime)
            .map_err(backend_error)?;
        let sam = EdgeSam::load(&manifest.edge_sam, &config.runtime).map_err(backend_error)?;
        Ok(GroundedSegmenter { dino, sam, upsampler: None, full_frame_masks: false, config })
    }

    pub fn config(&self) -> &GroundedConfig {
        &self.config
    }

    /// Computes the masks stage with the full-frame reference instead (same pixels, the
    /// baseline of `lac-bench perceive`).
    #[doc(hidden)]
    pub fn use_full_frame_masks(&mut self, on: bool) {
        self.full_frame_masks = on;
    }

    /// The frame masks of the boxes and the per-label unions.
    fn merge_masks(
        &mut self,
        sam_in: &SamImage,
        detections: &[Detection],
        lows: &[BoxMask],
        labels: usize,
    ) -> Result<LabelMasks, PerceiveError> {
        let threshold = self.sam.manifest().mask_threshold;
        if self.full_frame_masks {
            let FullFrameMasks { boxes, labels } =
                reference_label_masks(sam_in, threshold, detections, lows, labels);
            let (w, h) = (sam_in.frame_w, sam_in.frame_h);
            let rect = PixelRect { x0: 0, y0: 0, x1: w, y1: h };
            let boxes = boxes
                .into_iter()
                .map(|pixels| MaskCrop { frame_w: w, frame_h: h, rect, pixels })
                .collect();
            return Ok(LabelMasks { boxes, labels });
        }
        let Some(first) = lows.first() else {
            let (w, h) = (sam_in.frame_w, sam_in.frame_h);
            return Ok(LabelMasks { boxes: vec![], labels: vec![(vec![0; w * h], 0.0); labels] });
        };
        let (low_w, low_h) = (first.low_w, first.low_h);
        let upsampler = match &mut self.upsampler {
            Some(u) if u.fits(low_w, low_h, sam_in, threshold) => u,
            slot => slot.insert(
                MaskUpsampler::new(low_w, low_h, sam_in, threshold).map_err(backend_error)?,
            ),
        };
        label_masks(upsampler, detections, lows, labels).map_err(backend_error)
    }

    /// Finds `labels` in `image`.
    pub fn run(
        &mut self,
        image: &RgbImage,
        labels: &[String],
    ) -> Result<GroundedOutput, PerceiveError> {
        let mut timings = std::collections::BTreeMap::new();
        let (w, h) = (image.width, image.height);
        let t = Instant::now();
        let caption = self.dino.caption(labels).map_err(backend_error)?;
        let dino_image = self.dino.preprocess(image);
        timings.insert("detector_pre".to_string(), ms(t));
        let t = Instant::now();
        let (logits, token_axis, boxes) =
            self.dino.infer(&dino_image, &caption).map_err(backend_error)?;
        timings.insert("detector".to_string(), ms(t));
        let t = Instant::now();
        let raw = decode_detections(
            &logits,
            &boxes,
            token_axis,
            &caption,
            w,
            h,
            self.config.box_threshold,
            self.config.text_threshold,
        );
        let mut detections = nms(raw, self.config.nms_iou);
        detections.truncate(self.config.max_boxes);
        timings.insert("detector_post".to_string(), ms(t));

        let mut label_masks = Vec::new();
        let mut box_masks = Vec::new();
        let mut sam_image = None;
        if !detections.is_empty() {
            let t = Instant::now();
            let sam_in = self.sam.preprocess(image);
            let embeddings = self.sam.encode(&sam_in).map_err(backend_error)?;
            timings.insert("encoder".to_string(), ms(t));
            let t = Instant::now();
            let mut lows = Vec::with_capacity(detections.len());
            for d in &detections {
                lows.push(
                    self.sam.decode_box(&embeddings, &sam_in, &d.bbox).map_err(backend_error)?,
                );
            }
            timings.insert("decoder".to_string(), ms(t));
            let t = Instant::now();
            let masks = self.merge_masks(&sam_in, &detections, &lows, labels.len())?;
            timings.insert("masks".to_string(), ms(t));
            box_masks = lows.into_iter().zip(masks.boxes).collect();
            label_masks = masks.labels;
            sam_image = Some(sam_in);
        } else {
            label_masks.resize_with(labels.len(), || (vec![0; w * h], 0.0));
        }
        Ok(GroundedOutput {
            caption,
            dino_image,
            detections,
            sam_image,
            box_masks,
            label_masks,
            timings_ms: timings,
        })
    }
}

impl Segmenter for GroundedSegmenter {
    fn name(&self) -> &'static str {
        BACKEND
    }

    fn segment(
        &mut self,
        frame: &RgbdFrame,
        hazards: &[HazardQuery],
    ) -> Result<Segmentation, PerceiveError> {
        let total = Instant::now();
        let image = RgbImage::from_color(&frame.color, BACKEND)?;
        let mut out =
            Segmentation { width: image.width, height: image.height, ..Default::default() };
        // One caption entry per distinct label; the highest anxiety among duplicates.
        let mut labels: Vec<String> = Vec::new();
        let mut queries: Vec<HazardQuery> = Vec::new();
        for q in hazards {
            let key = lac_shared::normalize_label(&q.label);
            if key.is_empty() {
                continue;
            }
            match labels.iter().position(|l| *l == key) {
                Some(i) if q.anxiety.level() > queries[i].anxiety.level() => queries[i] = q.clone(),
                Some(_) => {}
                None => {
                    labels.push(key);
                    queries.push(q.clone());
                }
            }
        }
        if labels.is_empty() {
            return Ok(out);
        }
        let result = self.run(&image, &labels)?;
        for ((mask, confidence), query) in result.label_masks.into_iter().zip(queries) {
            if confidence > 0.0 && mask.iter().any(|&m| m != 0) {
                out.masks.push(HazardMask {
                    label: query.label,
                    anxiety: query.anxiety,
                    confidence: confidence as f32,
                    mask,
                    text: None,
                });
            }
        }
        out.timings_ms = result.timings_ms;
        out.timings_ms.insert("total".to_string(), ms(total));
        Ok(out)
    }
}
