//! EdgeSAM on ONNX Runtime: the encoder embeds the frame once (longest side resized to
//! 1024, SAM pixel normalisation, zero padding); the prompt decoder turns each box
//! (two corner points labelled 2 and 3) into candidate masks and scores; the best mask
//! is upsampled to the padded input, cropped, resized to the frame and thresholded
//! (defined here over the whole frame, computed by `mask_upsample` over its support).

use ort::value::TensorElementType;

use super::manifest::SamManifest;
use super::runtime::{OnnxError, OnnxModel, RuntimeConfig, TensorSpec, output_f32};
use crate::perceive::raster::{RgbImage, normalise_planar, resize_bilinear};

/// The encoder's input: planar `3 x size x size`, the frame resized to
/// `resized_w x resized_h` in the top-left corner, zeros elsewhere.
#[derive(Debug, Clone, PartialEq)]
pub struct SamImage {
    pub pixels: Vec<f32>,
    pub size: usize,
    pub resized_w: usize,
    pub resized_h: usize,
    pub frame_w: usize,
    pub frame_h: usize,
}

/// Image embeddings with their shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Embeddings {
    pub shape: Vec<usize>,
    pub data: Vec<f32>,
}

/// The decoder's answer for one box: the chosen candidate and its low-resolution logits.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxMask {
    pub choice: usize,
    pub score: f32,
    pub low_res: Vec<f32>,
    pub low_w: usize,
    pub low_h: usize,
}

/// `(width, height)` after resizing the longest side of `w x h` to `size`.
pub fn resized_size(w: usize, h: usize, size: usize) -> (usize, usize) {
    let scale = size as f64 / w.max(h) as f64;
    ((w as f64 * scale + 0.5) as usize, (h as f64 * scale + 0.5) as usize)
}

/// The encoder input for `image`.
pub fn preprocess(image: &RgbImage, manifest: &SamManifest) -> SamImage {
    let size = manifest.image_size;
    let (rw, rh) = resized_size(image.width, image.height, size);
    let resized = image.resized_f32(rw, rh);
    let planes = normalise_planar(&resized, rw * rh, 1.0, manifest.mean, manifest.std);
    let mut pixels = vec![0.0f32; 3 * size * size];
    for c in 0..3 {
        for y in 0..rh {
            let src = &planes[c * rw * rh + y * rw..c * rw * rh + (y + 1) * rw];
            let dst = c * size * size + y * size;
            pixels[dst..dst + rw].copy_from_slice(src);
        }
    }
    SamImage {
        pixels,
        size,
        resized_w: rw,
        resized_h: rh,
        frame_w: image.width,
        frame_h: image.height,
    }
}

/// The box prompt in encoder-input coordinates: corners `(x0, y0)`, `(x1, y1)` with
/// labels 2 (top-left) and 3 (bottom-right).
pub fn box_prompt(bbox: &[f64; 4], image: &SamImage) -> ([f32; 4], [f32; 2]) {
    let sx = image.resized_w as f64 / image.frame_w as f64;
    let sy = image.resized_h as f64 / image.frame_h as f64;
    (
        [
            (bbox[0] * sx) as f32,
            (bbox[1] * sy) as f32,
            (bbox[2] * sx) as f32,
            (bbox[3] * sy) as f32,
        ],
        [2.0, 3.0],
    )
}

/// Low-resolution mask logits to a frame mask (1 inside): bilinear to the padded input
/// size, cropped to the resized frame, bilinear to the frame, `> threshold`.
///
/// The definition, over the whole frame; the pipeline uses
/// [`MaskUpsampler`](super::mask_upsample::MaskUpsampler), which gives the same pixels.
/// Kept as the reference for tests and as the baseline of `lac-bench perceive`.
#[doc(hidden)]
pub fn reference_mask_to_frame(mask: &BoxMask, image: &SamImage, threshold: f32) -> Vec<u8> {
    let up = resize_bilinear(
        &mask.low_res,
        mask.low_w,
        mask.low_h,
        1,
        image.size,
        image.size,
        image.resized_w,
        image.resized_h,
    );
    let full = resize_bilinear(
        &up,
        image.resized_w,
        image.resized_h,
        1,
        image.frame_w,
        image.frame_h,
        image.frame_w,
        image.frame_h,
    );
    full.iter().map(|&v| u8::from(v > threshold)).collect()
}

/// EdgeSAM encoder + decoder sessions.
pub struct EdgeSam {
    encoder: OnnxModel,
    decoder: OnnxModel,
    manifest: SamManifest,
}

impl EdgeSam {
    /// Loads both models named in `manifest` (paths already resolved).
    pub fn load(manifest: &SamManifest, runtime: &RuntimeConfig) -> Result<Self, OnnxError> {
        let m = manifest;
        let f = TensorElementType::Float32;
        let s = m.image_size as i64;
        let encoder = OnnxModel::load(
            "EdgeSAM encoder",
            &m.encoder,
            &[TensorSpec::new(&m.inputs.image, f, &[Some(1), Some(3), Some(s), Some(s)])],
            &[TensorSpec::new(&m.outputs.image_embeddings, f, &[Some(1), None, None, None])],
            runtime,
        )?;
        let decoder = OnnxModel::load(
            "EdgeSAM decoder",
            &m.decoder,
            &[
                TensorSpec::new(&m.inputs.image_embeddings, f, &[Some(1), None, None, None]),
                TensorSpec::new(&m.inputs.point_coords, f, &[Some(1), None, Some(2)]),
                TensorSpec::new(&m.inputs.point_labels, f, &[Some(1), None]),
            ],
            &[
                TensorSpec::new(&m.outputs.scores, f, &[Some(1), None]),
                TensorSpec::new(&m.outputs.masks, f, &[Some(1), None, None, None]),
            ],
            runtime,
        )?;
        Ok(EdgeSam { encoder, decoder, manifest: m.clone() })
    }

    pub fn manifest(&self) -> &SamManifest {
        &self.manifest
    }

    /// The encoder input for `image`.
    pub fn preprocess(&self, image: &RgbImage) -> SamImage {
        preprocess(image, &self.manifest)
    }

    /// Runs the encoder once for the frame.
    pub fn encode(&mut self, image: &SamImage) -> Result<Embeddings, OnnxError> {
        let name = self.manifest.inputs.image.clone();
        let input = self.encoder.tensor(&name, &[1, 3, image.size, image.size], &image.pixels)?;
        let what = self.encoder.what().to_string();
        let out_name = self.manifest.outputs.image_embeddings.clone();
        let outputs = self.encoder.run(vec![(name.as_str(), input)])?;
        let (shape, data) = output_f32(&what, &outputs, &out_name)?;
        if shape.len() != 4 || shape[0] != 1 {
            return Err(OnnxError::Output {
                what,
                name: out_name,
                reason: format!("shape {shape:?}, expected [1, C, H, W]"),
            });
        }
        Ok(Embeddings { shape, data })
    }

    /// Runs the decoder for one box and keeps the best-scoring candidate mask.
    pub fn decode_box(
        &mut self,
        embeddings: &Embeddings,
        image: &SamImage,
        bbox: &[f64; 4],
    ) -> Result<BoxMask, OnnxError> {
        let (coords, labels) = box_prompt(bbox, image);
        let names = self.manifest.inputs.clone();
        let inputs = vec![
            (
                names.image_embeddings.as_str(),
                self.decoder.tensor(
                    &names.image_embeddings,
                    &embeddings.shape,
                    &embeddings.data,
                )?,
            ),
            (
                names.point_coords.as_str(),
                self.decoder.tensor(&names.point_coords, &[1, 2, 2], &coords)?,
            ),
            (
                names.point_labels.as_str(),
                self.decoder.tensor(&names.point_labels, &[1, 2], &labels)?,
            ),
        ];
        let what = self.decoder.what().to_string();
        let (scores_name, masks_name) =
            (self.manifest.outputs.scores.clone(), self.manifest.outputs.masks.clone());
        let outputs = self.decoder.run(inputs)?;
        let (sshape, scores) = output_f32(&what, &outputs, &scores_name)?;
        let (mshape, masks) = output_f32(&what, &outputs, &masks_name)?;
        let candidates = sshape.get(1).copied().unwrap_or(0);
        if sshape.len() != 2
            || candidates == 0
            || mshape.len() != 4
            || mshape[..2] != [1, candidates]
            || mshape[2] == 0
            || mshape[3] == 0
        {
            return Err(OnnxError::Output {
                what,
                name: masks_name,
                reason: format!(
                    "scores {sshape:?} and masks {mshape:?}, expected [1, M] and [1, M, H, W]"
                ),
            });
        }
        let (low_h, low_w) = (mshape[2], mshape[3]);
        let mut choice = 0;
        for (i, s) in scores.iter().enumerate() {
            if *s > scores[choice] {
                choice = i;
            }
        }
        let plane = low_w * low_h;
        Ok(BoxMask {
            choice,
            score: scores[choice],
            low_res: masks[choice * plane..(choice + 1) * plane].to_vec(),
            low_w,
            low_h,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_side_becomes_the_input_size() {
        assert_eq!(resized_size(640, 480, 1024), (1024, 768));
        assert_eq!(resized_size(480, 640, 1024), (768, 1024));
        assert_eq!(resized_size(1000, 333, 1024), (1024, 341));
    }

    #[test]
    fn preprocessing_pads_with_zeros_after_normalising() {
        let img = RgbImage::new(4, 2, vec![200; 24]).unwrap();
        let m = SamManifest { image_size: 64, ..SamManifest::default() };
        let s = preprocess(&img, &m);
        assert_eq!((s.resized_w, s.resized_h), (64, 32));
        let red = (200.0 - 123.675) / 58.395;
        assert!((s.pixels[0] - red).abs() < 1e-5);
        assert_eq!(s.pixels[40 * 64], 0.0); // row 40 is padding
    }

    #[test]
    fn box_mask_upsamples_to_the_frame() {
        // A 4x4 logit map, positive in the left half, on a 2:1 frame padded to 8x8.
        let low = BoxMask {
            choice: 0,
            score: 1.0,
            low_res: (0..16).map(|i| if i % 4 < 2 { 1.0 } else { -1.0 }).collect(),
            low_w: 4,
            low_h: 4,
        };
        let image = SamImage {
            pixels: vec![],
            size: 8,
            resized_w: 8,
            resized_h: 4,
            frame_w: 16,
            frame_h: 8,
        };
        let m = reference_mask_to_frame(&low, &image, 0.0);
        assert_eq!(m.len(), 128);
        for y in 0..8 {
            assert_eq!(&m[y * 16..y * 16 + 8], &[1; 8]);
            assert_eq!(&m[y * 16 + 8..y * 16 + 16], &[0; 8]);
        }
    }
}
