//! EdgeSAM box masks to frame masks over only the pixels that can be set: the same two
//! bilinear resizes and threshold as the full-frame definition
//! ([`reference_mask_to_frame`](super::edge_sam::reference_mask_to_frame)), evaluated over
//! the frame rectangle whose interpolation reads a logit able to pass the threshold.

use thiserror::Error;

use super::edge_sam::{BoxMask, SamImage};
use crate::perceive::raster::axis_weights;

/// A half-open pixel rectangle, columns `x0..x1` and rows `y0..y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PixelRect {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl PixelRect {
    pub fn width(&self) -> usize {
        self.x1.saturating_sub(self.x0)
    }

    pub fn height(&self) -> usize {
        self.y1.saturating_sub(self.y0)
    }

    pub fn is_empty(&self) -> bool {
        self.width() == 0 || self.height() == 0
    }

    pub fn contains(&self, x: usize, y: usize) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }
}

/// A `frame_w x frame_h` mask (1 inside) held as the rectangle that can contain ones,
/// row-major; every pixel outside `rect` is 0.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MaskCrop {
    pub frame_w: usize,
    pub frame_h: usize,
    pub rect: PixelRect,
    pub pixels: Vec<u8>,
}

impl MaskCrop {
    /// The all-zero mask of a `frame_w x frame_h` frame.
    pub fn empty(frame_w: usize, frame_h: usize) -> Self {
        MaskCrop { frame_w, frame_h, rect: PixelRect::default(), pixels: Vec::new() }
    }

    /// The pixel at `(x, y)`, 0 outside the frame.
    pub fn get(&self, x: usize, y: usize) -> u8 {
        if !self.rect.contains(x, y) {
            return 0;
        }
        let i = (y - self.rect.y0) * self.rect.width() + (x - self.rect.x0);
        self.pixels.get(i).copied().unwrap_or(0)
    }

    /// Pixels set to 1.
    pub fn count_ones(&self) -> usize {
        self.pixels.iter().filter(|&&p| p != 0).count()
    }

    /// The whole frame mask, row-major.
    pub fn to_frame(&self) -> Vec<u8> {
        let mut frame = vec![0u8; self.frame_w * self.frame_h];
        self.or_into(&mut frame);
        frame
    }

    /// ORs the mask into a row-major frame mask of the same size, touching only `rect`.
    pub fn or_into(&self, frame: &mut [u8]) {
        let width = self.rect.width();
        if width == 0 || self.frame_w == 0 {
            return;
        }
        let rows = frame.chunks_exact_mut(self.frame_w).skip(self.rect.y0);
        for (row, src) in rows.zip(self.pixels.chunks_exact(width)) {
            if let Some(dst) = row.get_mut(self.rect.x0..self.rect.x1) {
                dst.iter_mut().zip(src).for_each(|(d, s)| *d |= s);
            }
        }
    }
}

/// Why a mask cannot be upsampled.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MaskUpsampleError {
    #[error(
        "mask upsampling geometry: logits {low_w}x{low_h}, encoder input {size}, resized frame {resized_w}x{resized_h}, frame {frame_w}x{frame_h} (all sizes must be positive and the resized frame within the input)"
    )]
    Geometry {
        low_w: usize,
        low_h: usize,
        size: usize,
        resized_w: usize,
        resized_h: usize,
        frame_w: usize,
        frame_h: usize,
    },
    #[error("mask logits {got_w}x{got_h} with {len} values, expected {want_w}x{want_h}")]
    Shape { got_w: usize, got_h: usize, len: usize, want_w: usize, want_h: usize },
}

/// First and last index, inclusive.
type Span = (usize, usize);

/// One resize along one axis: for each output, its two source samples and weights, with
/// the left weight `rest = 1 - frac` computed as the reference computes it.
#[derive(Debug, Clone)]
struct Taps {
    lo: Vec<usize>,
    hi: Vec<usize>,
    frac: Vec<f32>,
    rest: Vec<f32>,
}

impl Taps {
    fn new(n_in: usize, n_out: usize, keep: usize) -> Self {
        let w = axis_weights(n_in, n_out, keep);
        let rest = w.frac.iter().map(|&f| 1.0 - f).collect();
        Taps { lo: w.lo, hi: w.hi, frac: w.frac, rest }
    }

    /// Smallest and largest source sample read by outputs `start..end` (non-empty).
    fn source_span(&self, start: usize, end: usize) -> (usize, usize) {
        let lo = self.lo[start..end].iter().copied().min().unwrap_or(0);
        let hi = self.hi[start..end].iter().copied().max().unwrap_or(0);
        (lo, hi)
    }
}

/// Both resizes along one axis (logits to the resized frame inside the padded encoder
/// input, then to the frame) and, per frame pixel, the span of logits it reads.
#[derive(Debug, Clone)]
struct Axis {
    to_input: Taps,
    to_frame: Taps,
    reads_first: Vec<usize>,
    reads_last: Vec<usize>,
}

impl Axis {
    fn new(low: usize, size: usize, resized: usize, frame: usize) -> Self {
        let to_input = Taps::new(low, size, resized);
        let to_frame = Taps::new(resized, frame, frame);
        let mut reads_first = Vec::with_capacity(frame);
        let mut reads_last = Vec::with_capacity(frame);
        for (&a, &b) in to_frame.lo.iter().zip(&to_frame.hi) {
            let taps = [to_input.lo[a], to_input.hi[a], to_input.lo[b], to_input.hi[b]];
            reads_first.push(taps.iter().copied().min().unwrap_or(0));
            reads_last.push(taps.iter().copied().max().unwrap_or(0));
        }
        Axis { to_input, to_frame, reads_first, reads_last }
    }

    /// One past the last logit any frame pixel reads.
    fn logits_read(&self) -> usize {
        self.reads_last.iter().copied().max().map_or(0, |m| m + 1)
    }

    /// The frame pixels `start..end` covering every pixel that reads a logit in
    /// `first..=last` (empty when none does).
    fn pixels_reading(&self, first: usize, last: usize) -> (usize, usize) {
        let reads = |o: &usize| self.reads_last[*o] >= first && self.reads_first[*o] <= last;
        let n = self.reads_first.len();
        match (0..n).find(reads) {
            Some(start) => (start, (0..n).rev().find(reads).map_or(start, |e| e + 1)),
            None => (0, 0),
        }
    }
}

/// Upsamples the low-resolution masks of one frame geometry; scratch buffers are kept
/// between masks.
#[derive(Debug, Clone)]
pub struct MaskUpsampler {
    low_w: usize,
    low_h: usize,
    size: usize,
    resized_w: usize,
    resized_h: usize,
    frame_w: usize,
    frame_h: usize,
    threshold: f32,
    active_above: f32,
    xs: Axis,
    ys: Axis,
    logit_rows: Vec<f32>,
    input_row: Vec<f32>,
    input_rows: Vec<f32>,
}

/// Logits at or below this bound cannot lift a bilinear value above `threshold`.
///
/// A bilinear value is `a * (1 - f) + b * f` rounded; with `a, b <= m` it is at most
/// `m + |m| * 4u` (u = 2^-24, the weights summing to 1 within u), so two resizes stay below
/// `m + |m| * 9u`, and `t - |t| * 2^-12` leaves a wide margin. `1e-30` covers the absolute
/// error of subnormal products; at `t = 0` a value of non-positive logits is never positive.
fn activity_bound(threshold: f32) -> f32 {
    let t = f64::from(threshold);
    (t - t.abs() * 2f64.powi(-12) - 1e-30) as f32
}

impl MaskUpsampler {
    /// For `low_w x low_h` logits of the encoder input described by `image`, `> threshold`.
    pub fn new(
        low_w: usize,
        low_h: usize,
        image: &SamImage,
        threshold: f32,
    ) -> Result<Self, MaskUpsampleError> {
        let (size, rw, rh, fw, fh) =
            (image.size, image.resized_w, image.resized_h, image.frame_w, image.frame_h);
        if [low_w, low_h, size, rw, rh, fw, fh].contains(&0) || rw > size || rh > size {
            return Err(MaskUpsampleError::Geometry {
                low_w,
                low_h,
                size,
                resized_w: rw,
                resized_h: rh,
                frame_w: fw,
                frame_h: fh,
            });
        }
        Ok(MaskUpsampler {
            low_w,
            low_h,
            size,
            resized_w: rw,
            resized_h: rh,
            frame_w: fw,
            frame_h: fh,
            threshold,
            active_above: activity_bound(threshold),
            xs: Axis::new(low_w, size, rw, fw),
            ys: Axis::new(low_h, size, rh, fh),
            logit_rows: Vec::new(),
            input_row: Vec::new(),
            input_rows: Vec::new(),
        })
    }

    /// Whether this upsampler is the one for `low_w x low_h` logits of `image`.
    pub fn fits(&self, low_w: usize, low_h: usize, image: &SamImage, threshold: f32) -> bool {
        (self.low_w, self.low_h, self.size, self.resized_w, self.resized_h)
            == (low_w, low_h, image.size, image.resized_w, image.resized_h)
            && (self.frame_w, self.frame_h) == (image.frame_w, image.frame_h)
            && self.threshold.to_bits() == threshold.to_bits()
    }

    pub fn frame_size(&self) -> (usize, usize) {
        (self.frame_w, self.frame_h)
    }

    /// The frame mask of `mask`, equal pixel for pixel to the full-frame definition.
    pub fn upsample(&mut self, mask: &BoxMask) -> Result<MaskCrop, MaskUpsampleError> {
        if (mask.low_w, mask.low_h) != (self.low_w, self.low_h)
            || mask.low_res.len() != self.low_w * self.low_h
        {
            return Err(MaskUpsampleError::Shape {
                got_w: mask.low_w,
                got_h: mask.low_h,
                len: mask.low_res.len(),
                want_w: self.low_w,
                want_h: self.low_h,
            });
        }
        let empty = MaskCrop::empty(self.frame_w, self.frame_h);
        let Some((cols, rows)) = self.active_logits(&mask.low_res) else {
            return Ok(empty);
        };
        let (ox0, ox1) = self.xs.pixels_reading(cols.0, cols.1);
        let (oy0, oy1) = self.ys.pixels_reading(rows.0, rows.1);
        let rect = PixelRect { x0: ox0, y0: oy0, x1: ox1, y1: oy1 };
        if rect.is_empty() {
            return Ok(empty);
        }
        let pixels = self.interpolate(&mask.low_res, rect);
        Ok(MaskCrop { rect, pixels, ..empty })
    }

    /// Column and row spans (inclusive) of the logits above the activity bound among those
    /// some frame pixel reads.
    fn active_logits(&self, logits: &[f32]) -> Option<(Span, Span)> {
        let bound = self.active_above;
        let (read_w, read_h) = (self.xs.logits_read(), self.ys.logits_read());
        let mut cols: Option<Span> = None;
        let mut rows: Option<Span> = None;
        for (y, line) in logits.chunks_exact(self.low_w).take(read_h).enumerate() {
            let line = &line[..read_w];
            if !line.iter().fold(false, |any, &v| any | (v > bound)) {
                continue;
            }
            let first = line.iter().position(|&v| v > bound).unwrap_or(0);
            let last = line.iter().rposition(|&v| v > bound).unwrap_or(first);
            cols = Some(cols.map_or((first, last), |(a, b)| (a.min(first), b.max(last))));
            rows = Some(rows.map_or((y, y), |(a, _)| (a, y)));
        }
        Some((cols?, rows?))
    }

    /// The thresholded bilinear values over `rect`, computed with the reference's
    /// arithmetic on only the samples the rectangle reads.
    fn interpolate(&mut self, logits: &[f32], rect: PixelRect) -> Vec<u8> {
        let (xs, ys) = (&self.xs, &self.ys);
        // Resized-frame columns and rows the rectangle reads, logit rows those rows read.
        let (rx0, rx1) = xs.to_frame.source_span(rect.x0, rect.x1);
        let (ry0, ry1) = ys.to_frame.source_span(rect.y0, rect.y1);
        let (ly0, ly1) = ys.to_input.source_span(ry0, ry1 + 1);
        let (n_rx, n_ox) = (rx1 - rx0 + 1, rect.width());

        // First resize, horizontal: the logit rows, at the resized columns.
        let (lo, hi) = (&xs.to_input.lo[rx0..=rx1], &xs.to_input.hi[rx0..=rx1]);
        let (frac, rest) = (&xs.to_input.frac[rx0..=rx1], &xs.to_input.rest[rx0..=rx1]);
        self.logit_rows.clear();
        self.logit_rows.resize((ly1 - ly0 + 1) * n_rx, 0.0);
        for (ly, out) in (ly0..=ly1).zip(self.logit_rows.chunks_exact_mut(n_rx)) {
            let line = &logits[ly * self.low_w..(ly + 1) * self.low_w];
            for ((((o, &a), &b), &f), &g) in out.iter_mut().zip(lo).zip(hi).zip(frac).zip(rest) {
                *o = line[a] * g + line[b] * f;
            }
        }

        // First resize, vertical, one resized row at a time, then the second resize's
        // horizontal pass on it.
        let (lo, hi) = (&xs.to_frame.lo[rect.x0..rect.x1], &xs.to_frame.hi[rect.x0..rect.x1]);
        let (frac, rest) =
            (&xs.to_frame.frac[rect.x0..rect.x1], &xs.to_frame.rest[rect.x0..rect.x1]);
        self.input_row.clear();
        self.input_row.resize(n_rx, 0.0);
        self.input_rows.clear();
        self.input_rows.resize((ry1 - ry0 + 1) * n_ox, 0.0);
        for (ry, out) in (ry0..=ry1).zip(self.input_rows.chunks_exact_mut(n_ox)) {
            let top = &self.logit_rows[(ys.to_input.lo[ry] - ly0) * n_rx..][..n_rx];
            let bottom = &self.logit_rows[(ys.to_input.hi[ry] - ly0) * n_rx..][..n_rx];
            let (f, g) = (ys.to_input.frac[ry], ys.to_input.rest[ry]);
            for ((u, &t), &b) in self.input_row.iter_mut().zip(top).zip(bottom) {
                *u = t * g + b * f;
            }
            let row = &self.input_row;
            for ((((o, &a), &b), &f), &g) in out.iter_mut().zip(lo).zip(hi).zip(frac).zip(rest) {
                *o = row[a - rx0] * g + row[b - rx0] * f;
            }
        }

        // Second resize, vertical, and the threshold.
        let mut pixels = vec![0u8; rect.height() * n_ox];
        for (oy, out) in (rect.y0..rect.y1).zip(pixels.chunks_exact_mut(n_ox)) {
            let top = &self.input_rows[(ys.to_frame.lo[oy] - ry0) * n_ox..][..n_ox];
            let bottom = &self.input_rows[(ys.to_frame.hi[oy] - ry0) * n_ox..][..n_ox];
            let (f, g) = (ys.to_frame.frac[oy], ys.to_frame.rest[oy]);
            for ((p, &t), &b) in out.iter_mut().zip(top).zip(bottom) {
                *p = u8::from(t * g + b * f > self.threshold);
            }
        }
        pixels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(size: usize, rw: usize, rh: usize, fw: usize, fh: usize) -> SamImage {
        SamImage { pixels: vec![], size, resized_w: rw, resized_h: rh, frame_w: fw, frame_h: fh }
    }

    #[test]
    fn a_single_positive_logit_sets_pixels_only_near_its_place() {
        // 4x4 logits, 4x upsampled to 16x16 (the resized frame), frame identical.
        let mut low = vec![-1.0f32; 16];
        low[5] = 1.0; // (1, 1): input pixels 4..8, neighbours share it partly.
        let mask = BoxMask { choice: 0, score: 1.0, low_res: low, low_w: 4, low_h: 4 };
        let mut up = MaskUpsampler::new(4, 4, &image(16, 16, 16, 16, 16), 0.0).unwrap();
        let crop = up.upsample(&mask).unwrap();
        // Output pixels reading logit 1 lie within 0..10 on each axis (0 and 1 read it
        // with weight 0, clamped at the edge).
        assert!(crop.rect.x1 <= 10 && crop.rect.y1 <= 10, "{:?}", crop.rect);
        assert!(!crop.rect.is_empty());
        // The sample centre (pixels 5, 6) is set; a pixel 3 samples away is not.
        assert_eq!((crop.get(5, 5), crop.get(6, 6)), (1, 1));
        assert_eq!(crop.get(13, 13), 0);
    }

    #[test]
    fn logits_below_the_threshold_give_an_empty_crop() {
        let mask = BoxMask { choice: 0, score: 1.0, low_res: vec![-0.5; 16], low_w: 4, low_h: 4 };
        let mut up = MaskUpsampler::new(4, 4, &image(8, 8, 6, 12, 9), 0.0).unwrap();
        let crop = up.upsample(&mask).unwrap();
        assert!(crop.rect.is_empty());
        assert_eq!(crop.to_frame(), vec![0; 12 * 9]);
        // Logits at the threshold are computed (the bound is conservative) and stay 0.
        let mask = BoxMask { low_res: vec![0.0; 16], ..mask };
        assert_eq!(up.upsample(&mask).unwrap().count_ones(), 0);
    }

    #[test]
    fn shapes_and_geometry_are_checked() {
        assert!(MaskUpsampler::new(0, 4, &image(8, 8, 8, 8, 8), 0.0).is_err());
        assert!(MaskUpsampler::new(4, 4, &image(8, 9, 8, 8, 8), 0.0).is_err());
        let mut up = MaskUpsampler::new(4, 4, &image(8, 8, 8, 8, 8), 0.0).unwrap();
        let short = BoxMask { choice: 0, score: 1.0, low_res: vec![1.0; 15], low_w: 4, low_h: 4 };
        assert!(matches!(up.upsample(&short), Err(MaskUpsampleError::Shape { len: 15, .. })));
    }

    #[test]
    fn or_into_touches_only_the_rectangle() {
        let crop = MaskCrop {
            frame_w: 4,
            frame_h: 3,
            rect: PixelRect { x0: 1, y0: 1, x1: 3, y1: 3 },
            pixels: vec![1, 0, 0, 1],
        };
        let mut frame = vec![0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0];
        crop.or_into(&mut frame);
        assert_eq!(frame, vec![0, 0, 0, 1, 0, 1, 1, 0, 1, 0, 1, 0]);
        assert_eq!(crop.count_ones(), 2);
    }
}
