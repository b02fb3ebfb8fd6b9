//! `lac-edge replay` end to end on recordings written by independent tools: a danger-sign
//! sequence rendered by the simulator (`lac-sim render`) and written to a genuine rosbag2
//! MCAP by the Python `rosbags` package, replayed with a recorded report naming the sign
//! and the real PP-OCR models, must put the sign's hazard cells where the sign stands; the
//! outputs parse (numpy reads the `.npy`, PGM/YAML headers, summary fields). A TUM folder
//! written by Python goes through the same command; a truncated or corrupt bag ends with an
//! error naming the offset, a non-zero exit and no panic.

mod perceive_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use serde_json::{Value, json};

/// The danger sign of sim/scenarios/danger_sign.toml: a 0.1 m x 0.62 m board at (4, 2).
const SIGN_RECT: [f64; 4] = [3.95, 1.69, 4.05, 2.31];
/// How far a hazard cell centre may lie from the sign's footprint.
const TOLERANCE_M: f64 = 0.15;
/// Frames rendered: 0.1 s apart from t = 1.2 s (the sign appears at 1 s).
const FRAMES: usize = 14;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn python() -> PathBuf {
    lac_tests::venv_python("rosbags, numpy and Pillow")
}

/// `lac-sim` (the simulator is not a dependency of the edge), built once per test binary.
fn lac_sim() -> PathBuf {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| lac_tests::cargo_bin("lac-sim", "lac-sim")).clone()
}

fn check(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Renders the forward route of the danger-sign scenario at 0.5 m/s, one folder a frame.
fn render_sequence(dir: &Path) -> Vec<PathBuf> {
    let scenario = workspace().join("sim/scenarios/danger_sign.toml");
    (0..FRAMES)
        .map(|i| {
            let frame_dir = dir.join(format!("frame_{i:02}"));
            let time = 1.2 + 0.1 * i as f64;
            let out = Command::new(lac_sim())
                .args(["render", "--scenario"])
                .arg(&scenario)
                .args(["--time", &format!("{time:.3}"), "--speed", "0.5"])
                .args(["--width", "640", "--height", "480"])
                .arg("--out")
                .arg(&frame_dir)
                .output()
                .expect("lac-sim runs");
            check(&out, "lac-sim render");
            frame_dir
        })
        .collect()
}

/// Writes the bag with write_rosbag2.py; returns its JSON report.
fn write_bag(dir: &Path, frames: &[PathBuf]) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/write_rosbag2.py");
    let out = Command::new(python())
        .arg(script)
        .arg(dir.join("bag"))
        .args(frames)
        .output()
        .expect("python runs");
    check(&out, "write_rosbag2.py");
    serde_json::from_slice(&out.stdout).expect("write_rosbag2.py prints JSON")
}

/// A rendered sequence written as a rosbag2 MCAP, once per test binary.
fn bag() -> (PathBuf, Value) {
    static BAG: OnceLock<(PathBuf, Value)> = OnceLock::new();
    BAG.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay-rosbag2");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let frames = render_sequence(&dir);
        let info = write_bag(&dir, &frames);
        (PathBuf::from(info["bag"].as_str().expect("bag path")), info)
    })
    .clone()
}

fn replay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lac-edge"))
        .arg("replay")
        .args(args)
        .output()
        .expect("lac-edge runs")
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("file exists")).expect("JSON")
}

/// Distance from a point to the sign's footprint rectangle.
fn distance_to_sign(x: f64, y: f64) -> f64 {
    let dx = (SIGN_RECT[0] - x).max(0.0).max(x - SIGN_RECT[2]);
    let dy = (SIGN_RECT[1] - y).max(0.0).max(y - SIGN_RECT[3]);
    dx.hypot(dy)
}

/// The cloud's report log line for keyframe 0: the danger sign at anxiety 3, 300 ms.
fn report_log_line() -> String {
    json!({
        "robot_id": "go1",
        "keyframe_seq": 0,
        "time_unix_ms": 1_765_000_000_000u64,
        "report": {
            "robot_id": "go1", "keyframe_seq": 0, "stamp": 100.0,
            "description": "A hall with a yellow sign in the middle.",
            "object_list": ["danger sign", "bench"],
            "hazard_reasoning": "The sign warns of a wet, slippery floor around it.",
            "hazards": [{"label": "danger sign", "anxiety": 3, "reasoning": "slippery floor"}],
            "source": "openai",
            "models": {"reasoner": "gpt-4o", "evaluator": "gpt-4o-mini"},
            "latency_ms": {"reasoner": 200.0, "evaluator": 100.0}
        }
    })
    .to_string()
}

/// Reads an `.npy` with numpy; returns its shape and dtype.
fn numpy_shape(path: &Path) -> (Vec<u64>, String) {
    let out = Command::new(python())
        .args(["-c", "import sys, json, numpy as np; a = np.load(sys.argv[1]); print(json.dumps({'shape': list(a.shape), 'dtype': str(a.dtype)}))"])
        .arg(path)
        .output()
        .expect("python runs");
    check(&out, "numpy.load");
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let shape =
        v["shape"].as_array().expect("shape").iter().map(|d| d.as_u64().expect("dim")).collect();
    (shape, v["dtype"].as_str().expect("dtype").to_string())
}

#[test]
fn a_rosbags_bag_puts_the_sign_hazard_where_the_sign_stands() {
    let Some(ort_python) = perceive_support::environment("replay of a rosbag2 MCAP") else {
        return;
    };
    let models = perceive_support::ppocr_models(&ort_python);
    let (bag, info) = bag();
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("edge.toml");
    std::fs::write(
        &config,
        format!(
            "segmenter = \"text-signs\"\n[text_signs]\nmodels = {:?}\n",
            models.display().to_string()
        ),
    )
    .expect("write config");
    let reports = dir.path().join("reports.jsonl");
    std::fs::write(&reports, report_log_line() + "\n").expect("write reports");
    let out_dir = dir.path().join("out");
    let out = replay(&[
        "--input",
        bag.to_str().unwrap(),
        "--config",
        config.to_str().unwrap(),
        "--reports",
        reports.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    check(&out, "lac-edge replay");

    let summary = read_json(&out_dir.join("summary.json"));
    assert_eq!(summary["input_kind"], "rosbag2");
    assert_eq!(summary["frames_read"].as_u64(), Some(FRAMES as u64), "{summary:#}");
    assert_eq!(summary["frames_processed"].as_u64(), Some(FRAMES as u64));
    assert_eq!(summary["reader"]["no_pose"].as_u64(), Some(0));
    assert_eq!(summary["reader"]["unpaired"].as_u64(), Some(0));
    assert_eq!(summary["reports"]["recorded"].as_u64(), Some(1));
    assert_eq!(summary["reports"]["applied"].as_u64(), Some(1), "{summary:#}");
    assert!(summary["frames_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(info["messages"].as_u64(), Some(1 + 5 * FRAMES as u64));

    let hazards = summary["hazards"].as_array().expect("hazards");
    let sign = hazards
        .iter()
        .find(|h| h["label"] == "danger sign")
        .unwrap_or_else(|| panic!("no `danger sign` hazard in {hazards:?}"));
    assert!(sign["cells"].as_u64().unwrap() >= 3, "{sign}");
    assert_eq!(sign["max_anxiety"].as_u64(), Some(3));

    let regions = read_json(&out_dir.join("hazard_cells.json"));
    for region in regions.as_array().expect("regions") {
        for c in region["cell_centres"].as_array().expect("cells") {
            let (x, y) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
            let d = distance_to_sign(x, y);
            assert!(
                d <= TOLERANCE_M,
                "{} cell at ({x:.3}, {y:.3}) is {d:.3} m from the sign",
                region["label"]
            );
        }
    }

    let map = &summary["map"];
    let (w, h) = (map["width"].as_u64().unwrap(), map["height"].as_u64().unwrap());
    for layer in ["anxiety", "obstacle", "hazard_cost", "experience", "fused"] {
        let (shape, dtype) = numpy_shape(&out_dir.join(format!("map_{layer}.npy")));
        assert_eq!(shape, vec![h, w], "{layer}");
        assert_eq!(dtype, "float32");
        let pgm = std::fs::read(out_dir.join(format!("map_{layer}.pgm"))).expect("pgm");
        let header = format!("P5\n{w} {h}\n255\n");
        assert!(pgm.starts_with(header.as_bytes()), "{layer} PGM header");
        assert_eq!(pgm.len(), header.len() + (w * h) as usize);
        let yaml: serde_yaml::Value = serde_yaml::from_str(
            &std::fs::read_to_string(out_dir.join(format!("map_{layer}.yaml"))).unwrap(),
        )
        .expect("yaml");
        assert_eq!(yaml["image"].as_str(), Some(format!("map_{layer}.pgm").as_str()));
        assert_eq!(yaml["resolution"].as_f64(), map["resolution"].as_f64());
    }
    let png = image::open(out_dir.join("birdseye.png")).expect("birdseye PNG decodes");
    assert!(png.width() >= w as u32 && png.height() >= h as u32);
}

#[test]
fn a_truncated_bag_names_the_offset_and_exits_non_zero() {
    let (bag, _) = bag();
    let bytes = std::fs::read(&bag).expect("bag bytes");
    let dir = tempfile::tempdir().expect("temp dir");
    let cut = bytes.len() * 3 / 5;
    let truncated = dir.path().join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..cut]).expect("write truncated bag");
    let out_dir = dir.path().join("out");
    let out = replay(&["--input", truncated.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a truncated bag must fail");
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("truncated at offset"), "{stderr}");
    assert!(stderr.contains("read so far"), "{stderr}");
    // The frames before the cut are still replayed and summarised.
    let summary = read_json(&out_dir.join("summary.json"));
    let frames = summary["frames_read"].as_u64().unwrap();
    assert!(frames > 0 && frames < FRAMES as u64, "{frames}");
}

#[test]
fn a_corrupt_record_length_names_the_offset() {
    let (bag, _) = bag();
    let mut bytes = std::fs::read(&bag).expect("bag bytes");
    // The first record after the magic is the header; the next one gets a huge length.
    let header_len = u64::from_le_bytes(bytes[9..17].try_into().unwrap()) as usize;
    let second = 8 + 9 + header_len;
    bytes[second + 1..second + 9].copy_from_slice(&u64::MAX.to_le_bytes());
    let dir = tempfile::tempdir().expect("temp dir");
    let corrupt = dir.path().join("corrupt.mcap");
    std::fs::write(&corrupt, &bytes).expect("write");
    let out = replay(&[
        "--input",
        corrupt.to_str().unwrap(),
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains(&format!("offset {second}")), "{stderr}");
}

#[test]
fn a_tum_folder_replays_through_the_command() {
    let dir = tempfile::tempdir().expect("temp dir");
    let seq = dir.path().join("seq");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/write_tum.py");
    let out = Command::new(python()).arg(script).arg(&seq).output().expect("python runs");
    check(&out, "write_tum.py");
    let expected = read_json(&seq.join("expected.json"));
    let frames = expected["frames"].as_array().expect("frames").len() as u64;
    let out_dir = dir.path().join("out");
    let out = replay(&[
        "--input",
        seq.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--intrinsics",
        "6,6,3.5,2.5",
    ]);
    check(&out, "lac-edge replay (TUM)");
    let summary = read_json(&out_dir.join("summary.json"));
    assert_eq!(summary["input_kind"], "tum");
    assert_eq!(summary["frames_read"].as_u64(), Some(frames));
    assert_eq!(summary["frames_processed"].as_u64(), Some(frames));
    assert_eq!(
        summary["reader"]["unmatched_colour"].as_u64(),
        expected["unmatched_colour"].as_u64()
    );
    let (shape, _) = numpy_shape(&out_dir.join("map_fused.npy"));
    assert_eq!(shape.len(), 2);
    assert!(out_dir.join("birdseye.png").is_file());
}
