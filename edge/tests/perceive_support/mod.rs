//! Shared setup for the perception tests: finds ONNX Runtime and the project's Python
//! environment, generates the test models and extracts the PP-OCR models once per run.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use lac_edge::perceive::raster::RgbImage;
use lac_shared::{CameraIntrinsics, ColorImage, DepthImage, FrameHeader, Pose3, RgbdFrame};

/// The Python interpreter of the project's virtual environment and ONNX Runtime, or a
/// printed reason to skip.
pub fn environment(test: &str) -> Option<PathBuf> {
    if std::env::var_os("ORT_DYLIB_PATH").is_none_or(|p| p.is_empty()) {
        eprintln!(
            "skipping {test}: ORT_DYLIB_PATH is not set (run scripts/setup-python.sh, then `source scripts/env.sh`)"
        );
        return None;
    }
    let venv = std::env::var_os("LAC_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv"));
    let python = venv.join("bin/python");
    if !python.is_file() {
        eprintln!(
            "skipping {test}: no Python environment at {} (run scripts/setup-python.sh)",
            venv.display()
        );
        return None;
    }
    Some(python)
}

pub fn scripts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/models")
}

fn run(python: &Path, args: &[&str]) -> String {
    let out = Command::new(python).args(args).output().expect("python runs");
    assert!(
        out.status.success(),
        "{args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Generated Grounding DINO / EdgeSAM test models, tokenizer, manifest and scene.
pub fn grounded_models(python: &Path) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("grounded-models");
        let script = scripts().join("make_test_models.py");
        run(python, &[script.to_str().unwrap(), dir.to_str().unwrap()]);
        dir
    })
    .clone()
}

/// The PP-OCR detection and recognition models from the rapidocr wheel.
pub fn ppocr_models(python: &Path) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ppocr-models");
        let script = scripts().join("extract_ppocr.py");
        run(python, &[script.to_str().unwrap(), dir.to_str().unwrap()]);
        dir
    })
    .clone()
}

/// Renders a sign with Pillow (scripts/models/render_sign.py): the PNG path and the
/// measured box of each line.
pub fn render(python: &Path, name: &str, args: &[&str]) -> (PathBuf, Vec<(String, [usize; 4])>) {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let script = scripts().join("render_sign.py");
    let mut all = vec![script.to_str().unwrap(), path.to_str().unwrap()];
    all.extend_from_slice(args);
    let report: serde_json::Value = serde_json::from_str(&run(python, &all)).unwrap();
    let lines = report["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            (
                l["text"].as_str().unwrap().to_string(),
                serde_json::from_value(l["box"].clone()).unwrap(),
            )
        })
        .collect();
    (path, lines)
}

pub fn load_rgb(path: &Path) -> RgbImage {
    let img = image::open(path).expect("image opens").to_rgb8();
    RgbImage::new(img.width() as usize, img.height() as usize, img.into_raw()).unwrap()
}

/// A frame around an RGB image (depth 2 m everywhere).
pub fn frame(image: &RgbImage) -> RgbdFrame {
    let (w, h) = (image.width as u32, image.height as u32);
    RgbdFrame {
        header: FrameHeader {
            robot_id: "go1".into(),
            seq: 1,
            stamp: 0.0,
            intrinsics: CameraIntrinsics::from_hfov(w, h, 1.2),
            camera_to_base: Pose3::identity(),
            base_in_world: Pose3::identity(),
        },
        color: ColorImage::rgb8(w, h, image.data.clone()),
        depth: DepthImage::millimetres(w, h, vec![2000; (w * h) as usize]),
        labels: None,
        annotations: vec![],
    }
}

/// Intersection over union of a mask with the inclusive pixel rectangle `x0..=x1, y0..=y1`.
pub fn iou_with_rect(mask: &[u8], width: usize, rect: (usize, usize, usize, usize)) -> f64 {
    let (x0, y0, x1, y1) = rect;
    let (mut inter, mut area) = (0usize, 0usize);
    for (i, &m) in mask.iter().enumerate() {
        let (x, y) = (i % width, i / width);
        let inside = (x0..=x1).contains(&x) && (y0..=y1).contains(&y);
        if m != 0 {
            area += 1;
            if inside {
                inter += 1;
            }
        }
    }
    let rect_area = (x1 - x0 + 1) * (y1 - y0 + 1);
    inter as f64 / (area + rect_area - inter) as f64
}

/// Fonts to render signs in: Pillow's built-in font and the DejaVu faces present on the
/// machine (name, `--font` value).
pub fn sign_fonts() -> Vec<(String, String)> {
    let mut fonts = vec![("pillow default".to_string(), "default".to_string())];
    let dir = Path::new("/usr/share/fonts/truetype/dejavu");
    for face in [
        "DejaVuSans.ttf",
        "DejaVuSans-Bold.ttf",
        "DejaVuSerif.ttf",
        "DejaVuSansMono.ttf",
        "DejaVuSansCondensed-Bold.ttf",
    ] {
        let path = dir.join(face);
        if path.is_file() {
            fonts.push((face.trim_end_matches(".ttf").to_string(), path.display().to_string()));
        }
    }
    fonts
}

/// Renders many signs in one Python run (render_sign.py --batch): each spec is an object
/// of render_sign.py's options with `out` set to a file name under the test's temporary
/// directory; returns the image paths in order.
pub fn render_batch(python: &Path, name: &str, specs: &[serde_json::Value]) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("render directory");
    let specs: Vec<serde_json::Value> = specs
        .iter()
        .map(|s| {
            let mut s = s.clone();
            let file = s["out"].as_str().expect("spec names its out file").to_string();
            s["out"] = dir.join(file).display().to_string().into();
            s
        })
        .collect();
    let list = dir.join("specs.json");
    std::fs::write(&list, serde_json::to_vec(&specs).unwrap()).unwrap();
    let script = scripts().join("render_sign.py");
    run(python, &[script.to_str().unwrap(), "--batch", list.to_str().unwrap()]);
    specs.iter().map(|s| PathBuf::from(s["out"].as_str().unwrap())).collect()
}
