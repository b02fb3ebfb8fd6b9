//! Pixel operations shared by the model backends: a frame's colour image as RGB8,
//! bilinear resizing with half-pixel centres and edge clamping (as OpenCV's and
//! PyTorch's linear resize without antialiasing), computed in `f32`.

use lac_shared::{
    CameraIntrinsics, ColorEncoding, ColorImage, DepthImage, FrameHeader, Pose3, RgbdFrame,
};

use super::PerceiveError;

/// Row-major RGB8 pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct RgbImage {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

impl RgbImage {
    /// Checks that `data` holds `width x height x 3` bytes.
    pub fn new(width: usize, height: usize, data: Vec<u8>) -> Result<Self, String> {
        if width == 0 || height == 0 {
            return Err(format!("image is {width}x{height}"));
        }
        if data.len() != width * height * 3 {
            return Err(format!(
                "{width}x{height} RGB needs {} bytes, got {}",
                width * height * 3,
                data.len()
            ));
        }
        Ok(RgbImage { width, height, data })
    }

    /// Decodes a frame's colour image (RGB8 or JPEG).
    pub fn from_color(color: &ColorImage, backend: &'static str) -> Result<Self, PerceiveError> {
        let bad = |reason: String| PerceiveError::Backend {
            backend,
            reason: format!("colour image: {reason}"),
        };
        let (w, h) = (color.width as usize, color.height as usize);
        match color.encoding {
            ColorEncoding::Rgb8 => RgbImage::new(w, h, color.data.clone()).map_err(bad),
            ColorEncoding::Jpeg => {
                let img =
                    image::load_from_memory_with_format(&color.data, image::ImageFormat::Jpeg)
                        .map_err(|e| bad(format!("JPEG: {e}")))?
                        .to_rgb8();
                if (img.width() as usize, img.height() as usize) != (w, h) {
                    return Err(bad(format!(
                        "JPEG is {}x{}, the frame declares {w}x{h}",
                        img.width(),
                        img.height()
                    )));
                }
                RgbImage::new(w, h, img.into_raw()).map_err(bad)
            }
        }
    }

    /// The image resized to `out_w x out_h`, interleaved RGB `f32` in 0..255.
    pub fn resized_f32(&self, out_w: usize, out_h: usize) -> Vec<f32> {
        let src: Vec<f32> = self.data.iter().map(|&v| f32::from(v)).collect();
        resize_bilinear(&src, self.width, self.height, 3, out_w, out_h, out_w, out_h)
    }
}

/// Source indices and weights of a half-pixel bilinear resize along one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisWeights {
    pub lo: Vec<usize>,
    pub hi: Vec<usize>,
    pub frac: Vec<f32>,
}

/// Weights for resizing `n_in` samples to `n_out`, keeping only the first `keep`
/// outputs: source position `(i + 0.5) n_in / n_out - 0.5`, clamped to the edge.
pub fn axis_weights(n_in: usize, n_out: usize, keep: usize) -> AxisWeights {
    let scale = n_in as f64 / n_out as f64;
    let last = n_in.saturating_sub(1) as f64;
    let mut w = AxisWeights {
        lo: Vec::with_capacity(keep),
        hi: Vec::with_capacity(keep),
        frac: Vec::with_capacity(keep),
    };
    for i in 0..keep.min(n_out) {
        let src = ((i as f64 + 0.5) * scale - 0.5).clamp(0.0, last);
        let lo = src.floor() as usize;
        w.lo.push(lo);
        w.hi.push((lo + 1).min(n_in - 1));
        w.frac.push((src - lo as f64) as f32);
    }
    w
}

/// Bilinear resize of an interleaved `w x h x channels` image to `out_w x out_h`,
/// returning only the top-left `keep_w x keep_h` of the result (a crop at no extra cost).
/// Separable: source rows are first interpolated horizontally, then pairs of those rows
/// vertically, which is the same arithmetic as interpolating each output pixel at once.
#[allow(clippy::too_many_arguments)]
pub fn resize_bilinear(
    src: &[f32],
    w: usize,
    h: usize,
    channels: usize,
    out_w: usize,
    out_h: usize,
    keep_w: usize,
    keep_h: usize,
) -> Vec<f32> {
    let xs = axis_weights(w, out_w, keep_w);
    let ys = axis_weights(h, out_h, keep_h);
    let (kw, kh) = (xs.lo.len(), ys.lo.len());
    let row_len = kw * channels;
    let rows_needed = ys.hi.iter().copied().max().map_or(0, |m| m + 1);
    // Horizontal pass over the source rows the vertical pass reads.
    let mut rows = vec![0.0f32; rows_needed * row_len];
    let stride = w * channels;
    for (y, row) in rows.chunks_exact_mut(row_len.max(1)).enumerate().take(rows_needed) {
        let line = &src[y * stride..(y + 1) * stride];
        for ox in 0..kw {
            let (c0, c1, fx) = (xs.lo[ox] * channels, xs.hi[ox] * channels, xs.frac[ox]);
            let gx = 1.0 - fx;
            for c in 0..channels {
                row[ox * channels + c] = line[c0 + c] * gx + line[c1 + c] * fx;
            }
        }
    }
    let mut out = vec![0.0f32; kh * row_len];
    for (oy, row_out) in out.chunks_exact_mut(row_len.max(1)).enumerate().take(kh) {
        let top = &rows[ys.lo[oy] * row_len..(ys.lo[oy] + 1) * row_len];
        let bottom = &rows[ys.hi[oy] * row_len..(ys.hi[oy] + 1) * row_len];
        let (fy, gy) = (ys.frac[oy], 1.0 - ys.frac[oy]);
        for ((o, t), b) in row_out.iter_mut().zip(top).zip(bottom) {
            *o = t * gy + b * fy;
        }
    }
    out
}

/// Interleaved RGB `f32` to planar (CHW) `(v * scale - mean[c]) / std[c]`; `scale` is
/// applied as a division by `divisor` to match the reference arithmetic exactly.
pub fn normalise_planar(
    interleaved: &[f32],
    pixels: usize,
    divisor: f32,
    mean: [f32; 3],
    std: [f32; 3],
) -> Vec<f32> {
    let mut out = vec![0.0f32; pixels * 3];
    for (i, px) in interleaved.chunks_exact(3).enumerate().take(pixels) {
        for c in 0..3 {
            out[c * pixels + i] = (px[c] / divisor - mean[c]) / std[c];
        }
    }
    out
}

/// A still image as a frame for the perception backends (`lac-edge segment`,
/// `lac-bench perceive`): the colour image with no depth, identity poses and a 1.2 rad
/// field of view.
pub fn still_frame(image: image::RgbImage, robot_id: &str) -> RgbdFrame {
    let (w, h) = (image.width(), image.height());
    RgbdFrame {
        header: FrameHeader {
            robot_id: robot_id.into(),
            seq: 0,
            stamp: 0.0,
            intrinsics: CameraIntrinsics::from_hfov(w, h, 1.2),
            camera_to_base: Pose3::identity(),
            base_in_world: Pose3::identity(),
        },
        color: ColorImage::rgb8(w, h, image.into_raw()),
        depth: DepthImage::millimetres(w, h, vec![0; (w * h) as usize]),
        labels: None,
        annotations: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn identity_resize_keeps_values() {
        let src: Vec<f32> = (0..12).map(|v| v as f32).collect();
        assert_eq!(resize_bilinear(&src, 4, 3, 1, 4, 3, 4, 3), src);
    }

    #[test]
    fn doubling_interpolates_at_quarter_positions() {
        // 0, 4 doubled: outputs sample -0.25 (clamped), 0.25, 0.75, 1.25 (clamped).
        let out = resize_bilinear(&[0.0, 4.0], 2, 1, 1, 4, 1, 4, 1);
        assert_eq!(out, vec![0.0, 1.0, 3.0, 4.0]);
    }

    #[test]
    fn rgb_sizes_are_checked() {
        assert!(RgbImage::new(2, 2, vec![0; 11]).is_err());
        assert!(RgbImage::new(0, 2, vec![]).is_err());
        assert!(RgbImage::new(2, 2, vec![0; 12]).is_ok());
    }

    proptest! {
        /// A linear ramp stays linear inside (bilinear reproduces affine functions).
        #[test]
        fn resize_reproduces_linear_ramps(w in 2usize..20, h in 2usize..20, ow in 1usize..40, oh in 1usize..40) {
            let src: Vec<f32> = (0..w * h).map(|i| (i % w) as f32 * 2.0 + (i / w) as f32).collect();
            let out = resize_bilinear(&src, w, h, 1, ow, oh, ow, oh);
            for oy in 0..oh {
                for ox in 0..ow {
                    let sx = ((ox as f64 + 0.5) * w as f64 / ow as f64 - 0.5).clamp(0.0, (w - 1) as f64);
                    let sy = ((oy as f64 + 0.5) * h as f64 / oh as f64 - 0.5).clamp(0.0, (h - 1) as f64);
                    let expected = sx * 2.0 + sy;
                    prop_assert!((f64::from(out[oy * ow + ox]) - expected).abs() < 1e-3);
                }
            }
        }

        /// Cropping the output equals resizing fully then cutting.
        #[test]
        fn crop_equals_cut(w in 1usize..12, h in 1usize..12, ow in 1usize..30, oh in 1usize..30, kw in 1usize..30, kh in 1usize..30) {
            let src: Vec<f32> = (0..w * h * 2).map(|i| (i * 7 % 13) as f32).collect();
            let (kw, kh) = (kw.min(ow), kh.min(oh));
            let full = resize_bilinear(&src, w, h, 2, ow, oh, ow, oh);
            let crop = resize_bilinear(&src, w, h, 2, ow, oh, kw, kh);
            for y in 0..kh {
                for x in 0..kw * 2 {
                    prop_assert_eq!(crop[y * kw * 2 + x], full[y * ow * 2 + x]);
                }
            }
        }
    }
}
