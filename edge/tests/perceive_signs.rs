//! The `text-signs` backend with the real PP-OCR models from the rapidocr wheel: a
//! rendered "CAUTION WET FLOOR" sign is read as that text and masked where Pillow drew
//! it; a blank frame gives no sign; text without hazard words is read but not masked;
//! signs whose words OCR merges are still hazards, across fonts, sizes, colours,
//! rotations up to 10 degrees, blur and JPEG quality 60.

mod perceive_support;

use std::path::Path;

use lac_edge::map::Anxiety;
use lac_edge::perceive::onnx::RuntimeConfig;
use lac_edge::perceive::text_signs::{SignReader, SignReaderConfig};
use lac_edge::perceive::{HazardQuery, Segmenter};
use perceive_support as support;
use serde_json::json;

fn reader(models: &Path) -> SignReader {
    SignReader::new(SignReaderConfig {
        models: models.to_path_buf(),
        runtime: RuntimeConfig { intra_op_threads: 1, ..RuntimeConfig::default() },
        ..SignReaderConfig::default()
    })
    .unwrap()
}

#[test]
fn reads_caution_wet_floor_and_masks_where_it_is() {
    let Some(python) = support::environment("reads_caution_wet_floor_and_masks_where_it_is") else {
        return;
    };
    let models = support::ppocr_models(&python);
    let (path, lines) = support::render(
        &python,
        "caution.png",
        &["--lines", "CAUTION|WET FLOOR", "--at", "200,160"],
    );
    let image = support::load_rgb(&path);
    let mut reader = reader(&models);

    let (signs, _) = reader.read(&image).unwrap();
    assert_eq!(signs.len(), 1, "{signs:?}");
    assert_eq!(signs[0].text, "CAUTION WET FLOOR");
    assert!(signs[0].confidence > 0.5, "{}", signs[0].confidence);

    let out = reader.segment(&support::frame(&image), &[]).unwrap();
    assert_eq!(out.masks.len(), 1);
    let m = &out.masks[0];
    assert_eq!(m.label, "caution wet floor sign");
    assert_eq!(m.text.as_deref(), Some("CAUTION WET FLOOR"));
    assert_eq!(m.anxiety, Anxiety::Level(2));
    // The mask covers the text Pillow drew, and little beyond the sign board.
    let w = image.width;
    let (mut text_px, mut covered) = (0usize, 0usize);
    for (_, [x0, y0, x1, y1]) in &lines {
        for y in *y0..=*y1 {
            for x in *x0..=*x1 {
                text_px += 1;
                covered += usize::from(m.mask[y * w + x] != 0);
            }
        }
    }
    assert!(covered as f64 >= 0.97 * text_px as f64, "{covered} of {text_px} text pixels masked");
    let (bx0, by0, bx1, by1) = m.bounding_box(w).unwrap();
    let (tx0, ty0) =
        (lines.iter().map(|l| l.1[0]).min().unwrap(), lines.iter().map(|l| l.1[1]).min().unwrap());
    let (tx1, ty1) =
        (lines.iter().map(|l| l.1[2]).max().unwrap(), lines.iter().map(|l| l.1[3]).max().unwrap());
    let slack = 30;
    assert!(
        bx0 + slack >= tx0 && by0 + slack >= ty0 && bx1 <= tx1 + slack && by1 <= ty1 + slack,
        "mask box {:?} vs text {:?}",
        (bx0, by0, bx1, by1),
        (tx0, ty0, tx1, ty1)
    );
    for stage in ["detect", "recognise", "total"] {
        assert!(out.timings_ms.contains_key(stage));
    }
    assert_eq!(reader.last_signs().len(), 1);

    // A current hazard label the sign names takes the mask, with its anxiety.
    let hazards = [HazardQuery { label: "wet floor sign".into(), anxiety: Anxiety::Level(3) }];
    let out = reader.segment(&support::frame(&image), &hazards).unwrap();
    assert_eq!(out.masks.len(), 1);
    assert_eq!(
        (out.masks[0].label.as_str(), out.masks[0].anxiety),
        ("wet floor sign", Anxiety::Level(3))
    );
}

#[test]
fn a_blank_frame_gives_no_sign() {
    let Some(python) = support::environment("a_blank_frame_gives_no_sign") else { return };
    let models = support::ppocr_models(&python);
    let (path, _) = support::render(&python, "blank.png", &[]);
    let image = support::load_rgb(&path);
    let mut reader = reader(&models);
    let (signs, _) = reader.read(&image).unwrap();
    assert!(signs.is_empty(), "{signs:?}");
    assert!(reader.segment(&support::frame(&image), &[]).unwrap().masks.is_empty());
}

#[test]
fn text_without_hazard_words_is_read_but_not_masked() {
    let Some(python) = support::environment("text_without_hazard_words_is_read_but_not_masked")
    else {
        return;
    };
    let models = support::ppocr_models(&python);
    let (path, _) =
        support::render(&python, "meeting.png", &["--lines", "MEETING ROOM", "--at", "120,300"]);
    let image = support::load_rgb(&path);
    let mut reader = reader(&models);
    let out = reader.segment(&support::frame(&image), &[]).unwrap();
    assert!(out.masks.is_empty(), "{:?}", out.masks.iter().map(|m| &m.label).collect::<Vec<_>>());
    let texts: Vec<&str> = reader.last_signs().iter().map(|s| s.text.as_str()).collect();
    assert_eq!(texts, vec!["MEETING ROOM"]);
}

#[test]
fn a_missing_model_fails_at_start_up_naming_the_file() {
    let Some(_python) = support::environment("a_missing_model_fails_at_start_up_naming_the_file")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let err = SignReader::new(SignReaderConfig {
        models: dir.path().to_path_buf(),
        ..SignReaderConfig::default()
    })
    .err()
    .expect("no models")
    .to_string();
    assert!(err.contains("ch_PP-OCRv4_det_infer.onnx") && err.contains("not found"), "{err}");
}

#[test]
fn merged_words_are_still_a_hazard() {
    let Some(python) = support::environment("merged_words_are_still_a_hazard") else { return };
    let models = support::ppocr_models(&python);
    // At this size the models read the line without its spaces.
    let (path, _) = support::render(
        &python,
        "danger-merged.png",
        &["--lines", "DANGER KEEP OUT", "--at", "40,180", "--size", "28"],
    );
    let image = support::load_rgb(&path);
    let mut reader = reader(&models);
    let out = reader.segment(&support::frame(&image), &[]).unwrap();
    assert_eq!(out.masks.len(), 1, "{:?}", reader.last_signs());
    let m = &out.masks[0];
    assert_eq!(m.label, "danger keep out sign");
    let read = m.text.clone().unwrap_or_default();
    assert_eq!(read.replace(' ', ""), "DANGERKEEPOUT", "read {read:?}");

    // A current label the sign names is found through the merge too.
    let hazards = [HazardQuery { label: "keep out sign".into(), anxiety: Anxiety::Level(3) }];
    let out = reader.segment(&support::frame(&image), &hazards).unwrap();
    assert_eq!(
        out.masks.iter().map(|m| (m.label.as_str(), m.anxiety)).collect::<Vec<_>>(),
        [("keep out sign", Anxiety::Level(3))]
    );
}

/// The sign variations read by the real models: (variation, render options beyond the
/// lines). Each axis is varied alone from a plain 36 px black-on-yellow sign, plus one
/// combination of the harsh ones.
fn variations() -> Vec<(String, serde_json::Value)> {
    let mut out = Vec::new();
    for (name, font) in support::sign_fonts() {
        out.push((format!("font {name}"), json!({"font": font})));
    }
    for size in [24, 32, 56] {
        out.push((format!("size {size}"), json!({"size": size})));
    }
    for (name, ink, board) in [
        ("white on red", "255,255,255", "200,20,20"),
        ("white on blue", "255,255,255", "20,60,170"),
        ("black on white", "0,0,0", "245,245,245"),
        ("red on white", "200,0,0", "245,245,245"),
    ] {
        out.push((format!("colours {name}"), json!({"ink": ink, "board": board})));
    }
    for degrees in [-10.0, -5.0, 5.0, 10.0] {
        out.push((format!("rotated {degrees}"), json!({"rotate": degrees})));
    }
    for radius in [1.0, 1.5] {
        out.push((format!("blur {radius}"), json!({"blur": radius})));
    }
    out.push(("jpeg 60".into(), json!({"jpeg": 60})));
    out.push((
        "rotated 10, blur 1, jpeg 60".into(),
        json!({"rotate": 10.0, "blur": 1.0, "jpeg": 60}),
    ));
    out
}

#[test]
fn rendered_signs_are_hazards_across_fonts_sizes_colours_rotations_blur_and_jpeg() {
    let Some(python) = support::environment(
        "rendered_signs_are_hazards_across_fonts_sizes_colours_rotations_blur_and_jpeg",
    ) else {
        return;
    };
    let models = support::ppocr_models(&python);
    let signs = [
        ("DANGER KEEP OUT", "danger keep out sign"),
        ("CAUTION|WET FLOOR", "caution wet floor sign"),
    ];
    let mut cases = Vec::new();
    let mut specs = Vec::new();
    for (variation, options) in variations() {
        for (i, (lines, label)) in signs.iter().enumerate() {
            let mut spec = json!({"lines": lines, "at": "40,180", "size": 36});
            for (k, v) in options.as_object().unwrap() {
                spec[k] = v.clone();
            }
            let ext = if spec.get("jpeg").is_some() { "jpg" } else { "png" };
            spec["out"] = format!("sign-{}-{i}.{ext}", specs.len()).into();
            specs.push(spec);
            cases.push((variation.clone(), *lines, *label));
        }
    }
    let paths = support::render_batch(&python, "sign-variations", &specs);
    let mut reader = reader(&models);
    let mut missed = Vec::new();
    for ((variation, lines, label), path) in cases.iter().zip(&paths) {
        let image = support::load_rgb(path);
        let out = reader.segment(&support::frame(&image), &[]).unwrap();
        if !out.masks.iter().any(|m| m.label == *label) {
            let read: Vec<&str> = reader.last_signs().iter().map(|s| s.text.as_str()).collect();
            missed.push(format!("{variation}: {lines:?} read as {read:?}"));
        }
    }
    assert!(
        missed.is_empty(),
        "{} of {} signs missed:\n{}",
        missed.len(),
        cases.len(),
        missed.join("\n")
    );
}

#[test]
fn hazard_words_inside_other_words_are_not_hazards() {
    let Some(python) = support::environment("hazard_words_inside_other_words_are_not_hazards")
    else {
        return;
    };
    let models = support::ppocr_models(&python);
    let specs: Vec<serde_json::Value> = ["PRECAUTIONS", "ENDANGERED SPECIES", "EXIT"]
        .iter()
        .enumerate()
        .map(|(i, lines)| json!({"lines": lines, "at": "60,200", "out": format!("other-{i}.png")}))
        .collect();
    let paths = support::render_batch(&python, "sign-negatives", &specs);
    let mut reader = reader(&models);
    for (spec, path) in specs.iter().zip(&paths) {
        let image = support::load_rgb(path);
        let out = reader.segment(&support::frame(&image), &[]).unwrap();
        let read: Vec<String> = reader.last_signs().iter().map(|s| s.text.clone()).collect();
        assert!(!read.is_empty(), "{}: nothing read", spec["lines"]);
        assert!(out.masks.is_empty(), "{} read as {read:?} made a hazard", spec["lines"]);
    }
}
