//! MCAP recordings of edge runs: `lac-sim run --record` on the dynamic door scenario is
//! read by the independent Python `mcap` reader (every channel, schema and count, the
//! summary's statistics) with a few messages decoded by `rosbags` from the embedded
//! schemas; read back by the LaC reader and replayed into a fresh edge core, it rebuilds
//! the fused map the run wrote (`.npy`), in the library and through the `lac-edge replay`
//! command, whose own `replay.mcap` the Python reader reads too; a run on the building
//! route's floor plan replays with that plan after its files are gone. Truncated and corrupt
//! files end with an error naming the offset; the `/lac/edge_input` decoder survives
//! arbitrary bytes.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use lac_edge::core::EdgeCore;
use lac_edge::map::PriorMap;
use lac_edge::map::export::read_npy_f32;
use lac_edge::map::obstacle::PRIOR_OCCUPIED;
use lac_edge::perceive::LabelImageSegmenter;
use lac_edge::record::{RecordedInput, decode_input, encode_input};
use lac_edge::replay::ReplayInput;
use lac_edge::replay::lac_mcap::{LacRecording, is_lac_recording};
use lac_shared::{Goal, HazardReport};
use proptest::prelude::*;
use serde_json::Value;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `lac-sim` (the simulator is not a dependency of the edge).
fn lac_sim() -> PathBuf {
    lac_tests::cargo_bin("lac-sim", "lac-sim")
}

/// One recorded run, shared by the tests: (out dir, recording, results.json).
struct RecordedRun {
    _dir: tempfile::TempDir,
    out: PathBuf,
    mcap: PathBuf,
    results: Value,
}

fn recorded_run() -> &'static RecordedRun {
    static RUN: OnceLock<RecordedRun> = OnceLock::new();
    RUN.get_or_init(|| record_run("dynamic_door"))
}

/// `lac-sim run` of one scenario with the lac method, recorded.
fn record_run(scenario: &str) -> RecordedRun {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let mcap = dir.path().join("run.mcap");
    let status = Command::new(lac_sim())
        .args(["run", "--scenario"])
        .arg(workspace().join(format!("sim/scenarios/{scenario}.toml")))
        .args(["--method", "lac", "--runs", "1", "--out"])
        .arg(&out)
        .arg("--record")
        .arg(&mcap)
        .current_dir(workspace())
        .output()
        .expect("lac-sim runs");
    assert!(
        status.status.success(),
        "lac-sim run --record failed:\n{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let results: Value = serde_json::from_slice(
        &std::fs::read(out.join("results.json")).expect("results.json written"),
    )
    .expect("results.json parses");
    RecordedRun { _dir: dir, out, mcap, results }
}

/// `lac-edge replay` of a recording into `out`, which must succeed.
fn replay_cli(recording: &Path, out: &Path) {
    let result = Command::new(env!("CARGO_BIN_EXE_lac-edge"))
        .args(["replay", "--input"])
        .arg(recording)
        .arg("--out")
        .arg(out)
        .output()
        .expect("lac-edge runs");
    assert!(
        result.status.success(),
        "lac-edge replay failed:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// The replay's fused map (`map_fused.npy` in `out`) against the one the run wrote: NaN
/// where NaN, within 1e-6 elsewhere. Returns the run's map.
fn assert_replay_matches_run(run: &RecordedRun, out: &Path) -> Vec<f32> {
    let (h, w, expected) = read_npy_f32(run_fused_npy(run)).expect("run npy reads");
    let (rh, rw, replayed) = read_npy_f32(out.join("map_fused.npy")).expect("replay npy reads");
    assert_eq!((rh, rw), (h, w));
    let mut max_err = 0.0f32;
    for (i, (a, b)) in expected.iter().zip(&replayed).enumerate() {
        assert_eq!(a.is_nan(), b.is_nan(), "cell {i}: run {a}, replay {b}");
        if !a.is_nan() {
            max_err = max_err.max((a - b).abs());
        }
    }
    assert!(max_err <= 1e-6, "max abs error {max_err}");
    expected
}

fn python_read(path: &Path) -> Value {
    let python = lac_tests::venv_python("mcap and rosbags");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_mcap.py");
    let out = Command::new(python).arg(script).arg(path).output().expect("python runs");
    assert!(out.status.success(), "read_mcap.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("read_mcap.py prints JSON")
}

const EXPECTED_SCHEMAS: &[(&str, &str)] = &[
    ("/camera/color/image_raw/compressed", "sensor_msgs/msg/CompressedImage"),
    ("/camera/aligned_depth_to_color/image_raw", "sensor_msgs/msg/Image"),
    ("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo"),
    ("/tf", "tf2_msgs/msg/TFMessage"),
    ("/tf_static", "tf2_msgs/msg/TFMessage"),
    ("/goal_pose", "geometry_msgs/msg/PoseStamped"),
    ("/cmd_vel", "geometry_msgs/msg/Twist"),
    ("/lac/costmap", "nav_msgs/msg/OccupancyGrid"),
    ("/lac/layers/hazard", "nav_msgs/msg/OccupancyGrid"),
    ("/lac/layers/obstacle", "nav_msgs/msg/OccupancyGrid"),
    ("/lac/hazards", "visualization_msgs/msg/MarkerArray"),
    ("/lac/path", "nav_msgs/msg/Path"),
    ("/lac/keyframe/compressed", "sensor_msgs/msg/CompressedImage"),
    ("/lac/hazard_reports", "std_msgs/msg/String"),
    ("/lac/status", "std_msgs/msg/String"),
];

#[test]
fn python_mcap_reader_lists_every_channel_schema_and_count() {
    let run = recorded_run();
    let py = python_read(&run.mcap);
    let channels = py["channels"].as_object().expect("channels");
    let r = &run.results["runs"][0];
    let time_s = r["time_s"].as_f64().expect("time_s");
    let keyframes = r["keyframes"].as_u64().expect("keyframes");
    let reports = r["reports"].as_u64().expect("reports");
    assert!(keyframes > 0 && reports > 0, "the LaC run reasons: {r}");

    for (topic, schema) in EXPECTED_SCHEMAS {
        let c = &channels.get(*topic).unwrap_or_else(|| panic!("{topic} missing: {channels:?}"));
        assert_eq!(c["schema"], *schema, "{topic}");
        assert_eq!(c["schema_encoding"], "ros2msg", "{topic}");
        assert_eq!(c["message_encoding"], "cdr", "{topic}");
        // Every CDR message decodes with rosbags from the embedded schema alone.
        assert_eq!(py["decoded_counts"][topic], c["count"], "{topic} decoded");
    }
    let input = &channels["/lac/edge_input"];
    assert_eq!(input["message_encoding"], "postcard");
    assert_eq!(input["schema"], "lac_edge/EdgeInput");
    assert_eq!(channels.len(), EXPECTED_SCHEMAS.len() + 1, "{:?}", channels.keys());
    // The summary's statistics agree with what was read message by message.
    for (topic, c) in channels {
        assert_eq!(py["summary_counts"][topic], c["count"], "{topic} summary count");
    }
    assert!(py["chunks"].as_u64().unwrap_or(0) >= 1);
    assert_eq!(py["compression"], serde_json::json!(["zstd"]));

    // Counts from the run itself: ten frames a second, one command per frame, one
    // keyframe image per keyframe the run sent, one report per report it applied.
    let count = |t: &str| channels[t]["count"].as_u64().unwrap_or(0);
    let frames = count("/camera/color/image_raw/compressed");
    assert!((frames as f64 - time_s * 10.0).abs() <= 2.0, "{frames} frames in {time_s} s");
    for t in
        ["/camera/aligned_depth_to_color/image_raw", "/camera/color/camera_info", "/tf", "/cmd_vel"]
    {
        assert_eq!(count(t), frames, "{t}");
    }
    assert_eq!(count("/tf_static"), 1);
    assert_eq!(count("/goal_pose"), 1);
    assert_eq!(count("/lac/keyframe/compressed"), keyframes);
    assert_eq!(count("/lac/hazard_reports"), reports);
    assert_eq!(count("/lac/edge_input"), frames + reports + 1);
    // Map channels at 1 Hz of robot time, plus the final map.
    let maps = count("/lac/costmap");
    assert!(maps >= time_s.floor() as u64 && maps <= time_s.ceil() as u64 + 2, "{maps} maps");
    for t in ["/lac/layers/hazard", "/lac/layers/obstacle", "/lac/hazards", "/lac/status"] {
        assert_eq!(count(t), maps, "{t}");
    }

    let d = &py["decoded"];
    assert_eq!(d["/camera/color/image_raw/compressed"]["format"], "jpeg");
    assert_eq!(d["/camera/color/image_raw/compressed"]["jpeg_soi"], "ffd8");
    let depth = &d["/camera/aligned_depth_to_color/image_raw"];
    assert_eq!(depth["encoding"], "32FC1");
    let (w, h) = (depth["width"].as_u64().unwrap_or(0), depth["height"].as_u64().unwrap_or(0));
    assert_eq!((w, h), (320, 240), "the simulator's default camera");
    assert_eq!(depth["step"].as_u64(), Some(w * 4));
    assert_eq!(depth["bytes"].as_u64(), Some(w * h * 4));
    assert_eq!(d["/tf"]["frames"], serde_json::json!([["map", "base_link"]]));
    assert_eq!(
        d["/tf_static"]["frames"],
        serde_json::json!([["base_link", "camera_color_optical_frame"]])
    );
    let grid = &d["/lac/costmap"];
    assert_eq!((grid["width"].as_u64(), grid["height"].as_u64()), (Some(240), Some(240)));
    assert_eq!(grid["cells"].as_u64(), Some(240 * 240));
    assert_eq!(grid["frame_id"], "map");
    let texts = d["/lac/hazards"]["texts"].as_array().expect("marker texts");
    assert!(
        texts.iter().any(|t| t.as_str().is_some_and(|t| t.contains("(anxiety "))),
        "labelled hazard markers: {texts:?}"
    );
    let report = &d["/lac/hazard_reports"]["json"];
    assert_eq!(report["status"], "received");
    assert!(report["report"]["hazard_reasoning"].as_str().is_some_and(|s| !s.is_empty()));
    assert!(!report["report"]["hazards"].as_array().expect("hazards").is_empty());

    assert_eq!(py["metadata"]["lac_recording"]["format"], "lac-recording");
    let names: Vec<&str> = py["attachments"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|a| a["name"].as_str())
        .collect();
    assert!(
        names.contains(&"edge_config.json") && names.contains(&"initial_map.lacmap"),
        "{names:?}"
    );
}

/// Replays `inputs` into a fresh core set up as the recording says; returns its fused map.
fn replay_fused(recording: &Path) -> (usize, usize, Vec<f32>) {
    let (setup, inputs) = LacRecording::read_all(recording).expect("recording reads");
    let config = setup.config.expect("the recording carries its edge config");
    let mut core = EdgeCore::new(config, Box::new(LabelImageSegmenter::new())).expect("core");
    if let Some(map) = setup.initial_map {
        core.restore_snapshot(map).expect("initial map restores");
    }
    let mut last_t = f64::NEG_INFINITY;
    for input in inputs {
        assert!(input.time() >= last_t, "inputs in time order");
        last_t = input.time();
        match input {
            ReplayInput::Frame { t, frame } => {
                let _ = core.on_frame(&frame, t);
            }
            ReplayInput::Report { t, report } => {
                let _ = core.on_report(*report, t);
            }
            ReplayInput::Goal { goal, .. } => core.set_goal(goal),
            ReplayInput::KeyframeFailed { t, seq, reason } => {
                core.on_keyframe_failed(seq, t, &reason)
            }
        }
    }
    let map = core.map().expect("the replay built a map");
    let g = map.geometry();
    (g.height, g.width, map.fused().to_vec())
}

#[test]
fn replaying_the_recording_rebuilds_the_fused_map_the_run_wrote() {
    let run = recorded_run();
    assert!(is_lac_recording(&run.mcap).expect("readable"));
    let (h, w, expected) = read_npy_f32(run_fused_npy(run)).expect("npy reads");
    let (rh, rw, replayed) = replay_fused(&run.mcap);
    assert_eq!((rh, rw), (h, w));
    let max_err = expected.iter().zip(&replayed).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(max_err <= 1e-6, "max abs error {max_err}");
    assert!(expected.iter().any(|&v| v > 0.0 && v < 1.0), "the map has hazard cost to compare");
}

/// The run's fused layer, as `lac-sim run` wrote it.
fn run_fused_npy(run: &RecordedRun) -> PathBuf {
    std::fs::read_dir(&run.out)
        .expect("out dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.to_string_lossy().ends_with("_fused.npy"))
        .expect("lac-sim run wrote the fused layer")
}

#[test]
fn lac_edge_replay_cli_rebuilds_the_fused_map_and_records_a_readable_replay() {
    let run = recorded_run();
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("replay");
    replay_cli(&run.mcap, &out);
    let expected = assert_replay_matches_run(run, &out);
    assert!(expected.iter().any(|&v| v > 0.0 && v < 1.0), "the map has hazard cost to compare");

    // The replay's own recording: every channel the run's has, the same core inputs.
    let replay_mcap = out.join("replay.mcap");
    let summary: Value = serde_json::from_slice(
        &std::fs::read(out.join("summary.json")).expect("summary.json written"),
    )
    .expect("summary parses");
    let listed = summary["outputs"].as_array().expect("outputs listed");
    assert!(listed.iter().any(|o| o == "replay.mcap"), "{listed:?}");
    assert!(is_lac_recording(&replay_mcap).expect("readable"));
    let original = python_read(&run.mcap);
    let replay = python_read(&replay_mcap);
    let channels = replay["channels"].as_object().expect("channels");
    for (topic, schema) in EXPECTED_SCHEMAS {
        let c = channels.get(*topic).unwrap_or_else(|| panic!("{topic} missing: {channels:?}"));
        assert_eq!(c["schema"], *schema, "{topic}");
        assert_eq!(replay["decoded_counts"][topic], c["count"], "{topic} decoded");
    }
    let count = |py: &Value, t: &str| py["channels"][t]["count"].as_u64().unwrap_or(0);
    assert!(count(&replay, "/lac/edge_input") > 0);
    assert_eq!(count(&replay, "/lac/edge_input"), count(&original, "/lac/edge_input"));
    for t in ["/camera/color/image_raw/compressed", "/lac/hazard_reports", "/goal_pose"] {
        assert_eq!(count(&replay, t), count(&original, t), "{t}");
    }
    for (topic, c) in channels {
        assert_eq!(replay["summary_counts"][topic], c["count"], "{topic} summary count");
    }
}

/// A run given a floor plan (a map_server prior in a temporary folder the run removes when
/// it ends) replays with that prior: the recording carries its files. Without them the
/// replay's walls from the plan, never seen by the camera, would be missing.
#[test]
fn a_floor_plan_run_replays_with_its_prior_after_the_plan_files_are_gone() {
    let run = record_run("building_route");
    let (setup, _) = LacRecording::read_all(&run.mcap).expect("recording reads");
    let recorded_path = setup
        .config
        .and_then(|c| c.map.obstacle.prior_map_yaml)
        .expect("the run was configured with a floor plan");
    assert!(!Path::new(&recorded_path).exists(), "the run removed its floor plan");
    let prior = setup.prior_map.expect("the recording carries the prior's files");
    let dir = tempfile::tempdir().expect("temp dir");
    let carried = PriorMap::load(prior.write_to(dir.path().join("carried")).expect("written"))
        .expect("the carried prior loads");
    assert!(carried.cells.contains(&PRIOR_OCCUPIED), "the floor plan's walls");
    let out = dir.path().join("replay");
    replay_cli(&run.mcap, &out);
    assert!(out.join("prior_map/prior_map.yaml").exists(), "the replay wrote the prior");
    let expected = assert_replay_matches_run(&run, &out);
    assert!(expected.contains(&1.0), "the map has walls to compare");
}

#[test]
fn truncated_recordings_end_with_an_error_naming_the_offset() {
    let run = recorded_run();
    let bytes = std::fs::read(&run.mcap).expect("recording");
    let dir = tempfile::tempdir().expect("temp dir");
    let len = bytes.len();
    for cut in [9, 40, 200, len / 10, len / 3, len / 2, len * 9 / 10, len - 30, len - 1] {
        let path = dir.path().join(format!("cut_{cut}.mcap"));
        std::fs::write(&path, &bytes[..cut]).expect("write");
        let result = LacRecording::open(&path).and_then(|rec| rec.collect::<Result<Vec<_>, _>>());
        let err = match result {
            Err(e) => e,
            Ok(inputs) => {
                panic!("cut at {cut} of {len}: read {} inputs without error", inputs.len())
            }
        };
        assert!(err.offset as usize <= cut, "cut at {cut}: offset {} beyond the file", err.offset);
        let text = err.to_string();
        assert!(text.contains(&format!("at byte {}", err.offset)), "{text}");
        assert!(text.contains("edge inputs"), "{text}");
        if cut > len / 10 {
            assert!(err.inputs_read > 0, "cut at {cut}: inputs before the cut are read: {text}");
        }
    }
}

#[test]
fn corrupt_recordings_end_with_an_error_not_a_panic() {
    let run = recorded_run();
    let bytes = std::fs::read(&run.mcap).expect("recording");
    let dir = tempfile::tempdir().expect("temp dir");
    let len = bytes.len();
    let mut errors = 0;
    for (i, at) in [len / 7, len / 4, len / 2, len * 2 / 3].into_iter().enumerate() {
        let mut bad = bytes.clone();
        for b in &mut bad[at..(at + 64).min(len)] {
            *b ^= 0x5a;
        }
        let path = dir.path().join(format!("bad_{i}.mcap"));
        std::fs::write(&path, &bad).expect("write");
        if let Err(e) = LacRecording::open(&path).and_then(|rec| rec.collect::<Result<Vec<_>, _>>())
        {
            assert!(e.to_string().contains("at byte"), "{e}");
            errors += 1;
        }
    }
    // Chunk CRCs catch damage inside chunks; damage elsewhere (e.g. in the summary) may
    // pass unnoticed by a reader that does not need it, but most of the file is chunks.
    assert!(errors >= 3, "{errors} of 4 corruptions detected");
    let text = dir.path().join("text.mcap");
    std::fs::write(&text, b"not an mcap file at all").expect("write");
    assert!(!is_lac_recording(&text).expect("readable"));
}

fn arb_input() -> impl Strategy<Value = RecordedInput> {
    prop_oneof![
        (any::<f64>(), any::<f64>(), proptest::option::of(any::<f64>()))
            .prop_map(|(t, x, yaw)| { RecordedInput::Goal { t, goal: Goal { x, y: -x, yaw } } }),
        (any::<f64>(), any::<u64>(), ".{0,40}")
            .prop_map(|(t, seq, reason)| RecordedInput::KeyframeFailed { t, seq, reason }),
        (any::<f64>(), any::<u64>(), ".{0,40}", proptest::option::of(0.0f32..5.0)).prop_map(
            |(t, seq, text, reach)| {
                let mut hazard = lac_shared::Hazard::new(text.clone(), 2, text.clone());
                hazard.reach_m = reach;
                let report = HazardReport {
                    robot_id: "go1".into(),
                    keyframe_seq: seq,
                    stamp: t,
                    hazard_reasoning: text,
                    hazards: vec![hazard],
                    ..Default::default()
                };
                RecordedInput::Report { t, report: Box::new(report.into()) }
            }
        ),
    ]
}

proptest! {
    #[test]
    fn edge_input_decoder_never_panics_on_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = decode_input(&bytes);
    }

    #[test]
    fn edge_input_round_trips_and_rejects_damage(input in arb_input(), cut in any::<prop::sample::Index>()) {
        let bytes = encode_input(&input).expect("encodes");
        match decode_input(&bytes) {
            Ok(decoded) => {
                prop_assert!(input.time().is_finite());
                let again = RecordedInput::from(decoded);
                // Bit-exact, NaN payloads included: compare the encodings.
                prop_assert_eq!(encode_input(&again).expect("encodes"), bytes.clone());
            }
            Err(_) => prop_assert!(!input.time().is_finite()),
        }
        let cut = cut.index(bytes.len());
        prop_assert!(decode_input(&bytes[..cut]).is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        prop_assert!(decode_input(&longer).is_err());
    }
}
