//! PP-OCR text detection (DBNet) on ONNX Runtime: the frame resized to multiples of 32
//! and normalised (BGR, mean 0.5, std 0.5); the probability map thresholded and
//! dilated; each connected region becomes its minimum-area rectangle, scored by the
//! mean probability inside, grown by `area * unclip_ratio / perimeter` on every side and
//! scaled back to the frame.

use ort::value::TensorElementType;
use serde::{Deserialize, Serialize};

use super::geometry::{Point, RotatedRect, fill_convex, min_area_rect};
use crate::perceive::onnx::runtime::{OnnxError, OnnxModel, RuntimeConfig, TensorSpec, output_f32};
use crate::perceive::raster::RgbImage;

/// Which side `limit_side_len` bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitType {
    /// Shrink so the longer side is at most the limit.
    Max,
    /// Enlarge so the shorter side is at least the limit (PaddleOCR's default).
    Min,
}

/// Detection settings (PaddleOCR / RapidOCR defaults except the size limit, which keeps
/// a 640 x 480 frame at its own size).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorConfig {
    pub limit_side_len: usize,
    pub limit_type: LimitType,
    /// Probability above which a pixel is text.
    pub thresh: f32,
    /// Mean probability a box needs.
    pub box_thresh: f32,
    pub unclip_ratio: f64,
    pub use_dilation: bool,
    pub max_candidates: usize,
    /// Shorter side (model pixels) a region needs.
    pub min_size: f64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            limit_side_len: 640,
            limit_type: LimitType::Max,
            thresh: 0.3,
            box_thresh: 0.5,
            unclip_ratio: 1.6,
            use_dilation: true,
            max_candidates: 1000,
            min_size: 3.0,
        }
    }
}

/// A detected text region: corners top-left, top-right, bottom-right, bottom-left in
/// frame pixels, and its score.
#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    pub corners: [Point; 4],
    pub score: f32,
}

/// Model input size `(width, height)` for a `w x h` frame: scaled by the limit, then
/// rounded to multiples of 32 (at least 32).
pub fn input_size(config: &DetectorConfig, w: usize, h: usize) -> (usize, usize) {
    let limit = config.limit_side_len as f64;
    let ratio = match config.limit_type {
        LimitType::Max if w.max(h) as f64 > limit => limit / w.max(h) as f64,
        LimitType::Min if (w.min(h) as f64) < limit => limit / w.min(h) as f64,
        _ => 1.0,
    };
    let round32 = |v: f64| ((((v as usize) as f64 / 32.0).round() as usize) * 32).max(32);
    (round32(w as f64 * ratio), round32(h as f64 * ratio))
}

/// Planar BGR input `(v / 255 - 0.5) / 0.5` of the frame resized to `w x h`.
pub fn preprocess(image: &RgbImage, w: usize, h: usize) -> Vec<f32> {
    let resized = image.resized_f32(w, h);
    let n = w * h;
    let mut out = vec![0.0f32; 3 * n];
    for (i, px) in resized.chunks_exact(3).enumerate() {
        for (plane, c) in [2usize, 1, 0].into_iter().enumerate() {
            out[plane * n + i] = (px[c] / 255.0 - 0.5) / 0.5;
        }
    }
    out
}

/// Text boxes from a `w x h` probability map, in the coordinates of a
/// `frame_w x frame_h` frame.
pub fn boxes_from_map(
    prob: &[f32],
    w: usize,
    h: usize,
    frame_w: usize,
    frame_h: usize,
    config: &DetectorConfig,
) -> Vec<TextBox> {
    let mut bitmap: Vec<bool> = prob.iter().map(|&p| p > config.thresh).collect();
    if config.use_dilation {
        // 2 x 2 kernel anchored at its centre: a pixel is set when it or its left, upper
        // or upper-left neighbour is.
        let src = bitmap.clone();
        for y in 0..h {
            for x in 0..w {
                let at = |dx: usize, dy: usize| x >= dx && y >= dy && src[(y - dy) * w + x - dx];
                bitmap[y * w + x] = at(0, 0) || at(1, 0) || at(0, 1) || at(1, 1);
            }
        }
    }
    let mut label = vec![0u32; w * h];
    let mut next = 0u32;
    let mut boxes = Vec::new();
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !bitmap[start] || label[start] != 0 {
            continue;
        }
        next += 1;
        if next as usize > config.max_candidates {
            break;
        }
        // Flood fill (8-connected), collecting boundary pixel centres.
        let mut boundary: Vec<Point> = Vec::new();
        label[start] = next;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            let mut edge = false;
            for dy in -1isize..=1 {
                for dx in -1isize..=1 {
                    if dx == 0 && dy == 0 {
                        continue;
                    }
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                        edge = true;
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if !bitmap[j] {
                        edge = true;
                    } else if label[j] == 0 {
                        label[j] = next;
                        stack.push(j);
                    }
                }
            }
            if edge {
                boundary.push([x as f64, y as f64]);
            }
        }
        let Some(rect) = min_area_rect(&boundary) else { continue };
        if rect.short_side() < config.min_size {
            continue;
        }
        let score = mean_inside(prob, w, h, &rect);
        if score < config.box_thresh {
            continue;
        }
        let perimeter = 2.0 * (rect.width + rect.height);
        let grown = rect.expanded(rect.area() * config.unclip_ratio / perimeter);
        if grown.short_side() < config.min_size + 2.0 {
            continue;
        }
        let (sx, sy) = (frame_w as f64 / w as f64, frame_h as f64 / h as f64);
        let corners = grown.corners().map(|p| {
            [
                (p[0] * sx).round().clamp(0.0, frame_w as f64 - 1.0),
                (p[1] * sy).round().clamp(0.0, frame_h as f64 - 1.0),
            ]
        });
        let side = |a: Point, b: Point| (a[0] - b[0]).hypot(a[1] - b[1]);
        if side(corners[0], corners[1]) <= 3.0 || side(corners[0], corners[3]) <= 3.0 {
            continue;
        }
        boxes.push(TextBox { corners, score });
    }
    boxes
}

fn mean_inside(prob: &[f32], w: usize, h: usize, rect: &RotatedRect) -> f32 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    fill_convex(&rect.corners(), w, h, |x, y| {
        sum += f64::from(prob[y * w + x]);
        n += 1;
    });
    if n == 0 { 0.0 } else { (sum / n as f64) as f32 }
}

/// The detection model with its settings.
pub struct TextDetector {
    model: OnnxModel,
    input: String,
    output: String,
    config: DetectorConfig,
}

impl TextDetector {
    pub fn load(
        path: &std::path::Path,
        config: DetectorConfig,
        runtime: &RuntimeConfig,
    ) -> Result<Self, OnnxError> {
        let f = TensorElementType::Float32;
        let model = OnnxModel::load(
            "PP-OCR detection model",
            path,
            &[TensorSpec::new("x", f, &[None, Some(3), None, None])],
            &[],
            runtime,
        )?;
        Ok(TextDetector { model, input: "x".into(), output: String::new(), config })
    }

    /// Text boxes in `image`.
    pub fn detect(&mut self, image: &RgbImage) -> Result<Vec<TextBox>, OnnxError> {
        let (w, h) = input_size(&self.config, image.width, image.height);
        let pixels = preprocess(image, w, h);
        let input = self.model.tensor(&self.input, &[1, 3, h, w], &pixels)?;
        let what = self.model.what().to_string();
        let name = self.input.clone();
        let output_name = self.output.clone();
        let outputs = self.model.run(vec![(name.as_str(), input)])?;
        let first = if output_name.is_empty() {
            outputs.keys().next().map(str::to_string).unwrap_or_default()
        } else {
            output_name
        };
        let (shape, prob) = output_f32(&what, &outputs, &first)?;
        if shape != [1, 1, h, w] {
            return Err(OnnxError::Output {
                what,
                name: first,
                reason: format!("shape {shape:?}, expected [1, 1, {h}, {w}]"),
            });
        }
        Ok(boxes_from_map(&prob, w, h, image.width, image.height, &self.config))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_round_to_multiples_of_32() {
        let c = DetectorConfig::default();
        assert_eq!(input_size(&c, 640, 480), (640, 480));
        assert_eq!(input_size(&c, 1280, 720), (640, 352));
        let min = DetectorConfig { limit_side_len: 736, limit_type: LimitType::Min, ..c };
        // RapidOCR's default on 640 x 480: ratio 736 / 480 -> 981 x 736 -> 992 x 736.
        assert_eq!(input_size(&min, 640, 480), (992, 736));
    }

    #[test]
    fn a_bright_block_becomes_one_grown_box() {
        let (w, h) = (64, 32);
        let mut prob = vec![0.0f32; w * h];
        for y in 10..20 {
            for x in 8..50 {
                prob[y * w + x] = 0.9;
            }
        }
        let boxes = boxes_from_map(&prob, w, h, 128, 64, &DetectorConfig::default());
        assert_eq!(boxes.len(), 1);
        let b = &boxes[0];
        // Scored over the dilated region's rectangle (43 x 11 pixels, 42 x 10 of them 0.9).
        assert!((b.score - 0.9 * 420.0 / 473.0).abs() < 1e-4, "{}", b.score);
        // Region 8..=50 x 10..=20 after dilation: 42 x 10 through pixel centres,
        // grown by 420 * 1.6 / 104 = 6.46 per side, then doubled to the frame.
        let (x0, y0, x1, y1) = (b.corners[0][0], b.corners[0][1], b.corners[2][0], b.corners[2][1]);
        assert!((x0 - 2.0 * (8.0 - 6.46)).abs() <= 1.0, "{:?}", b.corners);
        assert!((y0 - 2.0 * (10.0 - 6.46)).abs() <= 1.0, "{:?}", b.corners);
        assert!((x1 - 2.0 * (50.0 + 6.46)).abs() <= 1.0, "{:?}", b.corners);
        assert!((y1 - 2.0 * (20.0 + 6.46)).abs() <= 1.0, "{:?}", b.corners);
    }

    #[test]
    fn faint_and_tiny_regions_are_dropped() {
        let (w, h) = (32, 32);
        let mut prob = vec![0.0f32; w * h];
        prob[5 * w + 5] = 0.9; // a single pixel: too small
        for y in 15..25 {
            for x in 5..25 {
                prob[y * w + x] = 0.4; // above thresh, below box_thresh
            }
        }
        assert!(boxes_from_map(&prob, w, h, 32, 32, &DetectorConfig::default()).is_empty());
    }
}
