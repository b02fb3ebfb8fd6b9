//! `lac-edge segment`: fails at start-up with a clear message when ONNX Runtime is not
//! configured, and prints what a backend found as JSON and a mask PNG.

mod perceive_support;

use std::process::Command;

use perceive_support as support;

fn lac_edge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lac-edge"))
}

#[test]
fn without_onnx_runtime_the_backends_fail_at_start_up() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("frame.png");
    image::RgbImage::from_pixel(64, 48, image::Rgb([90, 90, 90])).save(&png).unwrap();
    // Model files exist, so the failure is the runtime's.
    std::fs::write(dir.path().join("ch_PP-OCRv4_det_infer.onnx"), b"x").unwrap();
    std::fs::write(dir.path().join("grounding_dino.onnx"), b"x").unwrap();
    std::fs::write(dir.path().join("tokenizer.json"), b"{}").unwrap();
    for backend in ["text-signs", "onnx-grounded"] {
        let out = lac_edge()
            .args(["segment", "--backend", backend, "--labels", "door", "--image"])
            .arg(&png)
            .arg("--models")
            .arg(dir.path())
            .env_remove("ORT_DYLIB_PATH")
            .output()
            .unwrap();
        assert!(!out.status.success(), "{backend} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        if backend == "text-signs" {
            assert!(
                err.contains("ONNX Runtime library not configured")
                    && err.contains("ORT_DYLIB_PATH"),
                "{err}"
            );
        } else {
            // The tokenizer is checked first: a broken one is named.
            assert!(err.contains("tokenizer.json"), "{err}");
        }
    }
    let out = lac_edge()
        .args(["segment", "--backend", "text-signs", "--image"])
        .arg(&png)
        .arg("--models")
        .arg(dir.path())
        .env("ORT_DYLIB_PATH", dir.path().join("missing.so"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("missing.so"), "{err}");
}

#[test]
fn segment_prints_the_sign_it_read() {
    let Some(python) = support::environment("segment_prints_the_sign_it_read") else { return };
    let models = support::ppocr_models(&python);
    let (png, _) =
        support::render(&python, "cli-sign.png", &["--lines", "DANGER", "--at", "260,200"]);
    let mask = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-sign-mask.png");
    let out = lac_edge()
        .args(["segment", "--backend", "text-signs", "--json", "--threads", "1", "--image"])
        .arg(&png)
        .arg("--models")
        .arg(&models)
        .arg("--out")
        .arg(&mask)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["backend"], "text-signs");
    let hazards = report["hazards"].as_array().unwrap();
    assert_eq!(hazards.len(), 1, "{report}");
    assert_eq!(hazards[0]["text"], "DANGER");
    assert_eq!(hazards[0]["label"], "danger sign");
    let area = hazards[0]["area"].as_u64().unwrap();
    let written = image::open(&mask).unwrap().to_luma8();
    assert_eq!(written.pixels().filter(|p| p.0[0] > 0).count() as u64, area);
}

/// Plainly rendered signs whose words the models merge ("DANGERKEEPOUT",
/// "CAUTION WETFLOOR" at this size) are hazards, labelled with their phrases.
#[test]
fn segment_finds_signs_whose_words_ocr_merges() {
    let Some(python) = support::environment("segment_finds_signs_whose_words_ocr_merges") else {
        return;
    };
    let models = support::ppocr_models(&python);
    for (name, lines, label) in [
        ("cli-danger-keep-out.png", "DANGER KEEP OUT", "danger keep out sign"),
        ("cli-caution-wet-floor.png", "CAUTION|WET FLOOR", "caution wet floor sign"),
    ] {
        let (png, _) =
            support::render(&python, name, &["--lines", lines, "--at", "40,180", "--size", "28"]);
        let out = lac_edge()
            .args(["segment", "--backend", "text-signs", "--json", "--threads", "1", "--image"])
            .arg(&png)
            .arg("--models")
            .arg(&models)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let hazards = report["hazards"].as_array().unwrap();
        assert_eq!(hazards.len(), 1, "{lines}: {report}");
        assert_eq!(hazards[0]["label"], label, "{report}");
        let read = hazards[0]["text"].as_str().unwrap().replace(' ', "");
        assert_eq!(read, lines.replace(['|', ' '], ""), "{report}");
    }
}
