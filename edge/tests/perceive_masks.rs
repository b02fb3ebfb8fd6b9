//! EdgeSAM box masks upsampled over their support only, against the full-frame
//! definition (`reference_mask_to_frame`, `reference_label_masks`): the same pixels for
//! random geometries, boxes (inside, across and beyond the frame edges, tiny, whole-frame),
//! thresholds and logits, the same label unions and confidences, and on the generated
//! models the same masks as the full-frame pipeline.

mod perceive_support;

use lac_edge::perceive::onnx::edge_sam::{
    BoxMask, SamImage, reference_mask_to_frame, resized_size,
};
use lac_edge::perceive::onnx::grounding_dino::Detection;
use lac_edge::perceive::onnx::label_masks::{label_masks, reference_label_masks};
use lac_edge::perceive::onnx::manifest::GroundedManifest;
use lac_edge::perceive::onnx::mask_upsample::MaskUpsampler;
use lac_edge::perceive::onnx::{GroundedConfig, GroundedSegmenter, RuntimeConfig};
use perceive_support as support;
use proptest::prelude::*;

/// splitmix64: reproducible noise from a proptest-chosen seed.
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in -1..1.
    fn signed(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }
}

fn sam_image(frame_w: usize, frame_h: usize, size: usize) -> SamImage {
    let (resized_w, resized_h) = resized_size(frame_w, frame_h, size);
    SamImage { pixels: vec![], size, resized_w, resized_h, frame_w, frame_h }
}

/// How the logits of one box are made.
#[derive(Debug, Clone)]
struct Logits {
    /// The box in frame pixels, `x0, y0, x1, y1`, anywhere relative to the frame.
    bbox: [f64; 4],
    /// Subtracted from the signed distance (in low-resolution samples).
    margin: f32,
    noise: f32,
    /// One in `special_every` logits is the threshold itself, its neighbour in f32, 0,
    /// -0, an infinity or NaN (0 for none).
    special_every: u64,
    seed: u64,
}

/// EdgeSAM-like logits: the signed distance to the box (positive inside) in
/// low-resolution samples, plus noise and special values.
fn logits(image: &SamImage, low_w: usize, low_h: usize, spec: &Logits, threshold: f32) -> BoxMask {
    let sx = image.resized_w as f64 / image.frame_w as f64 * low_w as f64 / image.size as f64;
    let sy = image.resized_h as f64 / image.frame_h as f64 * low_h as f64 / image.size as f64;
    let [x0, y0, x1, y1] = spec.bbox;
    let (x0, x1, y0, y1) = (x0 * sx, x1 * sx, y0 * sy, y1 * sy);
    let mut noise = Noise(spec.seed);
    let mut low_res = Vec::with_capacity(low_w * low_h);
    for j in 0..low_h {
        for i in 0..low_w {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            let d = (x - x0).min(x1 - x).min(y - y0).min(y1 - y) as f32;
            let mut v = d - spec.margin + spec.noise * noise.signed();
            if spec.special_every > 0 && noise.next().is_multiple_of(spec.special_every) {
                v = match noise.next() % 9 {
                    0 | 1 => threshold,
                    2 => f32::from_bits(threshold.to_bits().wrapping_add(1)),
                    3 => f32::from_bits(threshold.to_bits().wrapping_sub(1)),
                    4 => 0.0,
                    5 => -0.0,
                    6 => f32::INFINITY,
                    7 => f32::NEG_INFINITY,
                    _ => f32::NAN,
                };
            }
            low_res.push(v);
        }
    }
    BoxMask { choice: 0, score: 1.0, low_res, low_w, low_h }
}

/// Boxes in frame pixels: inside, crossing or beyond the edges, tiny, whole-frame.
fn bbox(frame_w: usize, frame_h: usize) -> impl Strategy<Value = [f64; 4]> {
    let (w, h) = (frame_w as f64, frame_h as f64);
    prop_oneof![
        // Anywhere from a quarter frame before to a quarter frame past the edges.
        (-0.25..1.25f64, -0.25..1.25f64, 0.0..1.5f64, 0.0..1.5f64)
            .prop_map(move |(x, y, bw, bh)| [x * w, y * h, (x + bw) * w, (y + bh) * h]),
        // Tiny: at most two pixels.
        (0.0..1.0f64, 0.0..1.0f64, 0.0..2.0f64, 0.0..2.0f64).prop_map(move |(x, y, bw, bh)| [
            x * w,
            y * h,
            x * w + bw,
            y * h + bh
        ]),
        // The whole frame, or more.
        (0.0..8.0f64).prop_map(move |m| [-m, -m, w + m, h + m]),
    ]
}

fn logit_spec(frame_w: usize, frame_h: usize) -> impl Strategy<Value = Logits> {
    (
        bbox(frame_w, frame_h),
        -3.0..3.0f32,
        prop_oneof![Just(0.0f32), 0.0..4.0f32],
        prop_oneof![Just(0u64), 2u64..40],
        any::<u64>(),
    )
        .prop_map(|(bbox, margin, noise, special_every, seed)| Logits {
            bbox,
            margin,
            noise,
            special_every,
            seed,
        })
}

fn threshold() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(0.0f32), -2.0..2.0f32, Just(1e-39f32), Just(-1e-39f32)]
}

/// A small geometry: frame, encoder input size, logit map.
fn small_geometry() -> impl Strategy<Value = (usize, usize, usize, usize, usize)> {
    (1usize..70, 1usize..70, 1usize..80, 1usize..24, 1usize..24)
}

fn assert_same_pixels(
    image: &SamImage,
    mask: &BoxMask,
    threshold: f32,
) -> Result<(), TestCaseError> {
    let mut up = MaskUpsampler::new(mask.low_w, mask.low_h, image, threshold)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let crop = up.upsample(mask).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let reference = reference_mask_to_frame(mask, image, threshold);
    prop_assert_eq!(crop.rect.width() * crop.rect.height(), crop.pixels.len());
    prop_assert!(crop.rect.x1 <= image.frame_w && crop.rect.y1 <= image.frame_h);
    let ours = crop.to_frame();
    let differing = ours.iter().zip(&reference).filter(|(a, b)| a != b).count();
    prop_assert_eq!(differing, 0, "{} pixels differ, crop {:?}", differing, crop.rect);
    prop_assert_eq!(crop.count_ones(), reference.iter().filter(|&&p| p != 0).count());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn small_geometries_give_the_full_frame_pixels(
        (fw, fh, size, lw, lh) in small_geometry(),
        spec in logit_spec(64, 64),
        threshold in threshold(),
    ) {
        let image = sam_image(fw, fh, size);
        // A side resized to nothing (aspect ratio beyond the input size) has no definition.
        prop_assume!(image.resized_w > 0 && image.resized_h > 0);
        let scale = [fw as f64 / 64.0, fh as f64 / 64.0, fw as f64 / 64.0, fh as f64 / 64.0];
        let bbox = std::array::from_fn(|i| spec.bbox[i] * scale[i]);
        let mask = logits(&image, lw, lh, &Logits { bbox, ..spec }, threshold);
        assert_same_pixels(&image, &mask, threshold)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The generated models' geometry: 640x480 frame, 1024 input, 256x256 logits.
    #[test]
    fn the_pipeline_geometry_gives_the_full_frame_pixels(
        spec in logit_spec(640, 480),
        threshold in threshold(),
    ) {
        let image = sam_image(640, 480, 1024);
        let mask = logits(&image, 256, 256, &spec, threshold);
        assert_same_pixels(&image, &mask, threshold)?;
    }

    /// Several boxes over a few labels (some without boxes): the same box masks, the
    /// same unions and the same confidences.
    #[test]
    fn label_unions_and_confidences_equal_the_full_frame_ones(
        boxes in prop::collection::vec((logit_spec(160, 120), 0usize..4, 0.0..1.0f64), 0..8),
        threshold in threshold(),
    ) {
        let image = sam_image(160, 120, 256);
        let (low_w, low_h) = (64, 64);
        let detections: Vec<Detection> = boxes
            .iter()
            .enumerate()
            .map(|(query, (spec, label, score))| Detection {
                query,
                label: *label,
                score: *score,
                bbox: spec.bbox,
            })
            .collect();
        let masks: Vec<BoxMask> =
            boxes.iter().map(|(spec, _, _)| logits(&image, low_w, low_h, spec, threshold)).collect();
        let mut up = MaskUpsampler::new(low_w, low_h, &image, threshold).unwrap();
        let ours = label_masks(&mut up, &detections, &masks, 4).unwrap();
        let reference = reference_label_masks(&image, threshold, &detections, &masks, 4);
        let (ref_boxes, ref_labels) = (reference.boxes, reference.labels);
        prop_assert_eq!(ours.boxes.len(), ref_boxes.len());
        for (crop, reference) in ours.boxes.iter().zip(&ref_boxes) {
            prop_assert!(crop.to_frame() == *reference);
        }
        prop_assert_eq!(ours.labels.len(), 4);
        for (label, ((mask, confidence), (ref_mask, ref_confidence))) in
            ours.labels.iter().zip(&ref_labels).enumerate()
        {
            prop_assert!(mask == ref_mask, "label {} union differs", label);
            prop_assert_eq!(confidence.to_bits(), ref_confidence.to_bits());
            // Independently: the best score among the label's boxes, 0 without any.
            let best = detections.iter().filter(|d| d.label == label).map(|d| d.score).fold(0.0, f64::max);
            prop_assert_eq!(*confidence, best);
        }
    }
}

/// Logits above the threshold only inside a box: the crop stays within the frame pixels
/// whose position maps to within two logit samples of the box (the kernel's reach is one).
#[test]
fn a_box_crop_covers_only_the_box_and_the_kernel_reach() {
    let image = sam_image(640, 480, 1024);
    let spec = Logits {
        bbox: [200.0, 150.0, 260.0, 330.0],
        margin: 0.0,
        noise: 0.0,
        special_every: 0,
        seed: 0,
    };
    let mask = logits(&image, 256, 256, &spec, 0.0);
    let positive: Vec<(usize, usize)> =
        (0..256 * 256).filter(|i| mask.low_res[*i] > 0.0).map(|i| (i % 256, i / 256)).collect();
    let (c0, c1) =
        (positive.iter().map(|p| p.0).min().unwrap(), positive.iter().map(|p| p.0).max().unwrap());
    let (r0, r1) =
        (positive.iter().map(|p| p.1).min().unwrap(), positive.iter().map(|p| p.1).max().unwrap());
    let mut up = MaskUpsampler::new(256, 256, &image, 0.0).unwrap();
    let crop = up.upsample(&mask).unwrap();
    // Frame pixel -> logit coordinate: frame to resized, resized to the 1024 input, input
    // to the 256 logits (half-pixel centres throughout).
    let to_logit = |p: usize, frame: usize, resized: usize| {
        let r = (p as f64 + 0.5) * resized as f64 / frame as f64;
        r * 256.0 / 1024.0 - 0.5
    };
    for x in [crop.rect.x0, crop.rect.x1 - 1] {
        let u = to_logit(x, 640, 1024);
        assert!(
            u > c0 as f64 - 2.0 && u < c1 as f64 + 2.0,
            "column {x} maps to {u}, box {c0}..={c1}"
        );
    }
    for y in [crop.rect.y0, crop.rect.y1 - 1] {
        let v = to_logit(y, 480, 768);
        assert!(v > r0 as f64 - 2.0 && v < r1 as f64 + 2.0, "row {y} maps to {v}, box {r0}..={r1}");
    }
    // And it is far smaller than the frame.
    assert!(crop.pixels.len() * 10 < 640 * 480, "{:?}", crop.rect);
    assert_eq!(crop.to_frame(), reference_mask_to_frame(&mask, &image, 0.0));
}

#[test]
fn generated_models_give_the_full_frame_masks() {
    let Some(python) = support::environment("generated_models_give_the_full_frame_masks") else {
        return;
    };
    let models = support::grounded_models(&python);
    let image = support::load_rgb(&models.join("scene.png"));
    let labels: Vec<String> =
        ["red box", "blue box", "green box"].iter().map(|s| s.to_string()).collect();
    let config = GroundedConfig {
        models: models.clone(),
        runtime: RuntimeConfig { intra_op_threads: 1, ..RuntimeConfig::default() },
        max_boxes: 1000,
        ..GroundedConfig::default()
    };
    let threshold = GroundedManifest::load(&models).unwrap().edge_sam.mask_threshold;
    let mut seg = GroundedSegmenter::new(config).unwrap();
    let ours = seg.run(&image, &labels).unwrap();
    assert!(ours.box_masks.len() >= 10, "{} boxes", ours.box_masks.len());
    let sam_image = ours.sam_image.as_ref().unwrap();
    for (i, (low, crop)) in ours.box_masks.iter().enumerate() {
        assert!(
            crop.to_frame() == reference_mask_to_frame(low, sam_image, threshold),
            "box {i} differs"
        );
    }
    let lows: Vec<BoxMask> = ours.box_masks.iter().map(|(low, _)| low.clone()).collect();
    let reference =
        reference_label_masks(sam_image, threshold, &ours.detections, &lows, labels.len());
    assert_eq!(ours.label_masks, reference.labels);

    // The full-frame path inside the segmenter gives the same output.
    seg.use_full_frame_masks(true);
    let full = seg.run(&image, &labels).unwrap();
    assert_eq!(full.label_masks, ours.label_masks);
    for ((_, a), (_, b)) in full.box_masks.iter().zip(&ours.box_masks) {
        assert!(a.to_frame() == b.to_frame());
    }
}
