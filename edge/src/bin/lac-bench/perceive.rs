//! `lac-bench perceive`: milliseconds per 640x480 frame for the sign reader (real
//! PP-OCR models) and the grounded pipeline (generated Grounding DINO / EdgeSAM test
//! models), one intra-op thread, against the Python onnxruntime reference on the same
//! models and inputs, and the sign reader's read rate over rendered signs by variation
//! ([`read_rate`]). Needs ORT_DYLIB_PATH and the project's Python environment.

mod grounded_masks;
mod read_rate;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, bail};
use lac_edge::perceive::onnx::{GroundedConfig, GroundedSegmenter, RuntimeConfig};
use lac_edge::perceive::raster::still_frame;
use lac_edge::perceive::text_signs::{SignReader, SignReaderConfig};
use lac_edge::perceive::{HazardQuery, Segmenter};
use lac_shared::RgbdFrame;
use serde_json::{Value, json};

fn python() -> anyhow::Result<PathBuf> {
    if std::env::var_os("ORT_DYLIB_PATH").is_none() {
        bail!(
            "ORT_DYLIB_PATH is not set: run scripts/setup-python.sh, then `source scripts/env.sh`"
        );
    }
    let venv = std::env::var_os("LAC_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv"));
    let py = venv.join("bin/python");
    if !py.is_file() {
        bail!("no Python environment at {} (run scripts/setup-python.sh)", venv.display());
    }
    Ok(py)
}

fn script(python: &Path, name: &str, args: &[&str]) -> anyhow::Result<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/models").join(name);
    let out = Command::new(python)
        .arg(&path)
        .args(args)
        .output()
        .with_context(|| format!("running {name}"))?;
    if !out.status.success() {
        bail!("{name} failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn frame(path: &Path) -> anyhow::Result<RgbdFrame> {
    Ok(still_frame(image::open(path)?.to_rgb8(), "bench"))
}

/// Mean and minimum milliseconds of `frames` calls after one warm-up, and the mean of
/// each stage the segmenter reported.
fn time(
    seg: &mut dyn Segmenter,
    frame: &RgbdFrame,
    hazards: &[HazardQuery],
    frames: usize,
) -> anyhow::Result<Value> {
    let first = seg.segment(frame, hazards)?;
    let mut times = Vec::with_capacity(frames);
    let mut stages = std::collections::BTreeMap::<String, f64>::new();
    for _ in 0..frames {
        let t = Instant::now();
        let out = seg.segment(frame, hazards)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        for (k, v) in out.timings_ms {
            *stages.entry(k).or_default() += v / frames as f64;
        }
    }
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let min = times.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(json!({
        "ms_mean": mean,
        "ms_min": min,
        "stages_ms": stages,
        "masks": first.masks.iter().map(|m| json!({"label": m.label, "area": m.area(), "text": m.text})).collect::<Vec<_>>(),
    }))
}

pub fn run(json_out: bool, frames: usize) -> anyhow::Result<()> {
    let frames = frames.max(1);
    let py = python()?;
    let work = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/lac-bench-perceive");
    std::fs::create_dir_all(&work)?;
    let grounded_dir = work.join("grounded");
    let ppocr_dir = work.join("ppocr");
    script(&py, "make_test_models.py", &[grounded_dir.to_str().context("path")?])?;
    script(&py, "extract_ppocr.py", &[ppocr_dir.to_str().context("path")?])?;
    let sign_png = work.join("sign.png");
    script(
        &py,
        "render_sign.py",
        &[sign_png.to_str().context("path")?, "--lines", "CAUTION|WET FLOOR"],
    )?;
    let runtime = RuntimeConfig { intra_op_threads: 1, ..RuntimeConfig::default() };

    let mut cases = Vec::new();
    for threads in [1usize, 0] {
        let mut reader = SignReader::new(SignReaderConfig {
            models: ppocr_dir.clone(),
            runtime: RuntimeConfig { intra_op_threads: threads, ..RuntimeConfig::default() },
            ..SignReaderConfig::default()
        })?;
        let mut signs = time(&mut reader, &frame(&sign_png)?, &[], frames)?;
        signs["case"] = json!("text-signs");
        signs["frame"] = json!("640x480 rendered CAUTION WET FLOOR sign");
        signs["threads"] = if threads == 0 { json!("all cores") } else { json!(threads) };
        signs["frames"] = json!(frames);
        signs["target_ms"] = json!(150);
        cases.push(signs);
    }
    read_rate::report(&py, &work, &ppocr_dir, json_out)?;

    let labels = "red box,blue box,green box";
    let hazards: Vec<HazardQuery> = labels
        .split(',')
        .map(|l| HazardQuery { label: l.into(), anxiety: lac_edge::map::Anxiety::Level(2) })
        .collect();
    let scene = grounded_dir.join("scene.png");
    let mut grounded = GroundedSegmenter::new(GroundedConfig {
        models: grounded_dir.clone(),
        runtime,
        max_boxes: 1000,
        ..GroundedConfig::default()
    })?;
    let mut g = time(&mut grounded, &frame(&scene)?, &hazards, frames)?;
    let masks_baseline = grounded_masks::compare(&mut grounded, &frame(&scene)?, &hazards, frames)?;
    let reference = script(
        &py,
        "reference_grounded.py",
        &[
            "--models",
            grounded_dir.to_str().context("path")?,
            "--image",
            scene.to_str().context("path")?,
            "--labels",
            labels,
            "--threads",
            "1",
            "--repeat",
            &frames.to_string(),
        ],
    )?;
    let reference: Value = serde_json::from_str(reference.trim()).context("reference output")?;
    let python_ms = reference["ms_per_frame"]["mean"].as_f64().context("python timing")?;
    g["case"] = json!("onnx-grounded");
    g["frame"] = json!("640x480 generated scene, generated models");
    g["threads"] = json!(1);
    g["frames"] = json!(frames);
    g["boxes"] = json!(reference["detections"]);
    g["python_ms_mean"] = json!(python_ms);
    g["rust_over_python"] = json!(g["ms_mean"].as_f64().unwrap_or(f64::NAN) / python_ms);
    g["masks_against_full_frame"] = masks_baseline;

    cases.push(g);
    for case in cases {
        if json_out {
            println!("{}", serde_json::to_string(&case)?);
        } else {
            println!(
                "{}: {:.1} ms/frame (min {:.1})",
                case["case"], case["ms_mean"], case["ms_min"]
            );
            if let Some(p) = case.get("python_ms_mean") {
                println!("  python onnxruntime reference: {p:.1} ms/frame");
            }
            if let Some(b) = case.get("masks_against_full_frame") {
                let v = |k: &str| b[k].as_f64().unwrap_or(f64::NAN);
                println!(
                    "  masks stage: {:.2} ms median, full-frame {:.2} ms ({:.1}x); frame {:.1} ms, full-frame {:.1} ms",
                    v("masks_ms_median"),
                    v("full_frame_masks_ms_median"),
                    v("masks_speedup"),
                    v("ms_median"),
                    v("full_frame_ms_median")
                );
            }
        }
    }
    Ok(())
}
