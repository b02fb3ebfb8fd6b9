//! The `onnx-grounded` backend on generated models with the Grounding DINO and EdgeSAM
//! signatures: compared number for number with the Python onnxruntime reference
//! (scripts/models/reference_grounded.py), checked against where the scene's objects
//! are, and failing at start-up with messages that name the file and the input.

mod perceive_support;

use std::path::Path;
use std::process::Command;

use lac_edge::map::Anxiety;
use lac_edge::perceive::onnx::{GroundedConfig, GroundedSegmenter, RuntimeConfig};
use lac_edge::perceive::{HazardQuery, Segmenter};
use ndarray::ArrayD;
use ndarray_npy::read_npy;
use perceive_support as support;
use serde_json::Value;

const LABELS: [&str; 3] = ["red box", "blue box", "green box"];
const RED: (usize, usize, usize, usize) = (100, 120, 299, 279);
const BLUE: (usize, usize, usize, usize) = (380, 200, 559, 399);

fn config(models: &Path) -> GroundedConfig {
    GroundedConfig {
        models: models.to_path_buf(),
        runtime: RuntimeConfig { intra_op_threads: 1, ..RuntimeConfig::default() },
        max_boxes: 1000,
        ..GroundedConfig::default()
    }
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

fn mismatches(a: &[u8], b: &[u8]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| (**x != 0) != (**y != 0)).count()
}

#[test]
fn rust_pipeline_matches_the_python_reference() {
    let Some(python) = support::environment("rust_pipeline_matches_the_python_reference") else {
        return;
    };
    let models = support::grounded_models(&python);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("grounded-reference");
    let script = support::scripts().join("reference_grounded.py");
    let status = Command::new(&python)
        .arg(&script)
        .args(["--models", models.to_str().unwrap()])
        .args(["--image", models.join("scene.png").to_str().unwrap()])
        .args(["--labels", &LABELS.join(","), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let reference: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("reference.json")).unwrap())
            .unwrap();

    let image = support::load_rgb(&models.join("scene.png"));
    let labels: Vec<String> = LABELS.iter().map(|s| s.to_string()).collect();
    let mut seg = GroundedSegmenter::new(config(&models)).unwrap();
    let r = seg.run(&image, &labels).unwrap();

    // Text inputs: identical.
    assert_eq!(r.caption.text, reference["caption"].as_str().unwrap());
    let ids: Vec<i64> =
        reference["input_ids"].as_array().unwrap().iter().map(|v| v.as_i64().unwrap()).collect();
    assert_eq!(r.caption.input_ids, ids);
    let pos: Vec<i64> =
        reference["position_ids"].as_array().unwrap().iter().map(|v| v.as_i64().unwrap()).collect();
    assert_eq!(r.caption.position_ids, pos);
    let spans: Vec<Vec<usize>> = serde_json::from_value(reference["spans"].clone()).unwrap();
    assert_eq!(r.caption.label_tokens, spans);
    let mask: ArrayD<u8> = read_npy(out.join("text_token_mask.npy")).unwrap();
    let mask: Vec<bool> = mask.iter().map(|&v| v != 0).collect();
    assert_eq!(r.caption.text_token_mask, mask);

    // Image inputs: equal to float rounding.
    let img: ArrayD<f32> = read_npy(out.join("gdino_img.npy")).unwrap();
    assert_eq!(img.shape(), &[1, 3, r.dino_image.height, r.dino_image.width]);
    let d = max_abs_diff(&img.iter().copied().collect::<Vec<_>>(), &r.dino_image.pixels);
    assert!(d <= 1e-5, "detector input differs by {d}");
    let sam: ArrayD<f32> = read_npy(out.join("sam_image.npy")).unwrap();
    let d = max_abs_diff(
        &sam.iter().copied().collect::<Vec<_>>(),
        &r.sam_image.as_ref().unwrap().pixels,
    );
    assert!(d <= 1e-4, "encoder input differs by {d}");

    // Detections after thresholds and NMS: same queries, labels, scores and boxes.
    let dets = reference["detections"].as_array().unwrap();
    assert!(dets.len() >= 10, "the scene should give many boxes, got {}", dets.len());
    assert_eq!(r.detections.len(), dets.len());
    for (ours, theirs) in r.detections.iter().zip(dets) {
        assert_eq!(ours.query as u64, theirs["query"].as_u64().unwrap());
        assert_eq!(ours.label as u64, theirs["label"].as_u64().unwrap());
        assert!((ours.score - theirs["score"].as_f64().unwrap()).abs() < 1e-6);
        for (a, b) in ours.bbox.iter().zip(theirs["box"].as_array().unwrap()) {
            assert!((a - b.as_f64().unwrap()).abs() < 1e-3, "{:?} vs {}", ours.bbox, theirs["box"]);
        }
    }

    // Masks: the same candidate per box, and the same pixels.
    let choices: Vec<usize> = serde_json::from_value(reference["mask_choices"].clone()).unwrap();
    assert_eq!(r.box_masks.iter().map(|(b, _)| b.choice).collect::<Vec<_>>(), choices);
    let box_masks: ArrayD<u8> = read_npy(out.join("box_masks.npy")).unwrap();
    let plane = image.width * image.height;
    for (i, (_, crop)) in r.box_masks.iter().enumerate() {
        let theirs = &box_masks.as_slice().unwrap()[i * plane..(i + 1) * plane];
        let mask = crop.to_frame();
        assert!(
            mismatches(&mask, theirs) <= 2,
            "box {i}: {} pixels differ",
            mismatches(&mask, theirs)
        );
    }
    let label_masks: ArrayD<u8> = read_npy(out.join("label_masks.npy")).unwrap();
    for (i, (mask, confidence)) in r.label_masks.iter().enumerate() {
        let theirs = &label_masks.as_slice().unwrap()[i * plane..(i + 1) * plane];
        assert!(
            mismatches(mask, theirs) <= 4,
            "label {i}: {} pixels differ",
            mismatches(mask, theirs)
        );
        let c = reference["labels"][i]["confidence"].as_f64().unwrap();
        assert!((confidence - c).abs() < 1e-6);
    }
}

#[test]
fn segments_the_named_objects_where_they_are() {
    let Some(python) = support::environment("segments_the_named_objects_where_they_are") else {
        return;
    };
    let models = support::grounded_models(&python);
    let image = support::load_rgb(&models.join("scene.png"));
    let mut seg = GroundedSegmenter::new(config(&models)).unwrap();
    let hazards = [
        HazardQuery { label: "Red box".into(), anxiety: Anxiety::Level(3) },
        HazardQuery { label: "blue box".into(), anxiety: Anxiety::Level(1) },
        HazardQuery { label: "green box".into(), anxiety: Anxiety::Level(2) },
    ];
    let out = seg.segment(&support::frame(&image), &hazards).unwrap();
    assert_eq!((out.width, out.height), (640, 480));
    let labels: Vec<&str> = out.masks.iter().map(|m| m.label.as_str()).collect();
    assert_eq!(labels, vec!["Red box", "blue box"], "no green object in the scene");
    let red = &out.masks[0];
    assert_eq!(red.anxiety, Anxiety::Level(3));
    assert!(red.confidence > 0.8);
    let iou = support::iou_with_rect(&red.mask, 640, RED);
    assert!(iou > 0.7, "red mask IoU {iou}");
    let blue = &out.masks[1];
    let iou = support::iou_with_rect(&blue.mask, 640, BLUE);
    assert!(iou > 0.7, "blue mask IoU {iou}");
    for stage in ["detector", "encoder", "decoder", "masks", "total"] {
        assert!(out.timings_ms.contains_key(stage), "{stage} timing missing");
    }

    // The same frame as JPEG finds the same objects.
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 95)
        .encode(&image.data, 640, 480, image::ExtendedColorType::Rgb8)
        .unwrap();
    let mut frame = support::frame(&image);
    frame.color = lac_shared::ColorImage::jpeg(640, 480, jpeg);
    let out = seg.segment(&frame, &hazards).unwrap();
    assert_eq!(out.masks.len(), 2);
    assert!(support::iou_with_rect(&out.masks[0].mask, 640, RED) > 0.7);

    // Nothing to look for: no masks, no inference.
    assert!(seg.segment(&support::frame(&image), &[]).unwrap().masks.is_empty());
}

#[test]
fn missing_or_mismatched_models_fail_at_start_up_naming_the_file() {
    let Some(python) =
        support::environment("missing_or_mismatched_models_fail_at_start_up_naming_the_file")
    else {
        return;
    };
    let models = support::grounded_models(&python);
    let dir = tempfile::tempdir().unwrap();
    for f in ["grounding_dino.onnx", "edge_sam_encoder.onnx", "tokenizer.json", "models.toml"] {
        std::fs::copy(models.join(f), dir.path().join(f)).unwrap();
    }
    let err =
        GroundedSegmenter::new(config(dir.path())).err().expect("decoder is missing").to_string();
    assert!(err.contains("edge_sam_decoder.onnx") && err.contains("not found"), "{err}");

    // The encoder given as the detector: the message names the file and the expected input.
    std::fs::write(
        dir.path().join("models.toml"),
        "[grounding_dino]\nmodel = \"edge_sam_encoder.onnx\"\n[edge_sam]\nencoder = \"edge_sam_encoder.onnx\"\ndecoder = \"edge_sam_encoder.onnx\"\n",
    )
    .unwrap();
    let err = GroundedSegmenter::new(config(dir.path())).err().expect("wrong model").to_string();
    assert!(err.contains("edge_sam_encoder.onnx"), "{err}");
    assert!(err.contains("expected input `img`: f32 [1, 3, ?, ?]"), "{err}");

    // A model named in the manifest that is not ONNX at all.
    std::fs::write(dir.path().join("broken.onnx"), b"not a model").unwrap();
    std::fs::write(dir.path().join("models.toml"), "[grounding_dino]\nmodel = \"broken.onnx\"\n")
        .unwrap();
    let err = GroundedSegmenter::new(config(dir.path())).err().expect("broken model").to_string();
    assert!(err.contains("broken.onnx") && err.contains("could not be loaded"), "{err}");

    // A bad manifest names its field.
    std::fs::write(dir.path().join("models.toml"), "[edge_sam]\nimage_size = 0\n").unwrap();
    let err = GroundedSegmenter::new(config(dir.path())).err().expect("bad manifest").to_string();
    assert!(err.contains("edge_sam.image_size"), "{err}");
}
