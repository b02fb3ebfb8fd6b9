//! Grounding DINO on ONNX Runtime: the hazard labels become a caption ("closed door .
//! chair ."), tokenised with the model's BERT `tokenizer.json`, with the phrase-wise text
//! self-attention mask and position ids of the public implementation; the image is
//! resized (shorter side 800, longer at most 1333) and ImageNet-normalised; per query
//! the best token score decides the box, the best-scoring label's tokens name it.

use std::ops::Range;
use std::path::Path;

use ort::value::TensorElementType;
use tokenizers::Tokenizer;

use super::manifest::DinoManifest;
use super::runtime::{OnnxError, OnnxModel, RuntimeConfig, TensorSpec, output_f32};
use crate::perceive::raster::{RgbImage, normalise_planar};

/// The text inputs of one caption, and which tokens belong to which label.
#[derive(Debug, Clone, PartialEq)]
pub struct Caption {
    pub text: String,
    pub labels: Vec<String>,
    pub input_ids: Vec<i64>,
    pub attention_mask: Vec<bool>,
    pub position_ids: Vec<i64>,
    pub token_type_ids: Vec<i64>,
    /// `T x T`, row-major: token `i` attends to token `j` within its phrase.
    pub text_token_mask: Vec<bool>,
    /// Token indices of each label (empty when the label was cut off by the length limit).
    pub label_tokens: Vec<Vec<usize>>,
}

impl Caption {
    pub fn len(&self) -> usize {
        self.input_ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.input_ids.is_empty()
    }
}

/// The caption text for `labels` and each label's byte range in it: labels lower-cased
/// and trimmed, joined with " . ", ending with " .".
pub fn caption_text(labels: &[String]) -> (String, Vec<Range<usize>>) {
    let mut text = String::new();
    let mut ranges = Vec::with_capacity(labels.len());
    for (i, label) in labels.iter().enumerate() {
        if i > 0 {
            text.push_str(" . ");
        }
        let start = text.len();
        text.push_str(&lac_shared::normalize_label(label));
        ranges.push(start..text.len());
    }
    text.push_str(" .");
    (text, ranges)
}

/// Grounding DINO's `generate_masks_with_special_tokens_and_transfer_map` for one caption:
/// tokens between two special tokens form a phrase that attends only to itself, with
/// position ids counting from 0 inside it; the first and last tokens attend to themselves.
/// Returns the `T x T` mask and the position ids.
pub fn phrase_masks(ids: &[i64], special: &[i64]) -> (Vec<bool>, Vec<i64>) {
    let n = ids.len();
    let mut mask = vec![false; n * n];
    for i in 0..n {
        mask[i * n + i] = true;
    }
    let mut position = vec![0i64; n];
    let mut previous = 0usize;
    for (col, id) in ids.iter().enumerate() {
        if !special.contains(id) {
            continue;
        }
        if col == 0 || col == n - 1 {
            position[col] = 0;
        } else {
            for r in previous + 1..=col {
                for c in previous + 1..=col {
                    mask[r * n + c] = true;
                }
                position[r] = (r - previous - 1) as i64;
            }
        }
        previous = col;
    }
    (mask, position)
}

/// Builds captions with a BERT-style tokenizer.
pub struct CaptionBuilder {
    tokenizer: Tokenizer,
    special: Vec<i64>,
    sep: i64,
    max_len: usize,
}

impl CaptionBuilder {
    /// Loads `tokenizer.json`; it must know `[CLS]`, `[SEP]`, `.` and `?`.
    pub fn from_file(path: &Path, max_len: usize) -> Result<Self, OnnxError> {
        let what = "Grounding DINO tokenizer";
        if !path.is_file() {
            return Err(OnnxError::MissingFile { what: what.into(), path: path.to_path_buf() });
        }
        let tokenizer = Tokenizer::from_file(path).map_err(|e| OnnxError::Load {
            what: what.into(),
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let mut special = Vec::new();
        for token in ["[CLS]", "[SEP]", ".", "?"] {
            let id = tokenizer.token_to_id(token).ok_or_else(|| OnnxError::Signature {
                what: what.into(),
                path: path.to_path_buf(),
                reason: format!(
                    "vocabulary has no `{token}` (expected a BERT WordPiece tokenizer)"
                ),
            })?;
            special.push(i64::from(id));
        }
        let sep = special[1];
        Ok(CaptionBuilder { tokenizer, special, sep, max_len: max_len.max(2) })
    }

    /// Tokenises the caption of `labels`; tokens past the model's length are dropped
    /// (the last kept becomes `[SEP]`), and so are the labels they belonged to.
    pub fn build(&self, labels: &[String]) -> Result<Caption, String> {
        let (text, ranges) = caption_text(labels);
        let encoding = self.tokenizer.encode(text.as_str(), true).map_err(|e| e.to_string())?;
        let mut ids: Vec<i64> = encoding.get_ids().iter().map(|&i| i64::from(i)).collect();
        let mut offsets = encoding.get_offsets().to_vec();
        if ids.len() > self.max_len {
            tracing::warn!(
                tokens = ids.len(),
                max = self.max_len,
                "caption too long; labels dropped"
            );
            ids.truncate(self.max_len);
            offsets.truncate(self.max_len);
            if let Some(last) = ids.last_mut() {
                *last = self.sep;
            }
        }
        let (text_token_mask, position_ids) = phrase_masks(&ids, &self.special);
        let label_tokens = ranges
            .iter()
            .map(|r| {
                (0..ids.len())
                    .filter(|&t| {
                        let (a, b) = offsets[t];
                        !self.special.contains(&ids[t]) && b > a && a >= r.start && b <= r.end
                    })
                    .collect()
            })
            .collect();
        let n = ids.len();
        Ok(Caption {
            text,
            labels: labels.to_vec(),
            input_ids: ids,
            attention_mask: vec![true; n],
            position_ids,
            token_type_ids: vec![0; n],
            text_token_mask,
            label_tokens,
        })
    }
}

/// One detected box in frame pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Index of the model's query.
    pub query: usize,
    /// Index into the caption's labels.
    pub label: usize,
    /// Best token probability of the query.
    pub score: f64,
    /// `x0, y0, x1, y1` in frame pixels, clamped to the frame.
    pub bbox: [f64; 4],
}

fn sigmoid(x: f32) -> f64 {
    1.0 / (1.0 + (-f64::from(x)).exp())
}

/// Turns raw outputs into detections: `logits` is `queries x token_axis`, `boxes`
/// `queries x 4` (cx, cy, w, h normalised). A query is kept when its best token
/// probability exceeds `box_threshold` and the best label's best token exceeds
/// `text_threshold`.
#[allow(clippy::too_many_arguments)]
pub fn decode_detections(
    logits: &[f32],
    boxes: &[f32],
    token_axis: usize,
    caption: &Caption,
    width: usize,
    height: usize,
    box_threshold: f64,
    text_threshold: f64,
) -> Vec<Detection> {
    let tokens = caption.len().min(token_axis);
    let queries = (logits.len() / token_axis.max(1)).min(boxes.len() / 4);
    let (w, h) = (width as f64, height as f64);
    let mut out = Vec::new();
    for q in 0..queries {
        let row = &logits[q * token_axis..q * token_axis + tokens];
        let score = row.iter().map(|&x| sigmoid(x)).fold(0.0f64, f64::max);
        if score.is_nan() || score <= box_threshold {
            continue;
        }
        let mut best: Option<(usize, f64)> = None;
        for (label, span) in caption.label_tokens.iter().enumerate() {
            let s =
                span.iter().filter(|&&t| t < tokens).map(|&t| sigmoid(row[t])).fold(0.0, f64::max);
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((label, s));
            }
        }
        let Some((label, label_score)) = best else { continue };
        if label_score <= text_threshold {
            continue;
        }
        let b = &boxes[q * 4..q * 4 + 4];
        let (cx, cy, bw, bh) = (f64::from(b[0]), f64::from(b[1]), f64::from(b[2]), f64::from(b[3]));
        if ![cx, cy, bw, bh].iter().all(|v| v.is_finite()) {
            continue;
        }
        let bbox = [
            ((cx - bw / 2.0) * w).clamp(0.0, w),
            ((cy - bh / 2.0) * h).clamp(0.0, h),
            ((cx + bw / 2.0) * w).clamp(0.0, w),
            ((cy + bh / 2.0) * h).clamp(0.0, h),
        ];
        out.push(Detection { query: q, label, score, bbox });
    }
    out
}

/// Intersection over union of two `x0, y0, x1, y1` boxes.
pub fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let ix = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let iy = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = ix * iy;
    let union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// Class-agnostic non-maximum suppression: by descending score (ties keep input order),
/// a box is dropped when its IoU with a kept box exceeds `iou_threshold`.
pub fn nms(mut detections: Vec<Detection>, iou_threshold: f64) -> Vec<Detection> {
    detections.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut keep: Vec<Detection> = Vec::new();
    for d in detections {
        if keep.iter().all(|k| iou(&k.bbox, &d.bbox) <= iou_threshold) {
            keep.push(d);
        }
    }
    keep
}

/// The detector's input size `(width, height)` for a `w x h` frame.
pub fn input_size(manifest: &DinoManifest, w: usize, h: usize) -> (usize, usize) {
    if let Some([fh, fw]) = manifest.fixed_size {
        return (fw, fh);
    }
    let mut size = manifest.shorter_side as f64;
    let (lo, hi) = (w.min(h) as f64, w.max(h) as f64);
    if hi / lo * size > manifest.max_side as f64 {
        size = (manifest.max_side as f64 * lo / hi).round_ties_even();
    }
    let size = size as usize;
    if w < h {
        (size, ((size * h) as f64 / w as f64) as usize)
    } else {
        (((size * w) as f64 / h as f64) as usize, size)
    }
}

/// Grounding DINO with its tokenizer; the session is created once.
pub struct GroundingDino {
    model: OnnxModel,
    captions: CaptionBuilder,
    manifest: DinoManifest,
    cached: Option<Caption>,
}

/// The detector's preprocessed image: planar `3 x height x width`.
#[derive(Debug, Clone, PartialEq)]
pub struct DinoImage {
    pub pixels: Vec<f32>,
    pub width: usize,
    pub height: usize,
}

impl GroundingDino {
    /// Loads the model and tokenizer named in `manifest` (paths already resolved).
    pub fn load(manifest: &DinoManifest, runtime: &RuntimeConfig) -> Result<Self, OnnxError> {
        let m = manifest;
        let (f, i, b) =
            (TensorElementType::Float32, TensorElementType::Int64, TensorElementType::Bool);
        let image_dims = match m.fixed_size {
            Some([h, w]) => [Some(1), Some(3), Some(h as i64), Some(w as i64)],
            None => [Some(1), Some(3), None, None],
        };
        let inputs = [
            TensorSpec::new(&m.inputs.image, f, &image_dims),
            TensorSpec::new(&m.inputs.input_ids, i, &[Some(1), None]),
            TensorSpec::new(&m.inputs.attention_mask, b, &[Some(1), None]),
            TensorSpec::new(&m.inputs.position_ids, i, &[Some(1), None]),
            TensorSpec::new(&m.inputs.token_type_ids, i, &[Some(1), None]),
            TensorSpec::new(&m.inputs.text_token_mask, b, &[Some(1), None, None]),
        ];
        let outputs = [
            TensorSpec::new(&m.outputs.logits, f, &[Some(1), None, Some(m.max_text_len as i64)]),
            TensorSpec::new(&m.outputs.boxes, f, &[Some(1), None, Some(4)]),
        ];
        let captions = CaptionBuilder::from_file(&m.tokenizer, m.max_text_len)?;
        let model = OnnxModel::load("Grounding DINO model", &m.model, &inputs, &outputs, runtime)?;
        Ok(GroundingDino { model, captions, manifest: m.clone(), cached: None })
    }

    /// Resized and normalised image for the detector.
    pub fn preprocess(&self, image: &RgbImage) -> DinoImage {
        let (w, h) = input_size(&self.manifest, image.width, image.height);
        let resized = image.resized_f32(w, h);
        let pixels =
            normalise_planar(&resized, w * h, 255.0, self.manifest.mean, self.manifest.std);
        DinoImage { pixels, width: w, height: h }
    }

    /// The caption for `labels`, tokenised once per label list.
    pub fn caption(&mut self, labels: &[String]) -> Result<Caption, OnnxError> {
        if let Some(c) = &self.cached
            && c.labels == labels
        {
            return Ok(c.clone());
        }
        let caption = self
            .captions
            .build(labels)
            .map_err(|reason| OnnxError::Run { what: "Grounding DINO tokenizer".into(), reason })?;
        self.cached = Some(caption.clone());
        Ok(caption)
    }

    /// Runs the model: `(logits, token_axis, boxes)` with `queries x token_axis` logits.
    pub fn infer(
        &mut self,
        image: &DinoImage,
        caption: &Caption,
    ) -> Result<(Vec<f32>, usize, Vec<f32>), OnnxError> {
        let n = caption.len();
        let names = &self.manifest.inputs;
        let inputs = vec![
            (
                names.image.as_str(),
                self.model.tensor(
                    &names.image,
                    &[1, 3, image.height, image.width],
                    &image.pixels,
                )?,
            ),
            (
                names.input_ids.as_str(),
                self.model.tensor(&names.input_ids, &[1, n], &caption.input_ids)?,
            ),
            (
                names.attention_mask.as_str(),
                self.model.tensor(&names.attention_mask, &[1, n], &caption.attention_mask)?,
            ),
            (
                names.position_ids.as_str(),
                self.model.tensor(&names.position_ids, &[1, n], &caption.position_ids)?,
            ),
            (
                names.token_type_ids.as_str(),
                self.model.tensor(&names.token_type_ids, &[1, n], &caption.token_type_ids)?,
            ),
            (
                names.text_token_mask.as_str(),
                self.model.tensor(&names.text_token_mask, &[1, n, n], &caption.text_token_mask)?,
            ),
        ];
        let what = self.model.what().to_string();
        let (logits_name, boxes_name) =
            (self.manifest.outputs.logits.clone(), self.manifest.outputs.boxes.clone());
        let outputs = self.model.run(inputs)?;
        let (lshape, logits) = output_f32(&what, &outputs, &logits_name)?;
        let (bshape, boxes) = output_f32(&what, &outputs, &boxes_name)?;
        let bad = |name: &str, reason: String| OnnxError::Output {
            what: what.clone(),
            name: name.into(),
            reason,
        };
        if lshape.len() != 3 || lshape[0] != 1 || lshape[2] < n {
            return Err(bad(
                &logits_name,
                format!("shape {lshape:?}, expected [1, queries, >= {n}]"),
            ));
        }
        if bshape != [1, lshape[1], 4] {
            return Err(bad(
                &boxes_name,
                format!("shape {bshape:?}, expected [1, {}, 4]", lshape[1]),
            ));
        }
        Ok((logits, lshape[2], boxes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn caption_with(ids: Vec<i64>, label_tokens: Vec<Vec<usize>>) -> Caption {
        let n = ids.len();
        Caption {
            text: String::new(),
            labels: label_tokens.iter().map(|_| String::new()).collect(),
            input_ids: ids,
            attention_mask: vec![true; n],
            position_ids: vec![0; n],
            token_type_ids: vec![0; n],
            text_token_mask: vec![true; n * n],
            label_tokens,
        }
    }

    #[test]
    fn caption_joins_labels_with_periods() {
        let (text, ranges) =
            caption_text(&["Closed door".into(), " chair with a seated person ".into()]);
        assert_eq!(text, "closed door . chair with a seated person .");
        assert_eq!(&text[ranges[0].clone()], "closed door");
        assert_eq!(&text[ranges[1].clone()], "chair with a seated person");
    }

    #[test]
    fn phrase_masks_match_the_reference_layout() {
        // [CLS] red box . blue . [SEP] with special = CLS 2, SEP 3, "." 5
        let ids = [2, 8, 11, 5, 9, 5, 3];
        let (mask, pos) = phrase_masks(&ids, &[2, 3, 5, 6]);
        assert_eq!(pos, vec![0, 0, 1, 2, 0, 1, 0]);
        let n = ids.len();
        let row = |r: usize| (0..n).filter(|&c| mask[r * n + c]).collect::<Vec<_>>();
        assert_eq!(row(0), vec![0]);
        assert_eq!(row(1), vec![1, 2, 3]);
        assert_eq!(row(3), vec![1, 2, 3]);
        assert_eq!(row(4), vec![4, 5]);
        assert_eq!(row(6), vec![6]);
    }

    #[test]
    fn decoding_applies_both_thresholds_and_scales_boxes() {
        // 3 queries, token axis 5 (4 real tokens), labels on tokens 1 and 2.
        let caption = caption_with(vec![2, 8, 9, 3], vec![vec![1], vec![2]]);
        let inf = f32::NEG_INFINITY;
        let logits = vec![
            -9.0, 3.0, -9.0, -9.0, inf, // strong on label 0 -> kept
            -9.0, -9.0, 0.5, -9.0, inf, // p = 0.62: passes box 0.4, fails text 0.8
            -9.0, -9.0, -9.0, -9.0, inf, // nothing
        ];
        let boxes = vec![0.5, 0.5, 0.2, 0.4, 0.1, 0.1, 0.1, 0.1, 0.9, 0.9, 0.1, 0.1];
        let d = decode_detections(&logits, &boxes, 5, &caption, 100, 50, 0.4, 0.8);
        assert_eq!(d.len(), 1);
        assert_eq!((d[0].query, d[0].label), (0, 0));
        assert!((d[0].score - 1.0 / (1.0 + (-3.0f64).exp())).abs() < 1e-12);
        for (got, want) in d[0].bbox.iter().zip([40.0, 15.0, 60.0, 35.0]) {
            assert!((got - want).abs() < 1e-5, "{:?}", d[0].bbox);
        }
        let loose = decode_detections(&logits, &boxes, 5, &caption, 100, 50, 0.4, 0.5);
        assert_eq!(loose.iter().map(|d| d.label).collect::<Vec<_>>(), vec![0, 1]);
    }

    #[test]
    fn input_size_follows_the_shorter_side_rule() {
        let m = DinoManifest::default();
        assert_eq!(input_size(&m, 640, 480), (1066, 800));
        assert_eq!(input_size(&m, 480, 640), (800, 1066));
        // 2:1 would need 1600 > 1333: shorter side shrinks to round(1333 / 2) = 666.
        assert_eq!(input_size(&m, 1000, 500), (1332, 666));
    }

    fn arb_box() -> impl Strategy<Value = [f64; 4]> {
        (0.0f64..90.0, 0.0f64..90.0, 1.0f64..30.0, 1.0f64..30.0)
            .prop_map(|(x, y, w, h)| [x, y, x + w, y + h])
    }

    proptest! {
        /// NMS against its definition: every kept pair overlaps at most the threshold,
        /// and every dropped box overlaps a higher-scored kept one.
        #[test]
        fn nms_keeps_exactly_the_non_suppressed(boxes in prop::collection::vec((arb_box(), 0.0f64..1.0), 0..25), thr in 0.1f64..0.9) {
            let dets: Vec<Detection> = boxes.iter().enumerate()
                .map(|(i, (b, s))| Detection { query: i, label: 0, score: *s, bbox: *b }).collect();
            let kept = nms(dets.clone(), thr);
            for (i, a) in kept.iter().enumerate() {
                for b in &kept[i + 1..] {
                    prop_assert!(iou(&a.bbox, &b.bbox) <= thr);
                    prop_assert!(a.score >= b.score);
                }
            }
            for d in &dets {
                if !kept.iter().any(|k| k.query == d.query) {
                    prop_assert!(kept.iter().any(|k| k.score >= d.score && iou(&k.bbox, &d.bbox) > thr));
                }
            }
        }

        #[test]
        fn iou_is_symmetric_and_bounded(a in arb_box(), b in arb_box()) {
            let (x, y) = (iou(&a, &b), iou(&b, &a));
            prop_assert!((x - y).abs() < 1e-12);
            prop_assert!((0.0..=1.0 + 1e-12).contains(&x));
            prop_assert!((iou(&a, &a) - 1.0).abs() < 1e-12);
        }

        /// Position ids count up inside every phrase and restart after a special token.
        #[test]
        fn phrase_positions_restart_after_specials(ids in prop::collection::vec(0i64..8, 1..40)) {
            let special = [0i64, 1];
            let (mask, pos) = phrase_masks(&ids, &special);
            let n = ids.len();
            for i in 0..n {
                prop_assert!(mask[i * n + i]);
                for j in 0..n {
                    prop_assert_eq!(mask[i * n + j], mask[j * n + i]);
                }
            }
            for i in 1..n {
                if pos[i] > 0 {
                    prop_assert_eq!(pos[i], pos[i - 1] + 1);
                }
            }
        }
    }
}
