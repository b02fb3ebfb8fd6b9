//! The `onnx-grounded` backend: Grounding DINO turns the hazard labels into boxes,
//! EdgeSAM turns the boxes into masks (one encoder pass per frame), and the masks of
//! each label are merged into one, with the label's best box score as confidence.

use std::path::PathBuf;
use std::time::Instant;

use lac_shared::RgbdFrame;
use serde::{Deserialize, Serialize};

use super::edge_sam::{BoxMask, EdgeSam, SamImage};
use super::grounding_dino::{Caption, Detection, DinoImage, GroundingDino, decode_detections, nms};
use super::manifest::GroundedManifest;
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
    /// Decoder answer and frame mask per detection.
    pub box_masks: Vec<(BoxMask, Vec<u8>)>,
    /// Per caption label: the union mask and the best box score (0 when not found).
    pub label_masks: Vec<(Vec<u8>, f64)>,
    pub timings_ms: std::collections::BTreeMap<String, f64>,
}

/// Grounding DINO + EdgeSAM, sessions created once.
pub struct GroundedSegmenter {
    dino: GroundingDino,
    sam: EdgeSam,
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
        Ok(GroundedSegmenter { dino, sam, config })
    }

    pub fn config(&self) -> &GroundedConfig {
        &self.config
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

        let mut label_masks: Vec<(Vec<u8>, f64)> =
            labels.iter().map(|_| (Vec::new(), 0.0)).collect();
        let mut box_masks = Vec::with_capacity(detections.len());
        let mut sam_image = None;
        if !detections.is_empty() {
            let t = Instant::now();
            let sam_in = self.sam.preprocess(image);
            let embeddings = self.sam.encode(&sam_in).map_err(backend_error)?;
            timings.insert("encoder".to_string(), ms(t));
            let (mut decode_ms, mut mask_ms) = (0.0, 0.0);
            for d in &detections {
                let t = Instant::now();
                let low =
                    self.sam.decode_box(&embeddings, &sam_in, &d.bbox).map_err(backend_error)?;
                decode_ms += ms(t);
                let t = Instant::now();
                let mask = self.sam.mask_to_frame(&low, &sam_in);
                let (union, confidence) = &mut label_masks[d.label];
                if union.is_empty() {
                    *union = mask.clone();
                } else {
                    union.iter_mut().zip(&mask).for_each(|(u, m)| *u |= m);
                }
                *confidence = confidence.max(d.score);
                mask_ms += ms(t);
                box_masks.push((low, mask));
            }
            timings.insert("decoder".to_string(), decode_ms);
            timings.insert("masks".to_string(), mask_ms);
            sam_image = Some(sam_in);
        }
        for (mask, _) in &mut label_masks {
            if mask.is_empty() {
                *mask = vec![0; w * h];
            }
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
