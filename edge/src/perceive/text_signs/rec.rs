//! PP-OCR text recognition on ONNX Runtime: each text box is cut out upright (an affine
//! warp of its corners, turned a quarter when it is much taller than wide), resized to
//! height 48 and normalised (BGR, mean 0.5, std 0.5), padded to a common width, and
//! decoded with greedy CTC over the character list stored in the model's metadata.

use ort::value::TensorElementType;

use super::ctc::{charset_from_metadata, greedy_decode};
use super::det::TextBox;
use super::geometry::Point;
use crate::perceive::onnx::runtime::{OnnxError, OnnxModel, RuntimeConfig, TensorSpec, output_f32};
use crate::perceive::raster::RgbImage;

/// Recogniser input height.
pub const REC_HEIGHT: usize = 48;
/// Narrowest padded width (PaddleOCR's 320 for height 48).
pub const REC_MIN_WIDTH: usize = 320;
/// Widest crop accepted, as a multiple of the height.
pub const REC_MAX_RATIO: f64 = 25.0;

/// An upright crop: interleaved RGB `f32`.
#[derive(Debug, Clone, PartialEq)]
pub struct Crop {
    pub width: usize,
    pub height: usize,
    pub data: Vec<f32>,
}

fn sample(image: &RgbImage, x: f64, y: f64, out: &mut [f32]) {
    let x = x.clamp(0.0, (image.width - 1) as f64);
    let y = y.clamp(0.0, (image.height - 1) as f64);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(image.width - 1), (y0 + 1).min(image.height - 1));
    let (fx, fy) = ((x - x0 as f64) as f32, (y - y0 as f64) as f32);
    let px =
        |xx: usize, yy: usize, c: usize| f32::from(image.data[(yy * image.width + xx) * 3 + c]);
    for (c, o) in out.iter_mut().enumerate() {
        let top = px(x0, y0, c) * (1.0 - fx) + px(x1, y0, c) * fx;
        let bottom = px(x0, y1, c) * (1.0 - fx) + px(x1, y1, c) * fx;
        *o = top * (1.0 - fy) + bottom * fy;
    }
}

/// The region inside `corners` (tl, tr, br, bl) warped upright; a crop at least 1.5
/// times taller than wide is turned 90 degrees (vertical text read left to right).
pub fn crop(image: &RgbImage, corners: &[Point; 4]) -> Option<Crop> {
    let d = |a: Point, b: Point| (a[0] - b[0]).hypot(a[1] - b[1]);
    let w = d(corners[0], corners[1]).max(d(corners[3], corners[2])) as usize;
    let h = d(corners[0], corners[3]).max(d(corners[1], corners[2])) as usize;
    if w < 2 || h < 2 {
        return None;
    }
    let (o, u, v) = (corners[0], corners[1], corners[3]);
    let mut data = vec![0.0f32; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (x as f64 / w as f64, y as f64 / h as f64);
            let sx = o[0] + (u[0] - o[0]) * a + (v[0] - o[0]) * b;
            let sy = o[1] + (u[1] - o[1]) * a + (v[1] - o[1]) * b;
            sample(image, sx, sy, &mut data[(y * w + x) * 3..(y * w + x) * 3 + 3]);
        }
    }
    let mut c = Crop { width: w, height: h, data };
    if h as f64 / w as f64 >= 1.5 {
        // Rotate 90 degrees counter-clockwise.
        let mut rot = vec![0.0f32; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                let (nx, ny) = (y, w - 1 - x);
                rot[(ny * h + nx) * 3..(ny * h + nx) * 3 + 3]
                    .copy_from_slice(&c.data[(y * w + x) * 3..(y * w + x) * 3 + 3]);
            }
        }
        c = Crop { width: h, height: w, data: rot };
    }
    Some(c)
}

/// Batch input `n x 3 x 48 x width` for `crops`, and that width: each crop resized to
/// height 48 keeping its aspect (at most the batch width), normalised in BGR order,
/// zero-padded on the right.
pub fn batch_input(crops: &[Crop]) -> (Vec<f32>, usize) {
    let max_ratio = crops
        .iter()
        .map(|c| c.width as f64 / c.height as f64)
        .fold(REC_MIN_WIDTH as f64 / REC_HEIGHT as f64, f64::max)
        .min(REC_MAX_RATIO);
    let width = (REC_HEIGHT as f64 * max_ratio) as usize;
    let plane = REC_HEIGHT * width;
    let mut out = vec![0.0f32; crops.len() * 3 * plane];
    for (n, c) in crops.iter().enumerate() {
        let rw = ((REC_HEIGHT as f64 * c.width as f64 / c.height as f64).ceil() as usize)
            .clamp(1, width);
        let resized = crate::perceive::raster::resize_bilinear(
            &c.data, c.width, c.height, 3, rw, REC_HEIGHT, rw, REC_HEIGHT,
        );
        let base = n * 3 * plane;
        for y in 0..REC_HEIGHT {
            for x in 0..rw {
                let px = &resized[(y * rw + x) * 3..(y * rw + x) * 3 + 3];
                for (plane_i, ch) in [2usize, 1, 0].into_iter().enumerate() {
                    out[base + plane_i * plane + y * width + x] = (px[ch] / 255.0 - 0.5) / 0.5;
                }
            }
        }
    }
    (out, width)
}

/// A line of text read in one box.
#[derive(Debug, Clone, PartialEq)]
pub struct TextLine {
    pub text: String,
    pub confidence: f32,
    pub corners: [Point; 4],
    pub det_score: f32,
}

/// The recognition model and its character list.
pub struct TextRecognizer {
    model: OnnxModel,
    charset: Vec<String>,
}

impl TextRecognizer {
    /// Loads the model; its `character` metadata must list the characters.
    pub fn load(path: &std::path::Path, runtime: &RuntimeConfig) -> Result<Self, OnnxError> {
        let f = TensorElementType::Float32;
        let model = OnnxModel::load(
            "PP-OCR recognition model",
            path,
            &[TensorSpec::new("x", f, &[None, Some(3), None, None])],
            &[],
            runtime,
        )?;
        let characters = model.metadata("character").ok_or_else(|| OnnxError::Signature {
            what: model.what().to_string(),
            path: path.to_path_buf(),
            reason: "no `character` list in the model metadata".into(),
        })?;
        Ok(TextRecognizer { charset: charset_from_metadata(&characters), model })
    }

    pub fn charset(&self) -> &[String] {
        &self.charset
    }

    /// Reads every box (one batch); lines scoring below `min_confidence` are dropped.
    pub fn read(
        &mut self,
        image: &RgbImage,
        boxes: &[TextBox],
        min_confidence: f32,
    ) -> Result<Vec<TextLine>, OnnxError> {
        let mut crops = Vec::new();
        let mut kept = Vec::new();
        for b in boxes {
            if let Some(c) = crop(image, &b.corners) {
                crops.push(c);
                kept.push(b);
            }
        }
        if crops.is_empty() {
            return Ok(Vec::new());
        }
        let (input, width) = batch_input(&crops);
        let tensor = self.model.tensor("x", &[crops.len(), 3, REC_HEIGHT, width], &input)?;
        let what = self.model.what().to_string();
        let outputs = self.model.run(vec![("x", tensor)])?;
        let name = outputs.keys().next().map(str::to_string).unwrap_or_default();
        let (shape, probs) = output_f32(&what, &outputs, &name)?;
        if shape.len() != 3 || shape[0] != crops.len() || shape[2] != self.charset.len() {
            return Err(OnnxError::Output {
                what,
                name,
                reason: format!(
                    "shape {shape:?}, expected [{}, steps, {}] (classes = characters + blank + space)",
                    crops.len(),
                    self.charset.len()
                ),
            });
        }
        let per = shape[1] * shape[2];
        let mut lines = Vec::new();
        for (i, b) in kept.iter().enumerate() {
            let (text, confidence) =
                greedy_decode(&probs[i * per..(i + 1) * per], shape[2], &self.charset);
            if confidence >= min_confidence && !text.trim().is_empty() {
                lines.push(TextLine { text, confidence, corners: b.corners, det_score: b.score });
            }
        }
        Ok(lines)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crop_of_an_axis_aligned_box_copies_pixels() {
        let data: Vec<u8> = (0..10 * 6).flat_map(|i| [i as u8, 0, 0]).collect();
        let img = RgbImage::new(10, 6, data).unwrap();
        let c = crop(&img, &[[2.0, 1.0], [8.0, 1.0], [8.0, 4.0], [2.0, 4.0]]).unwrap();
        assert_eq!((c.width, c.height), (6, 3));
        assert_eq!(c.data[0], 12.0); // pixel (2, 1)
        assert_eq!(c.data[(2 * 6 + 5) * 3], 37.0); // pixel (7, 3)
    }

    #[test]
    fn tall_crops_are_turned() {
        let img = RgbImage::new(10, 30, vec![9; 900]).unwrap();
        let c = crop(&img, &[[1.0, 1.0], [6.0, 1.0], [6.0, 25.0], [1.0, 25.0]]).unwrap();
        assert_eq!((c.width, c.height), (24, 5));
    }

    #[test]
    fn batch_width_follows_the_widest_crop() {
        let wide = Crop { width: 480, height: 24, data: vec![255.0; 480 * 24 * 3] };
        let small = Crop { width: 24, height: 24, data: vec![0.0; 24 * 24 * 3] };
        let (input, width) = batch_input(&[wide, small]);
        assert_eq!(width, 960);
        let plane = 48 * width;
        assert_eq!(input.len(), 2 * 3 * plane);
        assert_eq!(input[0], 1.0); // white -> +1
        let second = 3 * plane;
        assert_eq!(input[second], -1.0); // black -> -1
        assert_eq!(input[second + 100], 0.0); // padding past its 48 columns
    }
}
